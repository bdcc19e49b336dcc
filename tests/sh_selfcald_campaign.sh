#!/bin/bash
# sh_selfcald_campaign - selfcald calibrates from the campaign (issue 16),
# end to end through the emulator on a pty, accelerated.
#
# The data: three satellites (800 km 98 deg, 650 km 53 deg, 1000 km 74
# deg, nodes 60 deg apart) over 3 days, simulated by selfcal-sim with a
# 40x40 field, Sun and Moon (the daemon estimates with 20x20), the
# tropospheric refraction of a standard atmosphere (the daemon's pipeline
# removes it), the seed's noise (5 m, 0.14 mrad at 20 Hz), and every
# pointing term of the campaign model: R0 12 m, IA 0.18, IE -0.12, CA
# 0.10, NPAE -0.08, TN 0.06, TE -0.05, TF 0.15 mrad, RS 8 ppm.  Cut into
# passes in the order one radar tracks them (tests/make_campaign_passes.py;
# overlapping passes dropped), each sent with its satellite's target id.
# The emulator plays them at 1000 times real time (2 s between passes).
#
# The daemon ([campaign] defaults: 3-day span, link window 2 revs, the
# nine terms; drag off as the truth has none) keeps every pass's normal
# points, the low ones (5-20 deg) for linking only, updates the campaign
# after each pass on its own thread, and in auto mode writes the zero
# values R0, A0, E0 into the emulator once the campaign's sigmas allow.
# Checks:
#  - every pass recorded with its target id, low passes kept for linking;
#  - passes linked (clusters of several passes, links kept by the gate);
#  - at least one correction written and verified (the emulator's count);
#    the passes measured with a written correction in force see b + c
#    (the campaign takes each pass's corrections off its points: their
#    residuals are their noise, 1.6 m / 0.044 mrad a point, where a
#    correction the unit did not apply would leave 12 m / 0.18 mrad);
#  - the last campaign: A0 sigma <= 0.002 mrad at 20 Hz with all nine
#    terms estimated (SELFCAL_CAMPAIGN_RATE=10 runs it at 10 Hz, where it
#    is 0.0026 and the check 0.003); every estimated term within 3 sigma
#    of the truth;
#  - the pointing terms proposed (selfcalctl campaign), never written;
#  - the same passes with linking off: restarted on a copy of the state,
#    (a) [campaign] enable = no (the fusion of single passes, as before
#    this issue) and (b) link_window_revs = 0 (each pass alone): their A0
#    sigmas printed, each at least 10 times the linked one; (a) is the
#    fusion's figure (~0.05 mrad after 3 days: between 0.015 and 0.2);
#    (c) refraction_coupling = no: each term's error / sigma printed beside
#    the coupled campaign's (not asserted: a measurement);
#  - restarted on the state itself: the recomputed campaign equals the
#    stored one (restart_check "equal").
#
# Under the sanitizers (SELFCAL_SANITIZE=ON) the same run over one day
# (the code paths, each update several times slower): the accuracy and
# linking-off figures are printed, not checked (one day is not the
# issue's campaign); everything else is checked.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_campaign
SPAN=259200
FULL=1
# 20 Hz: a tracking radar's usual output rate (and the reference pass of
# bench_solve); at 10 Hz the same campaign's A0 sigma is 0.0026 mrad
# (measured with CAMPAIGN_RATE=10: the formal sigma goes as 1 / sqrt(rate))
CAMPAIGN_RATE=20
if [ "${SELFCAL_SANITIZE:-OFF}" = "ON" ]; then SPAN=86400; FULL=0; CAMPAIGN_RATE=10; fi
CAMPAIGN_RATE=${SELFCAL_CAMPAIGN_RATE:-$CAMPAIGN_RATE}
export FULL CAMPAIGN_RATE

# shellcheck source=tests/campaign-scenario.bash
. "$(dirname "$0")/campaign-scenario.bash"
make_campaign "$D" $SPAN || fail "simulating the campaign"
NP=$(wc -l < "$D/passes.txt")
echo "$NP passes of 3 satellites over $((SPAN / 86400)) day(s)"
FILES=$(awk '{print $1}' "$D/passes.txt")
TARGETS=$(awk '{print $2}' "$D/passes.txt" | paste -sd, -)

