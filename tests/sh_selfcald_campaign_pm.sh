#!/bin/bash
# sh_selfcald_campaign_pm - selfcald writes the campaign's pointing terms
# where the unit has registers for them (issue 16), end to end over Modbus
# TCP through the emulator.
#
# The data: the campaign of sh_selfcald_campaign.sh (three satellites, a
# 40x40 field with Sun and Moon, a standard atmosphere's refraction, the
# seed's noise, every pointing term: R0 12 m, IA 0.18, IE -0.12, CA 0.10,
# NPAE -0.08, TN 0.06, TE -0.05, TF 0.15 mrad, RS 8 ppm) over one day at
# 2 Hz (Modbus is polled: the emulator holds its play clock until each
# sample is read, so a unit's full 20 Hz over three days would take the
# test half an hour; the 3-day figures are sh_selfcald_campaign's).
#
# The emulator's register map is its default plus holding registers for
# the eight pointing terms (pm_ca .. pm_aces: s64, 1e-12 deg; pm_rs 1e-15),
# which it applies to every value it sends afterwards as the unit's own
# pointing model (tools/selfcal-emu.c, docs/wire-protocols.md); the daemon
# is given the same map.  Auto write-back, the campaign on; the pointing
# limit on a term's sigma is raised to 0.03 mrad (1.5 ppm for RS): one day
# at 2 Hz gives sigmas of 0.005-0.02 mrad where three days at 20 Hz give
# 0.001-0.004.
# Checks:
#  - at least one write carrying pointing terms, verified by read-back, and
#    the emulator's registers hold the last one (its stats);
#  - the campaign takes the pointing terms in force off every point: the
#    passes measured after such a write have the residual rms of their
#    noise (a pointing correction not taken off, or not applied by the
#    unit, would leave its 0.1-0.2 mrad sec E in azimuth);
#  - after the last pass every estimated term lies within 3 sigma of the
#    truth (the physical terms: the unit's corrections are taken off), and
#    what the unit shows, term + register, is within 3 sigma of 0 for each
#    term written (the registers cancel the terms);
#  - the pointing proposal reports the registers (written by the policy),
#    the values held and the changes left;
#  - every write moved each term by at most max_step_pointing_mrad.
#
# Under the sanitizers (SELFCAL_SANITIZE=ON) half a day with 12 s between
# passes (each estimate and update several times slower): the accuracy
# checks printed, not asserted; everything else checked.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_campaign_pm
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
SPAN=86400
GAP=1200
FULL=1
if [ "${SELFCAL_SANITIZE:-OFF}" = "ON" ]; then SPAN=43200; GAP=3600; FULL=0; fi
CAMPAIGN_RATE=2
export CAMPAIGN_RATE FULL

# shellcheck source=tests/campaign-scenario.bash
. "$(dirname "$0")/campaign-scenario.bash"
make_campaign "$D" $SPAN || fail "simulating the campaign"
NP=$(wc -l < "$D/passes.txt")
echo "$NP passes of 3 satellites over $((SPAN / 3600)) h at $CAMPAIGN_RATE Hz"
FILES=$(awk '{print $1}' "$D/passes.txt")
TARGETS=$(awk '{print $2}' "$D/passes.txt" | paste -sd, -)

# the default map (docs/wire-protocols.md) and the pointing registers
cat > "$D/map.txt" <<MAP
counter = input 0 u16 hi-first 1
status = input 1 u16 hi-first 1
target = input 2 u16 hi-first 1
doy = input 3 u16 hi-first 1
sod = input 4 u32 hi-first 1
subsec = input 6 u32 hi-first 1e-9
az = input 8 s64 hi-first 1e-12
el = input 12 s64 hi-first 1e-12
range = input 16 s64 hi-first 1e-6
az_rate = input 20 s32 hi-first 1e-6
el_rate = input 22 s32 hi-first 1e-6
range_rate = input 24 s32 hi-first 1e-4
zero_range = holding 0 s64 hi-first 1e-6
zero_az = holding 4 s64 hi-first 1e-12
zero_el = holding 8 s64 hi-first 1e-12
pm_ca = holding 12 s64 hi-first 1e-12
pm_npae = holding 16 s64 hi-first 1e-12
pm_tn = holding 20 s64 hi-first 1e-12
pm_te = holding 24 s64 hi-first 1e-12
pm_tf = holding 28 s64 hi-first 1e-12
pm_rs = holding 32 s64 hi-first 1e-15
pm_acec = holding 36 s64 hi-first 1e-12
pm_aces = holding 40 s64 hi-first 1e-12
MAP

