#!/usr/bin/env bash
# Resident memory of a long `sward render` (issue: no leak): samples every
# 10 s the elapsed seconds, frames done and VmRSS (kB) of the process into
# OUT/rss.txt. Usage: bench/rss_run.sh SWARD_BINARY FRAMES [render options...]
# e.g. bench/rss_run.sh target/release/sward 100000 --size 64x36
set -euo pipefail
bin=$1 frames=$2
shift 2
out=${OUT:-/tmp}
log=$(mktemp)
"$bin" render --fps 60 --no-save --frames "$frames" "$@" >"$log" 2>&1 &
pid=$!
start=$(date +%s)
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  echo "$(($(date +%s) - start)) $(grep -c '^frame' "$log" || true) $rss" >>"$out/rss.txt"
  sleep 10
done
rc=0
wait "$pid" || rc=$?
echo "exit $rc" >>"$out/rss.txt"
tail -25 "$log" >"$out/render_tail.txt"
