#!/bin/bash
# sh_selfcald_replay - selfcald end to end without hardware: three simulated
# passes with known biases (selfcal-sim) replayed through the daemon's own
# pass / worker / fusion / write-back path into the file corrections
# backend (which applies its corrections to the passes that follow, as a
# unit does).  The daemon is started by this script, waited for through
# its control socket, and stopped by its pid.  Checks: three passes
# estimated; exactly one correction written and verified; the following
# pass sees the corrected values; the fused raw bias within 3 sigma of the
# truth for every component; never a correction outside the policy's
# absolute limits.  Then 20 SIGKILLs at seeded random moments of replays:
# after each, the daemon restarts on its state (a corrupt state file makes
# it refuse to start), and the recorded passes never decrease.
set -u
B=${SELFCAL_BINARY_DIR:?}
D=$(mktemp -d /tmp/sh_selfcald_replay.XXXXXX)
PID=
cleanup() { [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null; rm -rf "$D"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; [ -f "$D/log" ] && tail -20 "$D/log"; exit 1; }
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
command -v python3 >/dev/null || { echo "python3 needed to read the JSON"; exit 77; }

# truth: range 12 m, azimuth 0.5 mrad, elevation -0.3 mrad
make_passes 900
mkdir -p "$D/state"
cat > "$D/d.conf" <<CONF
[daemon]
state_dir = $D/state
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
file = $D/state/unit-corr.txt
CONF
CTL="$B/tools/selfcalctl --socket $D/ctl.sock"

"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p1.csv" --replay "$D/p2.csv" \
  --replay "$D/p3.csv" --stay 2>"$D/log" &
PID=$!
# ready when the socket answers and the three passes are estimated (30 s max)
wait_estimated 3 30
save_answers
$CTL status | grep -q "fused raw bias" || fail "human status"
# the latest pass's report and its TDM, where selfcalctl status points
R="$D/state/reports/latest"
$CTL status | grep -q "latest report: $R/report.html" || fail "status does not point to the report"
test -s "$R/report.html" && test -s "$R/report.json" || fail "no report in $R"
grep -q "<svg" "$R/report.html" || fail "the report has no plot"
head -1 "$R/pass.tdm" | grep -q "^CCSDS_TDM_VERS" || fail "no TDM export of the pass"
stop_pid $PID selfcald; PID=

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
passes = [p for p in json.load(open(d + "/passes.json"))["passes"] if p["estimated"]]
truth = [12.0, 0.5e-3, -0.3e-3]
f = st["fused"]
ok = True
assert f["valid"] and f["passes"] == 3, f
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    ok &= abs(z) < 3
assert len(corr) == 1 and corr[0]["result"] == "verified", corr
c = corr[0]["new"]
print("written:", c)
assert abs(c[0]) <= 500 and abs(c[1]) <= 20e-3 and abs(c[2]) <= 20e-3
assert st["writeback"]["corrections"] == c
# the pass after the write carried the corrected values: it saw b + c
p3 = passes[-1]
assert p3["corrections_in_force"] == c, p3
for k in (0, 2):  # components corrected (azimuth: sigma above its limit)
    seen = p3["bias_m_rad_rad"][k]
    assert abs(seen - (truth[k] + c[k])) < 3 * p3["sigma_m_rad_rad"][k], (k, seen)
sys.exit(0 if ok else 1)
PY

# kill tests: replays SIGKILLed at seeded random moments, restarted each time
RANDOM=4242
prev=0
for k in $(seq 1 20); do
  "$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p$(( k % 3 + 1 )).csv" 2>>"$D/log" &
  PID=$!
  sleep "0.$(printf '%03d' $(( RANDOM % 700 )))"
  kill -KILL $PID 2>/dev/null; wait $PID 2>/dev/null; PID=
  "$B/daemon/selfcald" --check --config "$D/d.conf" 2>>"$D/log" || fail "config check"
  # a restart must load the state: it replays nothing and exits 0
  "$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay /dev/null 2>"$D/restart.log"
  grep -q "^selfcald: err: state" "$D/restart.log" && fail "kill $k: state corrupt: $(cat "$D/restart.log")"
  n=$(grep -c '^pass ' "$D/state/passes.txt" 2>/dev/null || echo 0)
  [ "$n" -ge "$prev" ] || fail "kill $k: passes went from $prev to $n"
  prev=$n
done
echo "after 20 kills: $prev passes on record, state intact"
echo PASS
