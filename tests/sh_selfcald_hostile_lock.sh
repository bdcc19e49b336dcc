#!/bin/bash
# sh_selfcald_hostile_lock - one selfcald per state directory and control
# socket (issue 14, defect 5).  A second selfcald on the same
# configuration used to start, take the control socket (unlinked and
# bound again) and rewrite passes.txt beside the first.  Every daemon is
# started here, waited for through its socket and stopped by pid.  Checks:
#  - the first daemon replays one pass; a second one on the same
#    configuration (replaying another pass) exits 3 at once with "is in use
#    by another selfcald (pid FIRST" and touches nothing: the socket file
#    is the same inode, passes.txt the same bytes, the first still answers
#    with its pass;
#  - a third on another state directory but the same socket: exit 3,
#    "another process is listening", the socket kept;
#  - the first SIGKILLed (socket file and lock file left behind): a new
#    daemon starts on the same configuration (the lock died with its
#    holder, the stale socket is replaced).
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_lock

"$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-01T04:00:00Z \
  --elements 7178137,0.001,98,346.09502,90,287.574175 --span 600 --rate 5 --mask 5 \
  --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed 1 --gravity 20x20 \
  --refraction 1013.25,15,60 -o "$D/p1.csv" 2>/dev/null || fail "selfcal-sim"
mkdir -p "$D/state" "$D/other"
conf() { # conf FILE STATE_DIR
  cat > "$1" <<CONF
[daemon]
state_dir = $2
control_socket = $D/ctl.sock
# the meteorology the passes were simulated with
[refraction]
pressure_hpa = 1013.25
temperature_c = 15
rh_percent = 60
[station]
lat_deg = 40
lon_deg = 116
h_m = 50
[writeback]
mode = auto
[corrections]
backend = file
file = $2/unit-corr.txt
CONF
}
conf "$D/d.conf" "$D/state"
conf "$D/other.conf" "$D/other"

"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p1.csv" --stay 2>"$D/log" &
PID=$!
wait_estimated 1 60
wait_for "lines('$D/state/passes.txt', 'pass ') == 1" 20 "the pass in passes.txt"
ino=$(stat -c %i "$D/ctl.sock")
sum=$(cksum < "$D/state/passes.txt")

# a second daemon, same configuration
start=$(date +%s.%N)
timeout $((30 * DL)) "$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p1.csv" \
  2>"$D/second.log"; rc=$?
took=$(python3 -c "print('%.2f' % ($(date +%s.%N) - $start))")
echo "second selfcald: exit $rc after $took s: $(grep err "$D/second.log")"
[ $rc -eq 3 ] || fail "a second selfcald on the same configuration: exit $rc (want 3)"
grep -q "is in use by another selfcald (pid $PID, lock $D/state/selfcald.lock)" "$D/second.log" \
  || fail "second selfcald: no clear message naming the first's pid"
[ "$(stat -c %i "$D/ctl.sock")" = "$ino" ] || fail "the control socket was replaced"
[ "$(cksum < "$D/state/passes.txt")" = "$sum" ] || fail "passes.txt was rewritten"
$CTL --json passes > "$D/passes.json" || fail "the first daemon does not answer"
python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['passes']; assert len(p) == 1, p" \
  "$D/passes.json" || fail "the first daemon's passes"

# a third, other state but the same socket
timeout $((30 * DL)) "$B/daemon/selfcald" --stderr --config "$D/other.conf" --replay /dev/null \
  2>"$D/third.log"; rc=$?
echo "third selfcald (same socket): exit $rc: $(grep err "$D/third.log" | head -1)"
[ $rc -eq 3 ] || fail "a selfcald on a live daemon's socket: exit $rc (want 3)"
grep -q "another process is listening on it" "$D/third.log" || fail "third: no clear message"
[ "$(stat -c %i "$D/ctl.sock")" = "$ino" ] || fail "the control socket was replaced by the third"
$CTL status >/dev/null || fail "the first daemon does not answer after the third"

# the first killed: its lock goes with it, its socket file is stale
kill -KILL "$PID"; wait "$PID" 2>/dev/null; PID=
[ -S "$D/ctl.sock" ] || fail "(test) the socket file should be left by SIGKILL"
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay /dev/null --stay 2>"$D/log2" &
PID=$!
wait_for 's is not None' 10 "a new daemon after the first was killed"
grep -q "started: 1 passes" "$D/log2" || fail "the new daemon did not load the pass"
stop_pid "$PID" selfcald; PID=
echo PASS
