#!/usr/bin/env bash
# What each part of the default meadow costs on a GPU, and what cheaper
# settings would leave of its gaps: the default scene's meadow camera at
# 1920x1080 4x MSAA, 300 frames at 60 Hz, today's binary with one setting
# changed at a time, the binary before the look (3d5dac4) first, and the
# bare-ground shares (1 sample per pixel, the strict measure) of the
# settings that thin the grass.
# Usage: bench/look_variants.sh TODAY BEFORE_LOOK
set -u
cur=$1 old=$2
out=${OUT:-/tmp/out}
mkdir -p "$out"
log="$out/variants.txt"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/info.txt"
. "$(dirname "$0")/lib.sh"
frames "$log" "before the look (3d5dac4)" "$old"
frames "$log" "today" "$cur"
while read -r label args; do
  # shellcheck disable=SC2086
  frames "$log" "$label: $args" "$cur" $args
done <<'LIST'
tiles-sorted --front-to-back
alpha-test --no-alpha-to-coverage
one-quad --crossed-quads 1
crossed-8m --crossed-distance 8
density-20 --density 20
lod-20-60 --lod 20,60,0.3,400
thinner --crossed-distance 8 --density 20
original-images --look-off variety
LIST
for args in "" "--crossed-quads 1" "--crossed-distance 8" "--density 20" "--lod 20,60,0.3,400" "--crossed-distance 8 --density 20"; do
  for cam in closeup trail; do
    # shellcheck disable=SC2086
    echo "bare ground ${args:-today}, $cam, 1 spp: $("$cur" render --no-save --size 1920x1080 --msaa 1 --camera "$cam" --debug-view bare-ground $args 2>&1 | grep -o 'bare ground.*')" | tee -a "$log"
  done
done
