#!/usr/bin/env bash
# Where the grass pass's time goes, for issue 16's trimmed billboards: the
# default scene's meadow camera, 300 frames at 60 Hz, full quads and
# trimmed (--trim), at 1920x1080 with 4x and 1x MSAA and at 320x180 1x
# (a sixth of the pixels: what stays is vertex and set-up work).
# Usage: [FRAMES=N] bench/trim_probe.sh BINARY
set -u
frames=${FRAMES:-300}
b=$1
out=${OUT:-/tmp/out}
mkdir -p "$out"
log="$out/trim_probe.txt"
for size in 1920x1080 320x180; do
  for m in 4 1; do
    [ "$size" = 320x180 ] && [ "$m" = 4 ] && continue
    for trim in "" --trim; do
      echo "== $size msaa $m ${trim:-full quads}" | tee -a "$log"
      "$b" render --no-save --frames "$frames" --fps 60 --size "$size" --msaa "$m" $trim >"$log.run" 2>&1 ||
        { echo FAILED; tail -5 "$log.run"; } | tee -a "$log"
      sed -n '/GPU ms per pass/,/all passes/p' "$log.run" | tee -a "$log"
    done
  done
done
