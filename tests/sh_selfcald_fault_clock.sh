#!/bin/bash
# sh_selfcald_fault_clock - the host clock jumping by an hour, without
# touching this machine's clock: the daemon runs under the LD_PRELOAD shim
# tests/shim/clockstep.c, which adds to CLOCK_REALTIME, gettimeofday() and
# time() the seconds written in a file (CLOCK_MONOTONIC unchanged, as in a
# real step).  The emulator (150 times real time, unit time tags, 900 s
# = 6 s of wall time between passes) plays the three passes of
# sh_selfcald_live.sh; when pass 2 is half read (3000 of its ~7500
# samples), the test writes 3600 into the file.  The timing budget: the
# step must reach the daemon while pass 2 is still being read, i.e. in the
# 4500 samples after the wait saw 3000: 3 s of wall time at 150 times
# (1.5 s at 300 times, of which the wait's poll and the daemon took 0.1-0.2
# s, on a loaded machine and under ASan with three CPU hogs).  And the
# write-back after pass 2's second piece must be verified before pass 3
# begins, or pass 3 too is kept out of the fusion: it goes out T after the
# daemon sees the piece end (1 s after its last sample; T, the estimate
# and the fusion, 0.3-1.5 s measured, 1.5 s seen on a loaded CI machine),
# pass 3 starts 6 s after that sample: T < 5 s (T < 4 s at 300 times with
# 5 s gaps).  Both
# processes are started here, waited for and stopped by pid.  Checks: the daemon alive and answering; exactly
# one clock fault and its log line "host clock stepped by +3600"; the pass
# in progress ends at the step, is recorded and NOT fused
# ("fused_excluded", "excluded_because": host clock stepped), the rest of
# pass 2 is a new pass; the fused estimate counts only the passes not
# excluded, no correction names the excluded pass, every correction
# verified; the samples' time tags (the timing system's, in the frames)
# are unaffected: pass 3 begins exactly (1 us) the CSV's day and seconds
# after pass 2, and pass 2's two pieces join up to the CSV's end of pass 2
# (100 ms: one sample interval); fused within 3 sigma.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_clock
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
SHIM=$(shim_clockstep) || exit 1
# an ASan build's daemon wants its runtime first: the shim then goes after it
PRE=$SHIM
if ldd "$B/daemon/selfcald" 2>/dev/null | grep -q libasan; then
  PRE="$(ldd "$B/daemon/selfcald" | awk '/libasan/ {print $3}'):$SHIM"
fi

make_passes 900
echo 0 > "$D/offset"
start_emu --serial --speed 150 --gap 900 "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
start_daemon "$D/d.conf" LD_PRELOAD="$PRE" SHIM_CLOCK_FILE="$D/offset"
# the shim is in force: the daemon's start-up time is this machine's
wait_estimated 1 30
wait_for 's["pass"]["active"] and s["pass"]["samples"] > 3000' 20 "pass 2 half read"
echo 3600 > "$D/offset.tmp" && mv "$D/offset.tmp" "$D/offset"
wait_for 's["faults"]["clock"] >= 1' 10 "the clock step seen"
wait_estimated 3 40
wait_for 'not s["pass"]["active"] and s["pass"]["ended"] == s["pass"]["estimated"] + s["pass"]["unusable"] and s["pass"]["ended"] >= 4' 20 \
  "every pass recorded"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep "host clock stepped" "$D/log"
[ "$(grep -c "host clock stepped by +3600" "$D/log")" -ge 1 ] || fail "no log line 'host clock stepped by +3600'"

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys, datetime
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
allp = json.load(open(d + "/passes.json"))["passes"]
truth = [12.0, 0.5e-3, -0.3e-3]
bad = []
def want(ok, what, w, g):
    if not ok:
        bad.append("%s: want %s, got %s" % (what, w, g))
def csv_times(f):
    rows = [l.split(",")[0] for l in open(f) if l[0].isdigit()]
    s = lambda r: (datetime.datetime.strptime(r[:23], "%Y-%m-%dT%H:%M:%S.%f") - datetime.datetime(2026, 1, 1)).total_seconds()
    return s(rows[0]), s(rows[-1])
c2, c3 = csv_times(d + "/p2.csv"), csv_times(d + "/p3.csv")
for p in allp:
    print("pass %d: %s, %d samples, t_start %.3f, %.1f s, ended by %s, estimated %s, excluded %s %s" % (p["id"], p["quality"], p["samples"], p["t_start_tai_s"], p["duration_s"], p["ended_by"], p["estimated"], p.get("fused_excluded"), p.get("excluded_because", "")))
want(st["faults"]["clock"] == 1, "clock faults", 1, st["faults"]["clock"])
exc = [p for p in allp if p.get("fused_excluded")]
want(len(exc) == 1 and "clock" in exc[0].get("excluded_because", ""), "one pass excluded because of the clock step", 1, [(p["id"], p.get("excluded_because")) for p in exc])
t0 = min(p["t_start_tai_s"] for p in allp)
day = lambda p: int(round((p["t_start_tai_s"] - t0) / 86400.0))
p2 = sorted([p for p in allp if day(p) == 1 and p["samples"] > 10], key=lambda p: p["t_start_tai_s"])
p3 = [p for p in allp if day(p) == 2 and p["samples"] > 10]
want(len(p2) == 2, "pass 2 in two pieces (before and after the step)", 2, len(p2))
if len(p2) == 2 and p3:
    a, b = p2
    want(exc and exc[0]["id"] == a["id"], "the piece before the step is the excluded one", a["id"], [p["id"] for p in exc])
    want(not b.get("fused_excluded"), "the piece after the step is fused", False, b.get("fused_excluded"))
    # unit time tags: the same CSV seconds apart whatever the host clock did
    dt_csv = c3[0] - c2[0]
    dt_got = p3[0]["t_start_tai_s"] - a["t_start_tai_s"]
    want(abs(dt_got - dt_csv) < 1e-6, "pass 3 start - pass 2 start (unit tags) = CSV", "%.6f" % dt_csv, "%.6f" % dt_got)
    end_b = b["t_start_tai_s"] + b["duration_s"] - a["t_start_tai_s"]
    want(abs(end_b - (c2[1] - c2[0])) < 0.1 + 1e-6, "pass 2's second piece ends at the CSV's end", "%.3f" % (c2[1] - c2[0]), "%.3f" % end_b)
    gap = b["t_start_tai_s"] - (a["t_start_tai_s"] + a["duration_s"])
    want(0 < gap < 0.5, "the pieces join (gap between them, s)", "(0, 0.5)", "%.3f" % gap)
fusable = [p for p in allp if p["estimated"] and not p.get("fused_excluded")]
f = st["fused"]
want(f["valid"] and f["passes"] == len(fusable), "fused passes = estimated passes not excluded", len(fusable), f.get("passes"))
for c in corr:
    want(c["result"] == "verified", "correction %d" % c["id"], "verified", c["result"])
    for p in exc:
        want(c["pass_last"] != p["id"], "correction %d not triggered by the excluded pass" % c["id"], "!= %d" % p["id"], c["pass_last"])
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    want(abs(z) < 3, "fused component %d within 3 sigma" % k, "< 3", "%.2f" % z)
for b_ in bad:
    print("FAIL:", b_)
sys.exit(1 if bad else 0)
PY
echo PASS
