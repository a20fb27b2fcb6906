#!/usr/bin/env bash
# Timing runs on a real GPU (for the issue notes and docs/PERFORMANCE.md).
# Usage: bench/gpu_runs.sh PATH/TO/sward OUTDIR
# Renders of every shipped scene, then `sward bench` in two parts (so a time
# limit on the second part keeps the first part's results).
set -u
bin=$1
out=$2
mkdir -p "$out"
run() {
  local name=$1
  shift
  echo "=== $name: sward render $*" | tee -a "$out/log.txt"
  "$bin" render --no-save "$@" 2>&1 | grep -v '^frame\|^  collisions\|^  culling' | tee -a "$out/log.txt"
}
"$bin" info 2>&1 | tee -a "$out/log.txt"
nvidia-smi --query-gpu=name,driver_version --format=csv 2>&1 | tee -a "$out/log.txt"
run default --size 1920x1080 --msaa 4 --frames 60
run default-paper-culling --size 1920x1080 --msaa 4 --frames 60 --culling paper
run crowd --scene scenes/crowd.toml --size 1920x1080 --msaa 4 --frames 60
run hillside --scene scenes/hillside.toml --size 1920x1080 --msaa 4 --frames 60
"$bin" render --size 1280x720 --frames 1 --out "$out" > "$out/frame-log.txt" 2>&1
"$bin" bench --only ceilings,clumps,colliders,baselines --frames 20 --warmup 5 --out "$out/bench-a" 2>&1 | tee -a "$out/log.txt"
"$bin" bench --only resolution,msaa,culling --frames 20 --warmup 5 --out "$out/bench-b" 2>&1 | tee -a "$out/log.txt"
ls -la "$out" "$out"/bench-*