# 300 times real time (a 10-min pass in 2 s), the play clock held until
# each sample is polled (--max-lag-ms 2: about one 2 Hz sample interval);
# 1200 s between passes (4 s of wall time: the daemon ends the pass when
# the unit has been quiet for max_gap_s = 1 s, then the pass is estimated,
# in ~0.7 s, the campaign updates, in 0.1-1.2 s, and the write-back writes
# before the next pass; a pass that starts during a write is kept out of
# the campaign, which the checks allow)
# shellcheck disable=SC2086
start_emu --modbus-tcp 127.0.0.1:0 --map "$D/map.txt" --start-on-poll --max-lag-ms 2 \
  --speed 300 --gap $GAP --targets "$TARGETS" $FILES
[ "$EKIND" = modbus-tcp ] || fail "emulator READY line: $(cat "$D/emu.out")"
addr=$EWHERE

mkdir -p "$D/state"
{
  cat <<CONF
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
[pass]
max_gap_s = 1
[writeback]
mode = auto
max_sigma_pointing_mrad = 0.03
max_sigma_range_scale_ppm = 1.5
[corrections]
backend = io
[campaign]
enable = yes
drag_b_m2_kg = 0
# 5-s normal points (10 samples at 2 Hz; a point needs at least 3)
normal_point_s = 5
[io]
site = sh_selfcald_campaign_pm
year = 2026
unit.radar.id = 1
unit.radar.protocol = modbus-tcp
unit.radar.port = $addr
unit.radar.poll_ms = 1
unit.radar.idle_poll_ms = 4
unit.radar.unit_time = yes
CONF
  sed 's/^/unit.radar.map./' "$D/map.txt"
} > "$D/d.conf"

"$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
PID=$!
wait_for "s['pass']['ended'] >= $NP and $SETTLED and not s['campaign']['busy'] and s['campaign']['valid'] and s['campaign']['pass_last'] == p[-1]['id']" \
  400 "all $NP passes and the last campaign update"
save_answers
$CTL --json campaign > "$D/campaign.json" || fail "selfcalctl campaign"
$CTL campaign > "$D/campaign.txt" || fail "selfcalctl campaign (text)"
$CTL corrections || true
cat "$D/campaign.txt"
stop_pid $PID selfcald; PID=
stop_pid $EPID emulator; EPID=
grep '^pm_' "$D/emu.stats"

python3 -B - "$D" "$(dirname "$0")" "$NP" <<'PY' || fail "checks on the daemon's answers"
import json, math, os, sys
sys.path.insert(0, sys.argv[2])
full = os.environ["FULL"] == "1"
from selfcald_answers import Answers
d, n_pass = sys.argv[1], int(sys.argv[3])
a = Answers(d)
camp = json.load(open(d + "/campaign.json"))
st = a.st
def want(ok, what, w, g):
    print("%-66s want %-14s got %s" % (what, w, g))
    assert ok, what
NAMES = ["CA", "NPAE", "TN", "TE", "TF", "RS", "ACEC", "ACES"]
SCALE = [1e3, 1e3, 1e3, 1e3, 1e3, 1e6, 1e3, 1e3]     # rad -> mrad, 1 -> ppm
want(len(a.allp) == n_pass, "passes recorded", n_pass, len(a.allp))
regs = st["writeback"]["pointing_registers"]
want(regs == NAMES, "pointing registers the daemon found in the map", "all eight", regs)
corr = [x for x in a.corr if x["result"] == "verified"]
pmw = [x for x in corr if x["pointing_new"] != x["pointing_old"]]
want(len(pmw) >= 1, "writes carrying pointing terms, verified", ">= 1", len(pmw))
want(all(x["result"] == "verified" for x in a.corr), "every write verified", "all",
     [x["result"] for x in a.corr])
