#!/bin/bash
# sh_selfcald_hostile_newyear - a pass across 1 January with a fixed year
# keeps both halves (issue 14, "High" 1).  The frames carry day of year,
# not the year; the configuration says year = 2026.  Before the fix every
# tag was read in 2026, so the pass's second half (day 1) lay a year
# before its first: the merge dropped it as out of order, and every later
# sample with it.  Three passes of the seed's orbit from 40 N 116 E, one a
# day (30 and 31 December 2026, 1 January 2027, the ascending node moved
# with the Earth's rotation so that each is the same 70-degree pass), the
# second across midnight; the emulator plays them on a pty at 300 times
# real time.  Checks: all three estimated, the second whole (its samples,
# its duration the CSV's, start to end across midnight), the third starting
# the CSV's interval after the second (in 2027, not 2026); no tag refused,
# nothing out of order; fused within 3 sigma, one correction verified, the
# last pass saw b + c.  Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_newyear

# the ascending node that gives make_passes's pass at EPOCH: 346.09502 deg
# at 2026-03-01T04:00:00Z plus the Earth's rotation since (GMST rate)
node_at() {
  python3 -c "
import datetime as d
t = (d.datetime.strptime('$1', '%Y-%m-%dT%H:%M:%SZ') - d.datetime(2026, 3, 1, 4)).total_seconds()
print('%.5f' % ((346.09502 + 360.98564736629 * t / 86400) % 360))"
}
i=1
for ep in 2026-12-30T23:54:00Z 2026-12-31T23:54:00Z 2027-01-01T23:54:00Z; do
  "$B/tools/selfcal-sim" --station 40,116,50 --epoch $ep \
    --elements 7178137,0.001,98,$(node_at $ep),90,287.574175 --span 900 --rate 10 --mask 5 \
    --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed $i --gravity 20x20 \
    --refraction 1013.25,15,60 -o "$D/p$i.csv" 2>"$D/sim$i.err" || fail "selfcal-sim pass $i: $(cat "$D/sim$i.err")"
  i=$((i + 1))
done
grep -q '^2026-12-31T23:5' "$D/p2.csv" && grep -q '^2027-01-01T00:0' "$D/p2.csv" ||
  fail "pass 2 does not cross midnight"

start_emu_serial

write_serial_conf sh_selfcald_hostile_newyear

run_daemon_to_settled

python3 -B - "$D" "$(dirname "$0")" <<'PY' || fail "checks on the daemon's answers"
import sys, datetime as dt
sys.path.insert(0, sys.argv[2])
from selfcald_answers import Answers, fused_three, one_verified, saw_b_plus_c
d = sys.argv[1]
a = Answers(d)
f = a.st["faults"]
def want(ok, what, w, g):
    print("%s: want %s, got %s" % (what, w, g))
    assert ok, what
def utc(s):  # no leap second in these days
    return dt.datetime.strptime(s[:23], "%Y-%m-%dT%H:%M:%S.%f").replace(
        tzinfo=dt.timezone.utc).timestamp()
csv = []
for i in (1, 2, 3):
    t = [utc(l.split(",")[0]) for l in open("%s/p%d.csv" % (d, i)) if l[:2] == "20"]
    csv.append((t[0], t[-1], len(t)))
want(f["time_tag"] == 0 and f["time_order"] == 0, "time_tag and time_order faults", "0 0",
     "%d %d" % (f["time_tag"], f["time_order"]))
want(len(a.passes) == 3, "passes estimated", 3, len(a.passes))
p2, p3 = a.passes[1], a.passes[2]
want(p2["samples"] >= 0.98 * csv[1][2], "pass 2 samples (both halves)",
     ">= 0.98 x %d" % csv[1][2], p2["samples"])
want(abs(p2["duration_s"] - (csv[1][1] - csv[1][0])) < 2.0, "pass 2 duration (s)",
     "%.1f +- 2" % (csv[1][1] - csv[1][0]), "%.1f" % p2["duration_s"])
gap = p3["t_start_tai_s"] - p2["t_start_tai_s"]
want(abs(gap - (csv[2][0] - csv[1][0])) < 2.0, "pass 3 start - pass 2 start (s)",
     "%.1f +- 2" % (csv[2][0] - csv[1][0]), "%.1f" % gap)
ok = fused_three(a)
c = one_verified(a)
saw_b_plus_c(a, c)
sys.exit(0 if ok else 1)
PY
echo PASS
