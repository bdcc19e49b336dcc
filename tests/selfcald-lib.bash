# selfcald-lib.bash - sourced by the daemon's end-to-end tests (not a test
# itself): waiting for estimated passes, saving the daemon's answers,
# stopping a process by its pid.  Needs CTL (the selfcalctl command), PID
# (the daemon's pid), D (the test's directory) and a fail function.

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