# shellcheck disable=SC2086
"$B/tools/selfcal-emu" --serial --speed 1000 --gap 2000 --stats-file "$D/emu.stats" \
  --targets "$TARGETS" $FILES >"$D/emu.out" 2>"$D/emu.err" &
EPID=$!
for t in $(seq 1 $(( 100 * DL ))); do
  grep -q '^READY ' "$D/emu.out" && break
  kill -0 $EPID 2>/dev/null || fail "emulator died: $(cat "$D/emu.err")"
  sleep 0.05
done
read -r _ kind PTY _ < <(grep '^READY ' "$D/emu.out")
[ "$kind" = serial ] && [ -c "$PTY" ] || fail "emulator READY line: $(cat "$D/emu.out")"

CAMPAIGN=yes CAMPAIGN_CONF="drag_b_m2_kg = 0" write_serial_conf sh_selfcald_campaign
# the write-back section of write_serial_conf: components by default
# range, azimuth, elevation

"$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
PID=$!
# every pass ended and recorded, the campaign over all of them finished
wait_for "s['pass']['ended'] >= $NP and $SETTLED and not s['campaign']['busy'] and s['campaign']['valid'] and s['campaign']['pass_last'] == p[-1]['id']" \
  600 "all $NP passes and the last campaign update"
save_answers
$CTL --json campaign > "$D/campaign.json" || fail "selfcalctl campaign"
$CTL campaign > "$D/campaign.txt" || fail "selfcalctl campaign (text)"
cat "$D/campaign.txt"
# printed, not checked (a benchmark's figure: bench/daemon/campaign.sh)
echo "daemon peak resident memory: $(awk '/VmHWM/ {print $2 " " $3}' /proc/$PID/status)"
stop_pid $PID selfcald; PID=
stop_pid $EPID emulator; EPID=
grep zero_sets "$D/emu.stats"

python3 -B - "$D" "$(dirname "$0")" "$NP" <<'PY' || fail "checks on the daemon's answers"
import json, math, os, sys
sys.path.insert(0, sys.argv[2])
full = os.environ["FULL"] == "1"
from selfcald_answers import Answers
d, n_pass = sys.argv[1], int(sys.argv[3])
a = Answers(d)
camp = json.load(open(d + "/campaign.json"))
passes = a.allp
def want(ok, what, w, g):
    print("%-66s want %-12s got %s" % (what, w, g))
    assert ok, what
want(len(passes) == n_pass, "passes recorded", n_pass, len(passes))
want(all(p["target"] in (1, 2, 3) for p in passes), "each with its target id", "1..3",
     sorted(set(p["target"] for p in passes)))
low = [p for p in passes if p["link_only"]]
want(len(low) >= (3 if full else 1) and all(5 <= p["max_elevation_deg"] < 20 for p in low),
     "low passes (5-20 deg) kept for linking", ">= 3" if full else ">= 1", len(low))
# a pass that starts while a write-back is in flight records the values
# read back and stays out of the fusion and the campaign (no points): how
# many do depends on when the writes land, at most one per write
excl = [p for p in passes if p["fused_excluded"]]
want(all(p.get("excluded_because", "").startswith("the unit's corrections") for p in excl)
     and len(excl) <= 3, "passes excluded: only those started during a write", "<= 3",
     len(excl))
want(all(p["campaign_points"] for p in passes if not p["fused_excluded"]),
     "every other pass's points on disk", len(passes) - len(excl),
     sum(p["campaign_points"] for p in passes))
c = camp["campaign"]
want(c["passes"] == n_pass - len(excl), "campaign passes", n_pass - len(excl), c["passes"])
multi = [k for k in camp["clusters"] if k["passes"] > 1]
want(len(multi) >= (6 if full else 2) and all(k["link"] == "kept" for k in multi),
     "clusters of linked passes, all kept by the gate", ">= 6" if full else ">= 2", len(multi))
corr = [x for x in a.corr if x["result"] == "verified"]
want(len(corr) >= 1, "corrections written and verified", ">= 1", len(corr))
want(int(a.emu["zero_sets"]) >= len(corr), "ZERO_SET the emulator received", ">= %d" % len(corr),
     a.emu["zero_sets"])
truth = {"R0": 12.0, "IA": 0.18, "IE": -0.12, "CA": 0.10, "NPAE": -0.08, "TN": 0.06,
         "TE": -0.05, "TF": 0.15, "RS": 8.0}
