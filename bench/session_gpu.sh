#!/usr/bin/env bash
# One call on the GPU machine for the work of 2026-12-24 (second session):
# the terrain's frustum-culled chunks (issue 30: the open world flying, the
# default meadow, the herd) and the frame loop's CPU, each with the binary
# before (OLD) and after (NEW) one after the other; then, with NEW only,
# the contact sweep's default-model cases, the cube-map cases of the same
# shapes (the collision pass's time to compare: issue 31's goal is at most
# 1.5x), the arch at every shape's finer volumes and the coarse volumes
# only (issue 31).
# Usage: bench/session_gpu.sh NEW OLD [PART]; PART: terrain, contact or
# both (default). Results in $OUT.
set -uo pipefail
new=$1 old=$2 part=${3:-both}
out=${OUT:-/tmp/out}
mkdir -p "$out"
export RUNLOG=/tmp/session-frames.run
. "$(dirname "$0")/lib.sh"
log=$out/session.txt
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee -a "$log"
if [ "$part" != contact ]; then
  for b in "$old" "$new"; do
    frames "$log" "$b: open world, flying 20 m/s" "$b" --scene scenes/open-world.toml --fly 20
    frames "$log" "$b: default meadow" "$b"
    frames "$log" "$b: herd" "$b" --scene scenes/herd.toml
  done
  for b in "$old" "$new"; do
    "$b" bench --only loop --out "/tmp/loop-$(basename "$b")" >/tmp/loop.txt 2>&1 || tail -5 /tmp/loop.txt | tee -a "$log"
    echo "== $b: loop (CPU ms = prepare + record, median)" | tee -a "$log"
    grep -E '"(cpu_ms|name)"' "/tmp/loop-$(basename "$b")/bench.json" | paste - - | tee -a "$log"
  done
fi
if [ "$part" != terrain ]; then
  cases="=sphere r 0.5 m, rolling 1.5 m/s;=box 1 x 0.8 x 1 m, sliding 1.5 m/s;=capsule r 0.3 m, 0.8 m long, sliding"
  cases="$cases;=torus 0.6 / 0.2 m, sliding;=scenes/arch.obj (concave), sliding;=sphere scaled 1.6x, rolling"
  cases="$cases;=box yawed 30 deg, sliding;=sphere at 10 m/s, rolling"
  cases="$cases;=sphere r 0.5 m, rolling 1.5 m/s, cube maps;=box 1 x 0.8 x 1 m, sliding 1.5 m/s, cube maps"
  cases="$cases;=scenes/arch.obj (concave), sliding, cube maps;=arch, 64³ voxels;=arch, 96³ voxels;=arch, 128³ voxels"
  cases="$cases;=arch, 32³ voxels only;=torus, 32³ voxels only"
  "$new" bench --only contact --cases "$cases" --out /tmp/contact >/tmp/contact.txt 2>&1 || tail -5 /tmp/contact.txt | tee -a "$log"
  cat /tmp/contact/bench.md >>"$log"
fi
