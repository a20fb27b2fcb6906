#!/usr/bin/env bash
# Issue 13's measurements in one run on one card: the frame loop before
# (an older sward binary that waits for the GPU every frame) and after (the
# grass layer, two frames in flight), then `sward bench --only loop`.
# Usage: bench/loop_run.sh NEW_BINARY [OLD_BINARY]; results under $OUT.
set -uo pipefail
new=$1 old=${2:-}
out=${OUT:-/tmp}
now() { date +%s.%N; }
secs() { # binary frames: wall seconds of `render --no-save` at 1080p 4x MSAA
  local t0
  t0=$(now)
  "$1" render --no-save --frames "$2" --fps 60 --size 1920x1080 >"$out/render.txt" 2>&1
  awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }'
}
wall() { # binary label: frames/s over 600 frames, setup (a 1-frame run) subtracted
  local one many
  one=$(secs "$1" 1)
  many=$(secs "$1" 601)
  awk -v l="$2" -v a="$one" -v b="$many" 'BEGIN { printf "%s: 600 frames in %.3f s = %.1f frames/s (setup %.2f s)\n", l, b - a, 600 / (b - a), a }' | tee -a "$out/loop.txt"
  tail -12 "$out/render.txt" >>"$out/loop.txt"
}
"$new" info | tee "$out/loop.txt"
if [ -n "$old" ]; then wall "$old" before; fi
wall "$new" after
"$new" bench --only loop --frames 300 --warmup 30 --out "$out/bench-loop" >"$out/bench_loop.txt" 2>&1
tail -30 "$out/bench_loop.txt" >>"$out/loop.txt"
