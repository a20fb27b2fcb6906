#!/usr/bin/env bash
# Issue 30 before and after, in one call on one card: for each binary
# (NAME=PATH), the default meadow and closeup, the herd, 923k clumps with
# 1,000 movers, the open world flying, the default scene at 320x180 1x (the
# terrain pass without its pixels), `bench --only colliders` (1 -> 4,096
# over 1.09M clumps, with COLLIDERS) and `bench --only loop` (CPU).
# Usage: bench/crowd_lod.sh NAME=BINARY ...; results in $OUT/crowd-lod.txt.
set -uo pipefail
out=${OUT:-/tmp/out}
mkdir -p "$out"
log=$out/crowd-lod.txt
export RUNLOG=/tmp/crowd-lod.run
. "$(dirname "$0")/lib.sh"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$log"
# frames, then the last frame's culling and collision lines.
f() {
  frames "$@"
  grep -E '^  (culling|collisions):' "$RUNLOG" | tail -2 | tee -a "$log"
}
for pair in "$@"; do
  name=${pair%%=*} b=${pair#*=}
  echo "#### $name" | tee -a "$log"
  f "$log" "$name: default meadow" "$b"
  f "$log" "$name: closeup" "$b" --camera closeup
  f "$log" "$name: herd" "$b" --scene scenes/herd.toml
  f "$log" "$name: 923k clumps + 1,000 movers" "$b" --terrain-size 215 --extra-colliders 1000
  f "$log" "$name: open world, flying 20 m/s" "$b" --scene scenes/open-world.toml --fly 20
  echo "== $name: default 320x180 1x (terrain: $("$b" render --no-save --frames 120 --size 320x180 --msaa 1 2>&1 | grep -E '^  terrain ' | tail -1))" | tee -a "$log"
  if [ -n "${COLLIDERS:-}" ]; then
    "$b" bench --only colliders --colliders "$COLLIDERS" --frames 40 --warmup 10 --out "/tmp/bench-$name" >"/tmp/bench-$name.txt" 2>&1 ||
      { echo "bench FAILED"; tail -5 "/tmp/bench-$name.txt"; } | tee -a "$log"
    cat "/tmp/bench-$name/bench.md" 2>/dev/null | tee -a "$log"
  fi
  echo "== $name: bench --only loop (CPU ms per frame)" | tee -a "$log"
  timeout 120 "$b" bench --only loop --frames 60 --warmup 10 --out "/tmp/loop-$name" >"/tmp/loop-$name.txt" 2>&1
  grep -iE "prepare|record|cpu" "/tmp/loop-$name/bench.md" 2>/dev/null | head -20 | tee -a "$log"
done
