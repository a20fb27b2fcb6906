# Shared by the device scripts (source it): one render of the default
# sweep's settings, summarised, and the bare-ground shares.

# frames LOG LABEL BINARY ARGS...: 300 frames at 60 Hz, 1920x1080 4x MSAA
# (ARGS may override); the field line and the GPU ms per pass (medians)
# are appended to LOG under "== LABEL", and the run's own output is kept
# beside LOG as LOG.run (or in $RUNLOG).
frames() {
  local log=$1 label=$2 b=$3
  shift 3
  echo "== $label" | tee -a "$log"
  "$b" render --no-save --frames 300 --fps 60 --size 1920x1080 --msaa 4 "$@" >"${RUNLOG:-$log.run}" 2>&1 ||
    { echo "FAILED"; tail -5 "${RUNLOG:-$log.run}"; } | tee -a "$log"
  { grep '^field:' "${RUNLOG:-$log.run}"; sed -n '/GPU ms per pass/,/all passes/p' "${RUNLOG:-$log.run}"; } | tee -a "$log"
}

# bare_ground LOG BINARY ARGS...: the magenta share of the closeup and trail
# views' lower halves at 1080p, 1 and 4 samples per pixel
# (`--debug-view bare-ground`), with the render options ARGS.
bare_ground() {
  local log=$1 b=$2 cam m
  shift 2
  for cam in closeup trail; do
    for m in 1 4; do
      echo "bare ground${*:+ $*}, $cam, msaa $m: $("$b" render --no-save --size 1920x1080 --msaa "$m" --camera "$cam" --debug-view bare-ground "$@" 2>&1 | grep -o 'bare ground.*')" | tee -a "$log"
    done
  done
}
