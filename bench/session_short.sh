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
. "$(dirname "$0")/lib.sh"
r() { frames "$out/short.txt" "$@"; }
r "before the look (3d5dac4)" "$old"
r "before the orientation word (fd001a8)" "$pre"
r "d3081b2" "$head"
r "runtime edits build, whole field" "$edits"
r "runtime edits build, --editable" "$edits" --editable
