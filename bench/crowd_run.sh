#!/usr/bin/env bash
# Crowds (issue 17), in one run on one card: `sward bench`'s collider sweep
# (1 -> 4,096 rolling balls of one mesh over a 1M-clump field, 1920x1080
# 4x MSAA), then the herd scene (600 capsules) rendered for 300 frames.
# Prints the GPU ms per pass, the coarse phase's CPU ms and the contacts.
# Usage: bench/crowd_run.sh BINARY [COLLIDERS]; results in $OUT/crowd.txt
# and $OUT/crowd-bench/.
set -uo pipefail
bin=${1:?usage: bench/crowd_run.sh BINARY [COLLIDERS]}
counts=${2:-1,16,256,1024,4096}
out=${OUT:-/tmp}
log=$out/crowd.txt
"$bin" info | tee "$log"
"$bin" bench --only colliders --colliders "$counts" --frames 60 --warmup 15 --out "$out/crowd-bench" >"$out/crowd-bench.txt" 2>&1 ||
  { echo "bench FAILED"; tail -5 "$out/crowd-bench.txt"; } | tee -a "$log"
cat "$out/crowd-bench/bench.md" 2>/dev/null | tee -a "$log"
echo "== herd (scenes/herd.toml), 300 frames" | tee -a "$log"
"$bin" render --no-save --scene scenes/herd.toml --frames 300 --fps 60 --size 1920x1080 --msaa 4 >"$out/herd-run.txt" 2>&1 ||
  { echo "FAILED"; tail -5 "$out/herd-run.txt"; } | tee -a "$log"
{ grep "^field:" "$out/herd-run.txt"; grep -A1 "^frame 299" "$out/herd-run.txt"; sed -n '/GPU ms per pass/,$p' "$out/herd-run.txt"; } | tee -a "$log"
