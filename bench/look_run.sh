#!/usr/bin/env bash
# The look's cost (issue 16), in one run on one card: the default scene at
# 1920x1080 4x MSAA, 300 frames after warm-up, for each feature switched
# off in turn, and with an older binary (before the look) when given.
# Prints each variant's GPU ms per pass (medians) and the bare-ground share
# of the closeup and trail views (at 1 and 4 samples per pixel).
# SWEEP=gaps runs the short sweep for the denser meadow instead: today,
# the older binary, --density 21 (about the clump count of the old maps),
# one quad per clump and trimmed billboards.
# SWEEP=thin: the coverage modes (--soft-coverage, --no-alpha-to-coverage),
# tiles sorted front to back, and the settings that thin the grass, each
# with its bare-ground shares.
# Usage: [SWEEP=gaps|thin] bench/look_run.sh BINARY [OLD_BINARY]; results in
# $OUT/look.txt.
set -uo pipefail
bin=${1:?usage: bench/look_run.sh BINARY [OLD_BINARY]} old=${2:-}
out=${OUT:-/tmp}
log=$out/look.txt
. "$(dirname "$0")/lib.sh"
run() { frames "$log" "$@"; }
"$bin" info | tee "$log"
run "default" "$bin"
if [ -n "$old" ]; then run "before the look (older binary)" "$old"; fi
if [ "${SWEEP:-}" = thin ]; then
  run "plain alpha-to-coverage" "$bin" --soft-coverage
  run "alpha test" "$bin" --no-alpha-to-coverage
  run "tiles sorted front to back" "$bin" --front-to-back
  run "original images" "$bin" --look-off variety
  thin=("--crossed-quads 1" "--crossed-distance 8" "--density 20" "--lod 20,60,0.3,400" "--crossed-distance 8 --density 20")
  for args in "${thin[@]}"; do
    # shellcheck disable=SC2086
    run "$args" "$bin" $args
  done
  bare_ground "$log" "$bin"
  for args in "${thin[@]}"; do
    # shellcheck disable=SC2086
    bare_ground "$log" "$bin" $args
  done
  exit 0
elif [ "${SWEEP:-}" = gaps ]; then
  run "--density 21" "$bin" --density 21
  run "one quad per clump" "$bin" --crossed-quads 1
  run "trimmed billboards" "$bin" --trim
else
  run "trimmed billboards" "$bin" --trim
  run "no shadows" "$bin" --no-shadows
  run "the paper's AO x environment" "$bin" --ambient paper
  run "one quad per clump" "$bin" --crossed-quads 1
  run "three quads per clump" "$bin" --crossed-quads 3
  run "plain ground and no variety" "$bin" --look-off ground,variety
  run "all off" "$bin" --no-shadows --crossed-quads 1 --look-off ground,variety
fi
bare_ground "$log" "$bin"
