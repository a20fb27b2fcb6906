#!/usr/bin/env bash
# Issue 31 in one call on the GPU machine: the contact sweep (every shape
# with the distance volumes and with the paper's cube maps, then the
# causes), the (b) baselines (each collider model at 250k clumps), the herd
# with each model (600 capsules: the collision pass of a crowd), and the
# README's pictures (the default scene's ball and torus at t = 4 s).
# Usage: bench/contact_gpu.sh [BINARY]; results in $OUT.
set -uo pipefail
out=${OUT:-/tmp/out}
mkdir -p "$out"
log=$out/contact.txt
b=${1:-target/release/sward}
export RUNLOG=/tmp/contact-frames.run
. "$(dirname "$0")/lib.sh"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$log"
"$b" bench --only contact --out /tmp/contact >/tmp/contact.txt 2>&1 || tail -5 /tmp/contact.txt | tee -a "$log"
cat /tmp/contact/bench.md >>"$log"
"$b" bench --only baselines --cases "(b)" --out /tmp/baselines >/tmp/baselines.txt 2>&1 || tail -5 /tmp/baselines.txt | tee -a "$log"
cat /tmp/baselines/bench.md >>"$log"
for m in volumes cube-maps; do
  frames "$log" "herd, --colliders $m" "$b" --scene scenes/herd.toml --colliders "$m"
done
for m in volumes cube-maps; do
  "$b" render --camera contact --frames 241 --size 960x540 --colliders "$m" --out "/tmp/pic-$m" >/dev/null 2>&1
  cp "/tmp/pic-$m/frame_0240.png" "$out/contact-$m.png"
done
