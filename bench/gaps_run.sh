#!/usr/bin/env bash
# The denser meadow's cost and gaps (issue 16), in one run on one card: the
# default scene at 1920x1080 4x MSAA, 300 frames, today's binary against an
# older one (before the look), and today's at --density 21 (about the clump
# count of the old maps); then the bare-ground share of the closeup and
# trail views at 1 and 4 samples per pixel. Also one quad per clump and
# trimmed billboards.
# Usage: bench/gaps_run.sh BINARY OLD_BINARY; results in $OUT/gaps.txt.
set -uo pipefail
bin=${1:?usage: bench/gaps_run.sh BINARY OLD_BINARY} old=${2:?usage: bench/gaps_run.sh BINARY OLD_BINARY}
out=${OUT:-/tmp}
log=$out/gaps.txt
run() { # label binary args...
  local label=$1 b=$2
  shift 2
  echo "== $label" | tee -a "$log"
  "$b" render --no-save --frames 300 --fps 60 --size 1920x1080 --msaa 4 "$@" >"$out/gaps-run.txt" 2>&1 ||
    { echo "FAILED"; tail -5 "$out/gaps-run.txt"; } | tee -a "$log"
  { grep "^field:" "$out/gaps-run.txt"; sed -n '/GPU ms per pass/,/all passes/p' "$out/gaps-run.txt"; } | tee -a "$log"
}
"$bin" info | tee "$log"
run "today" "$bin"
run "before the look (older binary)" "$old"
run "today, --density 21" "$bin" --density 21
run "today, one quad per clump" "$bin" --crossed-quads 1
run "today, trimmed billboards" "$bin" --trim
for cam in closeup trail; do
  for m in 1 4; do
    echo "bare ground, $cam, msaa $m: $("$bin" render --no-save --size 1920x1080 --msaa "$m" --camera "$cam" --debug-view bare-ground 2>&1 | grep -o 'bare ground.*')" | tee -a "$log"
  done
done
