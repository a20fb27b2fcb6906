#!/usr/bin/env bash
# Timing runs of `sward render` on a real GPU (used for the issue notes and
# docs/PERFORMANCE.md). Usage: bench/gpu_runs.sh PATH/TO/sward OUTDIR
set -u
bin=$1
out=$2
mkdir -p "$out"
run() {
  local name=$1
  shift
  echo "=== $name: sward render $*" | tee -a "$out/log.txt"
  "$bin" render --no-save "$@" 2>&1 | grep -v '^frame\|^  collisions' | tee -a "$out/log.txt"
}
"$bin" info 2>&1 | tee -a "$out/log.txt"
nvidia-smi --query-gpu=name,driver_version --format=csv 2>&1 | tee -a "$out/log.txt"
run default-collisions --size 1920x1080 --msaa 4 --frames 60
run default-collisions-flat-lighting --size 1920x1080 --msaa 4 --frames 60 --lighting flat
run big-1M-18-colliders --size 1920x1080 --msaa 4 --frames 60 --terrain-size 240 --extra-colliders 16
run huge-4M-64-colliders --size 1920x1080 --msaa 4 --frames 60 --terrain-size 480 --extra-colliders 62 --pool 131072
"$bin" render --size 1280x720 --frames 1 --out "$out" > "$out/frame-log.txt" 2>&1
run default-no-collisions --size 1920x1080 --msaa 4 --frames 60 --no-collisions
run default-msaa1 --size 1920x1080 --msaa 1 --frames 60
"$bin" bench --size 1920x1080 --msaa 4 --frames 20 --warmup 5 --out "$out/bench" 2>&1 | tee -a "$out/log.txt"
ls -la "$out" "$out/bench"
