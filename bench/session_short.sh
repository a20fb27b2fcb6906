#!/usr/bin/env bash
# The shortest device call for the numbers issues 16, 17 and 18 wait on
# (when little device time is left): the default scene at 1920x1080 4x
# MSAA, 300 frames, with the binary before the clump orientation word
# (issue 17), the binary before the look (issue 16), today's, and today's
# with --editable (issue 18). Usage: bench/session_short.sh HEAD PRE OLD EDITS
set -u
head=$1 pre=$2 old=$3 edits=$4
out=${OUT:-/tmp/out}
mkdir -p "$out"
nvidia-smi --query-gpu=name,driver_version --format=csv | tee "$out/short.txt"
r() {
  local label=$1 b=$2
  shift 2
  echo "== $label" | tee -a "$out/short.txt"
  "$b" render --no-save --frames 300 --fps 60 --size 1920x1080 --msaa 4 "$@" 2>&1 |
    { grep '^field:'; sed -n '/GPU ms per pass/,/all passes/p'; } | tee -a "$out/short.txt"
}
r "before the look (3d5dac4)" "$old"
r "before the orientation word (fd001a8)" "$pre"
r "d3081b2" "$head"
r "runtime edits build, whole field" "$edits"
r "runtime edits build, --editable" "$edits" --editable