# the passes after a write see b + c: the campaign takes each pass's
# corrections in force off its points, so a correction the unit did not
# apply would leave its size in those passes' residuals (corrections in
# force = what the unit reported back: c on the wire's grid, 1e-6 m and
# 1e-12 deg).  "after": passes measured with one of the written
# corrections in force; "before": with none
tol = [1.1e-6, 1.8e-14, 1.8e-14]
est = [p for p in passes if "corrections_in_force" in p]
def written(c):
    return any(all(abs(c[k] - w["new"][k]) <= tol[k] for k in range(3)) for w in corr)
after = set(p["id"] for p in est if written(p["corrections_in_force"]))
before = set(p["id"] for p in est if not any(p["corrections_in_force"][:3]))
want(len(after) >= 2, "passes measured with a written correction in force (none: %d)" %
     len(before), ">= 2", len(after))
cnew = corr[-1]["new"]
cp = {p["id"]: p for p in camp["passes"]}
def med(ids, k):
    v = sorted(cp[i]["rms_m_rad_rad"][k] for i in ids if i in cp)
    return v[len(v) // 2]
# against the points' own noise (5 m, 0.14 mrad over RATE samples a
# 1-s point): a correction not applied would leave its 12 m / 0.18 mrad
rate = float(os.environ["CAMPAIGN_RATE"])
for k, unit, f, s_np in ((0, "m", 1.0, 5 / rate ** 0.5), (1, "mrad", 1e3, 0.14e-3 / rate ** 0.5),
                         (2, "mrad", 1e3, 0.14e-3 / rate ** 0.5)):
    ra = med(after, k)
    rb = "%.4g" % (med(before, k) * f) if before else "-"
    want(ra < 1.5 * s_np, "residual rms %s of those passes (%s; with none: %s)" % (
        "RAE"[k], unit, rb), "< 1.5 x %.4g" % (s_np * f), "%.4g" % (ra * f))
print("correction written: range %+.3f m, az %+.5f mrad, el %+.5f mrad" % (
    cnew[0], cnew[1] * 1e3, cnew[2] * 1e3))
terms = {t["name"]: t for t in camp["terms"]}
ia = terms["IA"]
# at most 0.002 mrad after 3 days at 20 Hz with all nine terms estimated
# (at 10 Hz: 0.0026, the formal sigma going as 1 / sqrt(rate)); the fusion
# of single passes gives ~0.05
lim = 0.002 if rate >= 20 else 0.003
want(ia["estimated"] and (ia["sigma"] <= lim or not full),
     "campaign A0 sigma (mrad, %g Hz)" % rate, "<= %g" % lim if full else "(printed)",
     "%.5f" % ia["sigma"])
for name, tv in truth.items():
    t = terms[name]
    z = (t["value"] - tv) / t["sigma"] if t["estimated"] else float("nan")
    print("  %-5s truth %+9.4f  estimate %+10.5f +- %.5f %s  (%+.2f sigma)" % (
        name, tv, t["value"], t["sigma"], t["unit"], z))
    want(not full or (t["estimated"] and abs(z) < 3), "%s within 3 sigma of the truth" % name,
         "< 3" if full else "(printed)", "%.2f" % abs(z))
# the pointing model's proposal: each estimated pointing term judged as the
# write-back policy judges a zero value (k_sigma 3; sigma below 0.01 mrad,
# RS 1 ppm), the change proposed -value; never written
pp = camp["pointing_proposal"]
want(pp["written"].startswith("never"), "pointing terms never written", "never", pp["written"])
for t in pp["terms"]:
    est = terms[t["name"]]["estimated"]
    lim = 1.0 if t["name"] == "RS" else 0.01
    if not est:
        ok, w = t["state"] == "not estimated", "not estimated"
    else:
        z = abs(t["value"]) / t["sigma"]
        w = ("not significant" if z <= 3 else "not precise enough yet" if t["sigma"] >= lim
             else "proposed")
        ok = (t["state"] == w and abs(t["significance"] - z) <= 1e-9 * z and
              abs(t["value"] - terms[t["name"]]["value"]) <= 1e-12 * abs(t["value"]) and
              (t["proposed_change"] == -t["value"] if w == "proposed"
               else t["proposed_change"] == 0))
    want(ok, "pointing %s: %s" % (t["name"], t["state"]), w, "%+.5f %s" % (
        t["proposed_change"], t["unit"]))
if full:
    prop = [t["name"] for t in pp["terms"] if t["state"] == "proposed"]
    want(set(prop) >= {"CA", "NPAE", "TN", "TE", "TF", "RS"},
         "pointing changes proposed after 3 days", "CA..RS", ",".join(prop))
    want(any("pointing model changes proposed" in l for l in open(d + "/log")),
         "the proposal logged", "yes", "yes")
json.dump({"ia_sigma": ia["sigma"], "z": {n: (terms[n]["value"] - tv) / terms[n]["sigma"]
                                            for n, tv in truth.items() if terms[n]["estimated"]}},
          open(d + "/linked.json", "w"))
PY

# the same passes with linking off: the state copied, the daemon restarted
# without units (the records carry the corrections in force)
restart_on() {  # DIR EXTRA_CONF -> status.json, campaign.json in DIR
  local dir=$1
  cat > "$dir/d.conf" <<CONF
[daemon]
state_dir = $dir/state
control_socket = $dir/ctl.sock
# the meteorology the passes were simulated with
[refraction]
pressure_hpa = 1013.25
temperature_c = 15
rh_percent = 60
[station]
lat_deg = 40
lon_deg = 116
h_m = 50
[campaign]
drag_b_m2_kg = 0
$2
CONF
  "$B/daemon/selfcald" --stderr --config "$dir/d.conf" 2>"$dir/log" &
  PID=$!
  local ctl="$B/tools/selfcalctl --socket $dir/ctl.sock"
  local saved=$CTL
  CTL=$ctl
  wait_for "not s['campaign']['busy'] and (s['campaign']['valid'] or not s['campaign']['enabled'])" \
    300 "the restarted daemon's campaign"
  $CTL --json status > "$dir/status.json" || fail "status"
  $CTL --json campaign > "$dir/campaign.json" || fail "campaign"
  CTL=$saved
  stop_pid $PID selfcald; PID=
}
for v in fusion single same nocoupling; do
  mkdir -p "$D/$v"
  cp -a "$D/state" "$D/$v/state"
  rm -f "$D/$v/state/selfcald.lock"
done
restart_on "$D/fusion" "enable = no"
[ $FULL = 1 ] && restart_on "$D/single" "link_window_revs = 0"
[ $FULL = 1 ] && restart_on "$D/nocoupling" "refraction_coupling = no"
restart_on "$D/same" ""
python3 -B - "$D" <<'PY' || fail "linking off"
import json, os, sys
d = sys.argv[1]
full = os.environ["FULL"] == "1"
linked = json.load(open(d + "/linked.json"))["ia_sigma"]
fu = json.load(open(d + "/fusion/status.json"))
same = json.load(open(d + "/same/status.json"))
assert fu["fused"]["valid"], "no fused estimate"
f_ia = fu["fused"]["sigma"][1] * 1e3
print("A0 sigma (mrad): linked campaign %.5f; linking off: fusion of single passes %.5f "
      "(%d passes)" % (linked, f_ia, fu["fused"]["passes"]))
if full:
    si = json.load(open(d + "/single/status.json"))
    s_ia = si["campaign"]["sigma_m_rad_rad"][1] * 1e3
    print("linking off: each pass alone in the campaign (the nine terms) %.5f" % s_ia)
    assert 0.015 <= f_ia <= 0.2, "fusion's A0 sigma %.4f outside today's 0.015..0.2" % f_ia
    assert f_ia >= 10 * linked and s_ia >= 10 * linked, "linking gains less than 10x"
    # the refraction coupling off (each pass's refraction taken at its own
    # E0): the terms' distances from the truth, printed beside the coupled
    z_on = json.load(open(d + "/linked.json"))["z"]
    nc = {t["name"]: t for t in json.load(open(d + "/nocoupling/campaign.json"))["terms"]}
    truth = {"R0": 12.0, "IA": 0.18, "IE": -0.12, "CA": 0.10, "NPAE": -0.08, "TN": 0.06,
             "TE": -0.05, "TF": 0.15, "RS": 8.0}
    print("refraction coupling (error / sigma):  on / off")
    for n in z_on:
        t = nc[n]
        print("  %-5s %+.2f / %+.2f" % (n, z_on[n], (t["value"] - truth[n]) / t["sigma"]))
print("restart on the same state: campaign restart check:", same["campaign"]["restart_check"])
assert same["campaign"]["restart_check"] == "equal", same["campaign"]["restart_check"]
PY
echo "PASS"
