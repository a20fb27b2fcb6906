#!/usr/bin/env bash
# One device call for the measurements issues 16 and 17 wait on (H100/H200):
# orientation cost (fd001a8 vs HEAD), the look's gaps sweep against the
# binary before the look, the streamed worlds, the crowd sweep, mesh scenes.
# Usage: bench/session_runs.sh HEAD_BIN PRE_ORIENTATION_BIN BEFORE_LOOK_BIN [EDITS_BIN]
# (EDITS_BIN: a build with runtime edits, issue 18: the default scene whole
# and editable, and `bench --only edits`; it also runs the look, the streamed
# worlds, the crowds and the mesh scenes when given, HEAD_BIN otherwise.)
set -u
head=$1 pre=$2 old=$3 edits=${4:-}
latest=${edits:-$head}
out=${OUT:-/tmp/out}
work=/tmp/o
mkdir -p "$out" "$work"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$out/info.txt"
"$head" info 2>&1 | tee -a "$out/info.txt"
. "$(dirname "$0")/lib.sh"
r() { frames "$out/orient.txt" "$@"; }
# Most wanted first: a run cut short still brings back what it measured.
OUT=$out SWEEP=gaps timeout 200 bash bench/look_run.sh "$latest" "$old" >/dev/null 2>&1
timeout 150 "$latest" bench --only stream --worlds 1024,4096,16384 --fly-speed 20 --frames 300 --warmup 10 --out "$work/stream" >"$work/stream.txt" 2>&1
{ tail -40 "$work/stream.txt"; cat "$work/stream/bench.md"; } >"$out/stream.txt" 2>&1
OUT=$out timeout 170 bash bench/crowd_run.sh "$latest" >/dev/null 2>&1
r "fd001a8 (before the clump orientation word)" "$pre"
r "HEAD" "$head"
r "fd001a8 again" "$pre"
r "HEAD again" "$head"
if [ -n "$edits" ]; then
  r "edits build, whole field" "$edits"
  r "edits build, --editable" "$edits" --editable
  r "edits build, whole field again" "$edits"
  timeout 120 "$edits" bench --only edits --warmup 30 --out "$work/edits" >"$work/edits.txt" 2>&1
  sed -n '/## Grass/,$p' "$work/edits/bench.md" >"$out/edits.txt" 2>&1 || tail -20 "$work/edits.txt" >"$out/edits.txt"
fi
r "HEAD planet (ground mesh)" "$latest" --scene scenes/planet.toml
r "HEAD rooftops (ground mesh)" "$latest" --scene scenes/rooftops.toml
ls -la "$out"
