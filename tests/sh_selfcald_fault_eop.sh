#!/bin/bash
# sh_selfcald_fault_eop - the Earth orientation file ([eop] file) missing,
# appearing, going stale and damaged, while the daemon runs on live
# units (the emulator on a pty, the three passes of sh_selfcald_live.sh,
# 2026-03-01..03, at 300 times real time).  Checks, in order:
#  1. configured but missing at start: the daemon starts, says so (log
#     "taken as zero"), status eop.state "missing", faults.eop >= 1; pass 1
#     records "none (zeros)" and zero polar motion;
#  2. the IERS excerpt (data/eop, finals2000A, observed to 2026-03-12)
#     copied in: reloaded (state "loaded", reloads 1, last observed day
#     2026-03-12); pass 2 (2026-03-02) records "observed" and the file's
#     polar motion at its mid-time (2026-03-02 ~04:06 UTC: xp between the
#     days' 0.104991 and 0.105327", yp between 0.389654 and 0.390221", each
#     within 2e-4" for the interpolation's curvature);
#  3. replaced by a copy that ends on 2026-02-20: reloaded; pass 3
#     (2026-03-03) records "past the file's end", status eop.stale true,
#     one more eop fault and the log line; pass 3 still estimated;
#  4. replaced by garbage: refused, "damaged (old table kept)", one more
#     eop fault, the daemon answering.
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_eop
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
SRC=${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
FINALS="$SRC/data/eop/finals2000A-2025-12-to-2026-08.all"
[ -f "$FINALS" ] || fail "no $FINALS"

make_passes 900
start_emu --serial --speed 300 --gap 1500 "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
mkdir -p "$D/state"
CAMPAIGN=yes write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
printf '[eop]\nfile = %s\n' "$D/finals.all" >> "$D/d.conf"
start_daemon "$D/d.conf"
grep -q "taken as zero" "$D/log" || fail "no start-up warning about the missing EOP file"
wait_for "s['eop']['state'] == 'missing' and s['faults']['eop'] >= 1" 10 "eop missing"

wait_estimated 1 30
cp "$FINALS" "$D/finals.tmp" && mv "$D/finals.tmp" "$D/finals.all"
wait_for "s['eop']['state'] == 'loaded' and s['eop']['reloads'] == 1" 10 "the file loaded"
$CTL --json status > "$D/status2.json"
wait_estimated 2 30
faults_before=$(status_get "s['faults']['eop']")
head -82 "$FINALS" > "$D/finals.tmp" && mv "$D/finals.tmp" "$D/finals.all"
wait_for "s['eop']['last_day_utc'] == '2026-02-20' and s['eop']['reloads'] == 2" 10 "the stale file loaded"
wait_estimated 3 30
wait_for "s['eop']['stale'] and s['faults']['eop'] > $faults_before" 10 "pass 3 flagged stale"
$CTL --json status > "$D/status3.json"
faults_before=$(status_get "s['faults']['eop']")
printf 'this is not an EOP file\n' > "$D/finals.tmp" && mv "$D/finals.tmp" "$D/finals.all"
wait_for "s['eop']['state'] == 'damaged (old table kept)' and s['faults']['eop'] > $faults_before" 10 \
  "the damaged file refused"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep "eop:" "$D/log"

python3 -B - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
passes = json.load(open(d + "/passes.json"))["passes"]
s2 = json.load(open(d + "/status2.json"))
s3 = json.load(open(d + "/status3.json"))
def want(ok, what, w, g):
    print("%-58s want %-22s got %s" % (what, w, g))
    assert ok, what
want(len(passes) >= 3, "passes recorded", ">= 3", len(passes))
e = [p["eop_used"] for p in passes[:3]]
want(e[0]["data"] == "none (zeros)" and e[0]["xp_arcsec"] == 0 and e[0]["ut1_utc_s"] == 0,
     "pass 1: no file", "none (zeros), 0", e[0])
want(s2["eop"]["last_observed_day_utc"] == "2026-03-12" and s2["eop"]["format"] == "finals2000A",
     "the excerpt: finals2000A observed to", "2026-03-12", s2["eop"]["last_observed_day_utc"])
want(e[1]["data"] == "observed", "pass 2: data", "observed", e[1]["data"])
want(0.104991 - 2e-4 <= e[1]["xp_arcsec"] <= 0.105327 + 2e-4, "pass 2: xp (arcsec)",
     "0.104991..0.105327", e[1]["xp_arcsec"])
want(0.389654 - 2e-4 <= e[1]["yp_arcsec"] <= 0.390221 + 2e-4, "pass 2: yp (arcsec)",
     "0.389654..0.390221", e[1]["yp_arcsec"])
want(e[2]["data"] == "past the file's end", "pass 3: data", "past the file's end", e[2]["data"])
want(passes[2]["estimated"], "pass 3 estimated all the same", True, passes[2]["estimated"])
want(s3["eop"]["stale"] and s3["eop"]["last_pass_data"] == "past the file's end",
     "status after pass 3: stale", True, s3["eop"])
PY
grep -q "past the file's end" "$D/log" || fail "no log line for the stale file"
echo PASS
