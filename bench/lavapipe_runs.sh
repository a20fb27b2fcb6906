#!/usr/bin/env bash
# The same runs as gpu_runs.sh at test size, for lavapipe (software Vulkan).
# Usage: bench/lavapipe_runs.sh PATH/TO/sward OUTDIR
set -u
bin=$1
out=$2
mkdir -p "$out"
run() {
  local name=$1
  shift
  echo "=== $name: sward render $*" | tee -a "$out/log.txt"
  "$bin" render --no-save "$@" 2>&1 | grep -v '^frame\|^  collisions\|XDG_RUNTIME_DIR' | tee -a "$out/log.txt"
}
"$bin" info 2>&1 | grep -v XDG_RUNTIME_DIR | tee -a "$out/log.txt"
run default-collisions --size 320x180 --msaa 4 --frames 60
run default-collisions-flat-lighting --size 320x180 --msaa 4 --frames 60 --lighting flat
run big-1M-18-colliders --size 320x180 --msaa 4 --frames 20 --terrain-size 240 --extra-colliders 16
