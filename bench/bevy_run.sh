#!/usr/bin/env bash
# The Bevy plugin's cost, in one run on one card: the meadow example's Bevy
# scene at 1920x1080 4x MSAA with and without the grass (--no-grass), each
# timed headless over FRAMES frames after warm-up (`--bench`).
# Usage: bench/bevy_run.sh MEADOW_BINARY [FRAMES]; results in $OUT/bevy.txt.
set -uo pipefail
bin=$1 frames=${2:-300}
out=${OUT:-/tmp}
for variant in "with grass:" "without grass:--no-grass"; do
  name=${variant%%:*} flag=${variant#*:}
  echo "== $name" | tee -a "$out/bevy.txt"
  # shellcheck disable=SC2086
  "$bin" --bench "$frames" --size 1920x1080 --msaa 4 $flag >"$out/bevy-$name.log" 2>&1
  grep -v -E "INFO|WARN" "$out/bevy-$name.log" | tail -20 | tee -a "$out/bevy.txt"
done
