#!/bin/bash
# sh_selfcald_fault_storm - a garbage storm on a live serial unit.  The
# emulator (300 times real time) plays the three passes of
# sh_selfcald_live.sh; from 200 s into pass 2, for 120 s of emulated time,
# the line is full of random bytes (any value, false sync words included)
# at 115200 baud 8N1 (11520 bytes per emulated second, the frames taking
# their share), and a quarter of the frames sent in the storm are cut by
# 1..64 random bytes inserted at a random point.  Both processes are
# started here, waited for and stopped by pid.  Checks: the daemon alive
# and answering; the frame fault counter (selfcalctl --json status)
# increased by at least the cut frames that can be seen as frames (LEN
# read: head of >= 3 bytes) and equals the bad candidates the capture's
# replay counts, and there is a summary log line; every intact frame the
# emulator sent was decoded (the capture replayed through the daemon's
# chain finds exactly the emulator's intact frames: no garbage taken for a
# frame, none around the storm lost); pass 2 still estimated as one pass
# (> 700 s) and within 3 sigma of truth + corrections in force for range
# and elevation; every correction verified; fused within 3 sigma.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_storm
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
CAPINFO=$(shim_capinfo) || exit 1

make_passes 900
EMU_GAP=1500
read -r p2s _ <<<"$(play_times "$D/p1.csv" "$D/p2.csv" | sed -n 2p)"
storm=$(python3 -c "print($p2s + 200)")
start_emu --serial --speed 300 --gap $EMU_GAP --seed 7 \
  --storm-at "$storm" --storm-for 120 --storm-rate 11520 --storm-cut 0.25 \
  "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
start_daemon "$D/d.conf"
wait_estimated 3 50
wait_for 'not s["pass"]["active"] and s["pass"]["ended"] == s["pass"]["estimated"] + s["pass"]["unusable"]' 20 \
  "every pass recorded"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep -E '^(angles|ranges|zero_sets|zero_queries|storm_bytes|storm_frames|storm_cut)=' "$D/emu.stats"
grep -q "bad frames" "$D/log" || fail "no log line about the bad frames"
grep "bad frames" "$D/log" | head -3
cap=$(ls "$D"/state/captures/*.cap | head -1)
"$CAPINFO" "$cap" > "$D/cap.info"; rc=$?
[ $rc -le 1 ] || fail "capture not replayable (capinfo exit $rc)"
cat "$D/cap.info"

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
allp = json.load(open(d + "/passes.json"))["passes"]
emu = dict(l.strip().split("=", 1) for l in open(d + "/emu.stats") if "=" in l)
cap = dict(l.strip().split("=", 1) for l in open(d + "/cap.info") if "=" in l)
emu = {k: int(v) for k, v in emu.items()}
cap = {k: float(v) if "." in v else int(v) for k, v in cap.items()}
truth = [12.0, 0.5e-3, -0.3e-3]
bad = []
def want(ok, what, w, g):
    if not ok:
        bad.append("%s: want %s, got %s" % (what, w, g))
for p in allp:
    print("pass %d: %s, %d samples, %.0f s, ended by %s, estimated %s" % (p["id"], p["quality"], p["samples"], p["duration_s"], p["ended_by"], p["estimated"]))
# every frame the emulator sent whole: data frames less the cut ones, plus
# one ZERO_REPORT per ZERO_SET / ZERO_QUERY
intact = emu["angles"] + emu["ranges"] - emu["storm_cut"] + emu["zero_sets"] + emu["zero_queries"]
want(cap["frames"] == intact, "frames decoded from the capture = intact frames sent", intact, cap["frames"])
want(emu["storm_bytes"] > 100000 and emu["storm_cut"] > 100, "a storm (bytes, cut frames)", "> 1e5, > 100", (emu["storm_bytes"], emu["storm_cut"]))
cand = sum(cap[k] for k in ("bad_crc", "truncated", "too_short", "too_long", "bad_length", "bad_field"))
want(st["faults"]["frame"] == cand, "frame faults = bad candidates the replay counts", cand, st["faults"]["frame"])
# a cut frame is a bad candidate unless its head is only EB or EB 90 and the
# noise after makes no LEN in 22..64: at least 9/10 of them (2 of 45 heads)
want(st["faults"]["frame"] >= 0.9 * emu["storm_cut"], "frame faults >= 0.9 x cut frames", 0.9 * emu["storm_cut"], st["faults"]["frame"])
want(cap["garbage"] >= emu["storm_bytes"], "garbage bytes skipped >= noise sent", emu["storm_bytes"], cap["garbage"])
t0 = min(p["t_start_tai_s"] for p in allp)
day = lambda p: int(round((p["t_start_tai_s"] - t0) / 86400.0))
p2 = [p for p in allp if day(p) == 1 and p["samples"] > 10]
want(len(p2) == 1 and p2[0]["estimated"] and p2[0]["duration_s"] > 700, "pass 2 one estimated pass > 700 s", "1", [(p["duration_s"], p["estimated"]) for p in p2])
if p2 and p2[0]["estimated"]:
    p = p2[0]
    for k in (0, 2):
        w = truth[k] + p["corrections_in_force"][k]
        z = (p["bias_m_rad_rad"][k] - w) / p["sigma_m_rad_rad"][k]
        print("pass 2 component %d: %.6g, want %.6g +- %.3g: %.2f sigma" % (k, p["bias_m_rad_rad"][k], w, p["sigma_m_rad_rad"][k], z))
        want(abs(z) < 3, "pass 2 component %d within 3 sigma" % k, "< 3", "%.2f" % z)
est = [p for p in allp if p["estimated"]]
want(len(est) >= 3, "estimated passes", ">= 3", len(est))
for c in corr:
    want(c["result"] == "verified", "correction %d" % c["id"], "verified", c["result"])
want(st["writeback"]["failed"] == 0 and not st["writeback"]["alarm"], "no failed write, no alarm", "0 False", (st["writeback"]["failed"], st["writeback"]["alarm"]))
f = st["fused"]
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    want(abs(z) < 3, "fused component %d within 3 sigma" % k, "< 3", "%.2f" % z)
print("frame faults %d, cut frames %d, intact frames %d decoded" % (st["faults"]["frame"], emu["storm_cut"], cap["frames"]))
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo PASS
