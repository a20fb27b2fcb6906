#!/usr/bin/env bash
# The device call for the numbers issues 16 and 17 wait on, cut to about
# five minutes (when device time is short): the default scene at 1920x1080
# 4x MSAA, 300 frames, with the binary before the look (issue 16's frame
# budget), today's, today's trimmed, the binary before the clump
# orientation word and the one after it (issue 17); the bare-ground shares
# at 1080p; the streamed worlds 1 and 16 km; the crowd sweep; the herd.
# Each part's output lands in $OUT as it finishes, so a run cut short
# still brings back what it measured.
# MIN=1 keeps the frame budget (before the look against today), a shorter
# flight over the 1 and 16 km worlds and the crowd sweep at 1, 1,024 and
# 4,096 colliders: about three minutes.
# Usage: [MIN=1] bench/session_core.sh TODAY PRE_ORIENTATION POST_ORIENTATION BEFORE_LOOK
set -u
min=${MIN:-}
cur=$1 pre=$2 head=$3 old=$4
out=${OUT:-/tmp/out}
work=/tmp/core
mkdir -p "$out" "$work"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$out/info.txt"
"$cur" info 2>&1 | tee -a "$out/info.txt"
. "$(dirname "$0")/lib.sh"
r() { frames "$out/frames.txt" "$@"; }
r "before the look (3d5dac4)" "$old"
r "today" "$cur"
if [ -z "$min" ]; then
r "today, trimmed billboards (--trim)" "$cur" --trim
r "before the orientation word (fd001a8)" "$pre"
r "after the orientation word (d3081b2)" "$head"
bare_ground "$out/frames.txt" "$cur"
fi
frames=300 counts=1,64,1024,4096
if [ -n "$min" ]; then frames=150 counts=1,1024,4096; fi
timeout 120 "$cur" bench --only stream --worlds 1024,16384 --fly-speed 20 --frames "$frames" --warmup 10 --out "$work/stream" >"$work/stream.txt" 2>&1
{ tail -20 "$work/stream.txt"; cat "$work/stream/bench.md"; } >"$out/stream.txt" 2>&1
timeout 120 "$cur" bench --only colliders --colliders "$counts" --frames 60 --warmup 15 --out "$work/crowd" >"$work/crowd.txt" 2>&1
{ tail -20 "$work/crowd.txt"; cat "$work/crowd/bench.md"; } >"$out/crowd.txt" 2>&1
[ -n "$min" ] && { ls -la "$out"; exit 0; }
echo "== herd (scenes/herd.toml), 300 frames" >>"$out/crowd.txt"
timeout 60 "$cur" render --no-save --scene scenes/herd.toml --frames 300 --fps 60 --size 1920x1080 --msaa 4 >"$work/herd.txt" 2>&1
{ grep "^field:" "$work/herd.txt"; sed -n '/GPU ms per pass/,$p' "$work/herd.txt"; } >>"$out/crowd.txt"
ls -la "$out"
