#!/bin/bash
# sh_selfcald_hostile_proposal - a proposal the policy has withdrawn cannot
# be approved (issue 14, defect 3).  After a disagreeing pass the status
# said policy "recent passes disagree" and proposal true, and `selfcalctl
# approve` wrote the old proposal.  Write-back mode propose, file backend;
# the daemon is started here, waited for through its socket and stopped by
# pid.  Checks:
#  (1) passes 1 and 2 agree (truth range 12 m, azimuth 0.5 mrad, elevation
#      -0.3 mrad): a proposal; pass 3 disagrees (range 60 m): the log says
#      the proposal was withdrawn after it was made, the status has no
#      proposal and policy "recent passes disagree"; approve exits 1 with
#      the reason; nothing written (no correction, the unit file
#      untouched);
#  (2) a fresh state, passes 1 and 2: a proposal; SIGHUP with min_passes
#      = 3 (the policy no longer allows it, the proposal still shown):
#      approve exits 1, "the policy no longer allows", nothing written.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_proposal

make_passes 900
"$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-03T04:00:00Z \
  --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 --rate 10 --mask 5 \
  --bias 60,0.5,-0.3 --sigma 5,0.14,0.14 --seed 3 --gravity 20x20 \
  --refraction 1013.25,15,60 -o "$D/bad.csv" 2>/dev/null || fail "selfcal-sim bad pass"
conf() { # conf FILE STATE_DIR [EXTRA WRITEBACK KEY]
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
mode = propose
${3:-}
[corrections]
backend = file
file = $2/unit-corr.txt
CONF
}
nothing_written() { # nothing_written STATE_DIR WHAT
  $CTL --json corrections > "$D/corr.json" || fail "corrections"
  python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['corrections']; assert c == [], c" \
    "$D/corr.json" || fail "$2: a correction was written"
  if [ -s "$1/unit-corr.txt" ]; then
    ! grep -v '^#' "$1/unit-corr.txt" | grep -q '[1-9]' || fail "$2: the unit file holds a correction: $(cat "$1/unit-corr.txt")"
  fi
}

# ---- (1) the proposal withdrawn by a disagreeing pass ------------------------
mkdir -p "$D/s1"
conf "$D/d1.conf" "$D/s1"
"$B/daemon/selfcald" --stderr --config "$D/d1.conf" --replay "$D/p1.csv" --replay "$D/p2.csv" \
  --replay "$D/bad.csv" --stay 2>"$D/log" &
PID=$!
wait_estimated 3 90
wait_for "$SETTLED" 30 "the daemon settled after 3 passes"
$CTL --json status > "$D/status1.json" || fail "status"
python3 - "$D/log" "$D/status1.json" <<'PY' || fail "(1) the proposal was not withdrawn"
import json, sys
log = open(sys.argv[1]).read().splitlines()
st = json.load(open(sys.argv[2]))
def at(s):
    for i, l in enumerate(log):
        if s in l:
            return i
    raise SystemExit("no log line with '%s'" % s)
made, p3, gone = at("write-back: proposal "), at("pass 3:"), at("proposal withdrawn")
print("log lines: proposal %d, pass 3 %d, withdrawn %d: %s" % (made, p3, gone, log[gone]))
assert made < p3 <= gone, (made, p3, gone)
wb = st["writeback"]
print("status: proposal %s, policy '%s'" % (wb["proposal"], wb["policy"]))
assert wb["proposal"] is False and wb["policy"] == "recent passes disagree", wb
PY
out=$($CTL approve 2>"$D/approve.err"); rc=$?
echo "approve after the disagreeing pass: exit $rc: $out $(cat "$D/approve.err")"
[ $rc -eq 1 ] || fail "(1) approve after the withdrawal: exit $rc (want 1)"
grep -q "refused: no proposal to approve; policy: recent passes disagree" "$D/approve.err" \
  || fail "(1) approve: no reason given"
wait_for "$SETTLED" 20 "settled after approve"
nothing_written "$D/s1" "(1)"
stop_pid "$PID" selfcald; PID=

# ---- (2) the policy changed under the proposal: re-checked at approval -------
mkdir -p "$D/s2"
conf "$D/d2.conf" "$D/s2"
"$B/daemon/selfcald" --stderr --config "$D/d2.conf" --replay "$D/p1.csv" --replay "$D/p2.csv" \
  --stay 2>"$D/log2" &
PID=$!
wait_estimated 2 60
wait_for "$SETTLED and s['writeback']['proposal']" 30 "a proposal after 2 passes"
conf "$D/d2.conf" "$D/s2" "min_passes = 3"
kill -HUP "$PID"
wait_for "lines('$D/log2', 'selfcald: notice: configuration reloaded')" 20 "the reload"
out=$($CTL approve 2>"$D/approve2.err"); rc=$?
echo "approve after the reload: exit $rc: $out $(cat "$D/approve2.err")"
[ $rc -eq 1 ] || fail "(2) approve of a proposal the policy no longer allows: exit $rc (want 1)"
grep -q "refused: the policy no longer allows the proposal: too few passes fused" "$D/approve2.err" \
  || fail "(2) approve: no reason given"
wait_for "$SETTLED and not s['writeback']['proposal']" 20 "the proposal gone after the refusal"
nothing_written "$D/s2" "(2)"
stop_pid "$PID" selfcald; PID=
echo PASS
