# selfcald-lib.bash - sourced by the daemon's end-to-end tests (not a test
# itself): the common start of a test (test_setup), waiting for estimated
# passes, saving the daemon's answers, stopping a process by its pid.
# After test_setup: B (the build directory), D (the test's directory), PID
# and EPID (the daemon's and the emulator's pids, killed on exit), CTL
# (the selfcalctl command) and fail.

# test_setup NAME: B from SELFCAL_BINARY_DIR, a fresh D, the exit trap
# (kill PID and EPID, remove D), CTL; exit 77 (skipped) without python3,
# which reads the daemon's JSON
test_setup() {
  B=${SELFCAL_BINARY_DIR:?}
  D=$(mktemp -d "/tmp/$1.XXXXXX")
  PID=
  EPID=
  trap test_cleanup EXIT
  CTL="$B/selfcalctl --socket $D/ctl.sock"
  command -v python3 >/dev/null || { echo "python3 needed to read the JSON"; exit 77; }
}
test_cleanup() {
  [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null
  [ -n "$EPID" ] && kill -KILL "$EPID" 2>/dev/null
  rm -rf "$D"
}
# fail WHAT: say it, show the daemon's last log lines, exit 1
fail() { echo "FAIL: $*"; [ -f "$D/log" ] && tail -30 "$D/log"; exit 1; }

# make_passes SPAN_S: three simulated passes of the seed's orbit (truth:
# range 12 m, azimuth 0.5 mrad, elevation -0.3 mrad) on three days, as
# $D/p1.csv .. $D/p3.csv, with the tropospheric refraction of the standard
# atmosphere that the daemon's pipeline removes by default (needs B, the
# build directory)
make_passes() {
  local i
  for i in 1 2 3; do
    "$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-0${i}T04:00:00Z \
      --elements 7178137,0.001,98,346.09502,90,287.574175 --span "$1" --rate 10 --mask 5 \
      --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed $i --gravity 20x20 \
      --refraction 1013.25,15,60 -o "$D/p$i.csv" \
      2>/dev/null || fail "selfcal-sim pass $i"
  done
}

# wait_estimated N SECONDS: until selfcalctl reports N estimated passes
wait_estimated() {
  local want=$1 secs=$2 t
  for t in $(seq 1 $((secs * 10))); do
    n=$($CTL --json status 2>/dev/null | python3 -c \
        'import json,sys; print(json.load(sys.stdin)["pass"]["estimated"])' 2>/dev/null)
    [ "${n:-0}" -ge "$want" ] && return 0
    kill -0 "$PID" 2>/dev/null || fail "selfcald died"
    sleep 0.1
  done
  fail "$want passes not estimated in $secs s (got ${n:-none})"
}

# save_answers: status, corrections and passes as JSON in $D
save_answers() {
  $CTL --json status > "$D/status.json" || fail "status"
  $CTL --json corrections > "$D/corr.json" || fail "corrections"
  $CTL --json passes > "$D/passes.json" || fail "passes"
}

# stop_pid PID WHAT: SIGTERM, wait, and require exit status 0
stop_pid() {
  local rc
  kill -TERM "$1"; wait "$1"; rc=$?
  [ $rc -eq 0 ] || fail "$2 exit status $rc after SIGTERM"
}