last = corr[-1]
# the emulator's registers: deg (RS dimensionless), the read-back grid
# 1e-12 deg / 1e-15
emu = {n: float(a.emu["pm_" + n.lower()]) for n in NAMES}
for k, n in enumerate(NAMES):
    v = emu[n] if n == "RS" else math.radians(emu[n])
    want(abs(v - last["pointing_new"][k]) <= (1.1e-15 if n == "RS" else 1.8e-14),
         "emulator register %s holds the last write (%s)" % (n, "ppm" if n == "RS" else "mrad"),
         "%+.6f" % (last["pointing_new"][k] * SCALE[k]), "%+.6f" % (v * SCALE[k]))
# max_step_pointing_mrad 0.5, max_step_range_scale_ppm 50 (the defaults)
for x in a.corr:
    for k in range(8):
        step = abs(x["pointing_new"][k] - x["pointing_old"][k])
        assert step <= (50e-6 if NAMES[k] == "RS" else 0.5e-3) * (1 + 1e-12), (x, k)
print("every write moved each pointing term by at most its max_step")
# the passes measured with pointing terms in force: their residuals are
# their noise, the sigmas their points carry (5-s normal points of 10
# samples from a 15-s window, npoint.h note 2: 5 / sqrt 10 m, 0.14 /
# sqrt 10 mrad times sqrt 1.7); a pointing term taken off that the unit
# did not apply (or the reverse) leaves 0.1-0.2 mrad sec E
cp = {p["id"]: p for p in camp["passes"]}
after = [p["id"] for p in a.allp if any(p.get("pointing_in_force", [0] * 8)) and p["id"] in cp]
want(len(after) >= 3, "passes measured with pointing terms in force", ">= 3", len(after))
def point_sigmas(pid):
    rows = [ln.split() for ln in open("%s/state/points/pass-%06d.txt" % (d, pid))
            if ln.startswith("p ")]
    return [[float(x) for x in r[4].split(",")] for r in rows]
sig = [x for i in after for x in point_sigmas(i)]
for k, unit, f in ((0, "m", 1.0), (1, "mrad", 1e3), (2, "mrad", 1e3)):
    s_np = sorted(x[k] for x in sig)[len(sig) // 2]
    v = sorted(cp[i]["rms_m_rad_rad"][k] for i in after)
    ra = v[len(v) // 2]
    want(ra < 1.3 * s_np or not full, "median residual rms %s of those passes (%s)" % ("RAE"[k], unit),
         "< 1.3 x %.4g" % (s_np * f), "%.4g" % (ra * f))
truth = {"R0": 12.0, "IA": 0.18, "IE": -0.12, "CA": 0.10, "NPAE": -0.08, "TN": 0.06,
         "TE": -0.05, "TF": 0.15, "RS": 8.0}
terms = {t["name"]: t for t in camp["terms"]}
for name, tv in truth.items():
    t = terms[name]
    z = (t["value"] - tv) / t["sigma"]
    want(not full or (t["estimated"] and abs(z) < 3),
         "%s %+.5f +- %.5f %s within 3 sigma of the truth %+g" % (
             name, t["value"], t["sigma"], t["unit"], tv), "< 3" if full else "(printed)",
         "%.2f" % abs(z))
pp = camp["pointing_proposal"]
want(pp["written"].startswith("by the write-back policy"), "the proposal says it is written",
     "by the policy", pp["written"])
held = st["writeback"]["pointing_corrections"]
for k, t in enumerate(pp["terms"]):
    if not terms.get(t["name"], {}).get("estimated"):
        continue
    want(t["register"] and abs(t["held"] - held[k] * SCALE[k]) <= 1e-9 * max(1, abs(t["held"])),
         "proposal %s: the register's value held" % t["name"], "%+.6f" % (held[k] * SCALE[k]),
         "%+.6f" % t["held"])
    # what the unit shows: the physical term plus its register
    shown = (t["value"] + t["held"]) / t["sigma"]
    if held[k] != 0:
        want(abs(shown) < 3 or not full, "%s: term + register (what the unit shows) within 3 sigma of 0" %
             t["name"], "< 3", "%.2f" % abs(shown))
PY
echo "PASS"
