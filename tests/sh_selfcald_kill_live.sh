#!/bin/bash
# sh_selfcald_kill_live - SIGKILL on live units.  The emulator (300 times
# real time, 5 s of wall time between passes, 8 s under the sanitizers)
# plays 22 simulated passes
# (the orbit and biases of sh_selfcald_live.sh on 2026-03-01..22) on a pty;
# the daemon (auto write-back, backend io, captures on) reads it and is
# SIGKILLed at >= 22 seeded random moments, restarted each time on the
# same state_dir.  Each round picks (seeded) when to kill:
#   a random moment 0.1..1.5 s after start-up (in a pass or a gap),
#   0..200 ms after a pass was handed to the estimator (estimation, then
#     the state write, the report, a write-back),
#   0..50 ms after a pass was recorded (the state write just done, the
#     report and the write-back under way),
#   0..300 ms into a campaign update (the campaign thread solving the
#     passes of the last 3 days, issue 16).
# Checks after every restart: the daemon starts (its state loads: a corrupt
# state file stops start-up), and `selfcalctl passes` lists every pass it
# reported estimated before the kill, with the same id, start, samples and
# estimate, and every correction record it reported; every pass that had
# its campaign points on disk still has them, and none is missing
# (campaign.points_missing 0); the campaign recomputed after the restart
# (over the stored update's own passes first) equals the one stored before
# the kill: restart_check "equal" after every restart that found one
# stored ("none" before the first update), never "different" or "other
# passes".  At the end: every
# capture under state_dir/captures replays through the daemon's reader
# (capinfo: a clean end, or a torn last record); and the last pass the
# run after the last kill estimated is replayed from that run's capture:
# its span (first to last sample of the pass, samples with angles, as the
# pass detector takes them) exported by capinfo --csv, estimated by
# selfcal-replay --pipeline (the daemon's default preprocessing): the same
# observations (count checked) through the same estimator, so the same
# estimate to the solver's convergence (~1e-9 relative; checked to 1e-6
# sigma, far below what one sample more or less would move).  The whole capture is not the pass: it also
# holds what the daemon read during start-up (not used for passes) and the
# tail of the pass the kill cut.  The emulator and each daemon are
# started here, waited for (READY line, control socket) and stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_kill_live
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
CAPINFO=$(shim_capinfo) || exit 1

# 22 passes (2026-03-01..22: maximum elevations 88.9 down to 20.2 deg, all
# estimated alone; from the 23rd on they fall below min_max_el_deg and
# are kept for linking only), 1500 s apart (2400 s under the sanitizers):
# the kills stop at 22, and a
# loaded machine makes each round slower, so the playback must outlast
# them (with 12 passes one run under load had time for only 19, with 24
# passes 900 s apart one ASan run beside another test 19 too); the test
# ends once the run after the last kill has estimated a pass, so passes
# not reached cost nothing.  The timing budget: a round (the restart, the
# checks on the restarted daemon, the wait for its moment, the kill) runs
# the play clock while the daemon reads, and the rounds that wait for a
# pass at the estimator, a record or a campaign update (4 in 5) end at the
# next pass's end: so one kill per pass period (pass 2.5 s + gap), plus
# the random-moment rounds that end inside one, while a round fits in a
# period; one that does not skips a pass.  The kills stop 8 s before the
# gap before pass 22: about 20 periods, so >= 20 kills needs the rounds to
# fit.  Measured rounds: plain 3-8 s, ASan 4-12.6 s (three CPU hogs and a
# second test beside).  With the 3 s / 5 s gaps of before (periods 5.5 /
# 7.5 s): 21 kills (ASan, ctest -j2, three hogs), 18 and 21 (plain,
# beside a second test and hogs; 18 failed), 13 at load 17; with 5 s / 8 s
# (periods 7.5 / 10.5 s): 22 (plain, the same load), 22 (ASan, beside a
# ctest -j2 run); 17 at load 12
NP=22
files=()
sims=()
for i in $(seq 1 $NP); do
  day=$(date -u -d "2026-03-01 +$((i - 1)) days" +%Y-%m-%d)
  "$B/tools/selfcal-sim" --station 40,116,50 --epoch "${day}T04:00:00Z" \
    --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 --rate 10 --mask 5 \
    --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed "$i" --gravity 20x20 \
    --refraction 1013.25,15,60 -o "$D/p$i.csv" 2>/dev/null &
  sims+=($!)
  files+=("$D/p$i.csv")
done
for i in $(seq 1 $NP); do
  wait "${sims[$((i - 1))]}" || fail "selfcal-sim pass $i"
done
# 1500 s (5 s of wall time) apart; 2400 s (8 s) under the sanitizers,
# whose restarts are slower (the timing budget: above)
EMU_GAP=1500
[ "${SELFCAL_SANITIZE:-OFF}" = "ON" ] && EMU_GAP=2400
SPEED=300
play_times "${files[@]}" > "$D/play"
start_emu --serial --speed $SPEED --gap $EMU_GAP "${files[@]}"
mkdir -p "$D/state"
# the daemon's defaults: the preprocessing pipeline on (the passes carry
# the standard atmosphere's refraction, which it removes)
CAMPAIGN=yes write_conf "$D/d.conf" "$D/state" frames "$EWHERE"

# the emulator's play clock in s of wall time at its speed (its live
# stats: what it has played; while the daemon is dead it waits for the pty
# to drain, so its clock, not the wall clock, says how far the passes are)
# and that clock when the gap before pass K begins
gap_before() { awk -v k="$1" -v s=$SPEED 'NR == k - 1 {print $2 / s}' "$D/play"; }
now_s() { awk -v m="$(emu_get play_ms)" -v s=$SPEED 'BEGIN { print m / 1000 / s }'; }
gt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a > b) }'; }
# pass counters from the status JSON without python (cheap enough to poll)
counts() {
  $CTL --json status 2>/dev/null | tr -d ' \n' | sed -n 's/.*"pass":{[^}]*"ended":\([0-9]*\),"estimated":\([0-9]*\),"unusable":\([0-9]*\).*/\1 \2 \3/p'
}
pass_ids() { $CTL --json passes > "$1" 2>/dev/null && $CTL --json corrections > "$1.corr" 2>/dev/null; }
camp_busy() { $CTL --json status 2>/dev/null | tr -d ' \n' | grep -q '"campaign":{[^}]*"busy":true'; }
check_kept() {  # BEFORE AFTER: every estimated pass and correction kept
  python3 - "$1" "$2" <<'PY'
import json, sys
b, a = json.load(open(sys.argv[1]))["passes"], json.load(open(sys.argv[2]))["passes"]
bc, ac = json.load(open(sys.argv[1] + ".corr"))["corrections"], json.load(open(sys.argv[2] + ".corr"))["corrections"]
by_id = {p["id"]: p for p in a}
bad = 0
for p in b:
    if not p["estimated"]:
        continue
    q = by_id.get(p["id"])
    keys = ("t_start_tai_s", "samples", "duration_s", "bias_m_rad_rad", "sigma_m_rad_rad")
    if not q or any(q[k] != p[k] for k in keys):
        print("lost or changed: pass %d: want %s, got %s" % (p["id"], [p[k] for k in keys], q and [q[k] for k in keys]))
        bad = 1
ids = set(c["id"] for c in ac)
for c in bc:
    if c["id"] not in ids:
        print("lost: correction %d" % c["id"]); bad = 1
for p in b:
    q = by_id.get(p["id"])
    if p.get("campaign_points") and not (q and q.get("campaign_points")):
        print("lost: the campaign points of pass %d" % p["id"]); bad = 1
sys.exit(bad)
PY
}
# after a restart: no points missing; the recomputed campaign vs the
# stored one (prints the check's verdict)
camp_check() {
  wait_for "not s['campaign']['busy']" 60 "the campaign after the restart"
  $CTL --json status | python3 -c '
import json, sys
c = json.load(sys.stdin)["campaign"]
print(c["restart_check"])
sys.exit(1 if c["points_missing"] or c["restart_check"] not in ("equal", "none") else 0)'
}

RANDOM=2718
kills=0
modes=(0 0 0 0)
n_equal=0
n_none=0
last_gap=$(gap_before $NP)
: > "$D/log"
while :; do
  start_daemon "$D/d.conf"
  if [ $kills -gt 0 ]; then
    pass_ids "$D/after.json" || fail "kill $kills: no answer after the restart"
    check_kept "$D/before.json" "$D/after.json" || fail "kill $kills: a pass or correction reported before the kill is gone"
    v=$(camp_check) || fail "kill $kills: campaign after the restart: $v"
    [ "$v" = equal ] && n_equal=$((n_equal + 1))
    [ "$v" = none ] && n_none=$((n_none + 1))
  fi
  # stop killing in time for the last pass to be read by one whole run
  t=$(now_s)
  if [ $kills -ge 22 ] || gt "$t" "$(awk -v g="$last_gap" 'BEGIN { print g - 8 }')"; then
    break
  fi
  mode=$(( RANDOM % 5 )); [ $mode -gt 3 ] && mode=3
  case $mode in
    0) sleep "$(awk -v r=$RANDOM 'BEGIN { print 0.1 + 1.4 * r / 32767 }')" ;;
    1) for t in $(seq 1 400); do  # a pass at the estimator (8 s at most)
         read -r e n u <<<"$(counts)"
         [ "${e:-0}" -gt $(( ${n:-0} + ${u:-0} )) ] && break; sleep 0.02; done
       sleep "$(awk -v r=$RANDOM 'BEGIN { print 0.2 * r / 32767 }')" ;;
    2) read -r _ n0 _ <<<"$(counts)"
       for t in $(seq 1 400); do  # a pass just recorded
         read -r _ n _ <<<"$(counts)"
         [ "${n:-0}" -gt "${n0:-0}" ] && break; sleep 0.02; done
       sleep "$(awk -v r=$RANDOM 'BEGIN { print 0.05 * r / 32767 }')" ;;
    3) mode=0  # counted as a campaign kill only if an update was seen running
       for t in $(seq 1 400); do
         camp_busy && { mode=3; break; }; sleep 0.02; done
       sleep "$(awk -v r=$RANDOM 'BEGIN { print 0.3 * r / 32767 }')" ;;
  esac
  pass_ids "$D/before.json" || fail "kill $kills: no answer before the kill"
  kill -KILL "$PID"; wait "$PID" 2>/dev/null; PID=
  kills=$((kills + 1))
  modes[$mode]=$(( ${modes[$mode]} + 1 ))
done
echo "$kills kills: ${modes[0]} at random moments, ${modes[1]} during estimation, ${modes[2]} just after a record, ${modes[3]} during a campaign update"
echo "campaign after a restart equal to the stored one: $n_equal times ($n_none restarts before any update was stored)"
[ $kills -ge 20 ] || fail "want >= 20 kills, got $kills"
[ "${modes[3]}" -ge 5 ] || fail "want >= 5 kills during a campaign update, got ${modes[3]}"
[ $((n_equal + n_none)) -eq $kills ] && [ $n_equal -ge 10 ] || \
  fail "want the restart check equal after every restart that found an update (>= 10), got $n_equal equal, $n_none none of $kills"
n_passes=$(python3 -c "import json; print(len(json.load(open('$D/after.json'))['passes']))")
echo "passes on record after the kills: $n_passes"

# the run after the last kill is left alone until it has estimated a pass
# of its own (its capture holds what it read), one estimated alone (a
# pass kept for linking only is solved with other cut-offs than
# selfcal-replay's)
wait_for "p and any(x['estimated'] and not x['link_only'] and x['id'] > $n_passes for x in p) and not s['pass']['active'] and s['pass']['ended'] == s['pass']['estimated'] + s['pass']['unusable']" 60 \
  "a pass estimated alone by the last run"
$CTL --json passes > "$D/final.json"
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=

# every capture replays
ncap=0; ntorn=0
for c in "$D"/state/captures/*.cap; do
  "$CAPINFO" "$c" > "$c.info" 2>"$c.err"; rc=$?
  [ $rc -le 1 ] || fail "capture $(basename "$c") not replayable: $(cat "$c.err")"
  ncap=$((ncap + 1)); [ $rc -eq 1 ] && ntorn=$((ntorn + 1))
done
echo "$ncap captures replay ($ntorn end in a torn record)"
last_cap=$(ls -t "$D"/state/captures/*.cap | head -1)
# the last pass estimated alone: its span of that capture, as the daemon's pass
# detector took it (samples with angles from its first to its last)
read -r t1 t2 <<<"$(python3 -c "
import json
p = [p for p in json.load(open('$D/final.json'))['passes'] if p['estimated'] and not p['link_only']][-1]
print('%.6f %.6f' % (p['t_start_tai_s'] - 1e-4, p['t_start_tai_s'] + p['duration_s'] + 1e-4))")"
"$CAPINFO" --csv "$t1" "$t2" "$D/span.csv" "$last_cap" > "$D/span.info" || [ $? -eq 1 ] || fail "capinfo --csv"
"$B/tools/selfcal-replay" --station 40,116,50 --pipeline --json "$D/replay.json" -q "$D/span.csv" 2>"$D/replay.err" \
  || fail "selfcal-replay on the capture's span: $(cat "$D/replay.err")"
python3 - "$D" <<'PY' || fail "the capture's replay differs from the daemon's pass"
import json, sys
d = sys.argv[1]
cap = dict(l.strip().split("=", 1) for l in open(d + "/span.info") if "=" in l)
rep = json.load(open(d + "/replay.json"))
p = [p for p in json.load(open(d + "/final.json"))["passes"] if p["estimated"] and not p["link_only"]][-1]
b = rep["bias"]
got = [b["range_m"], b["azimuth_mrad"] * 1e-3, b["elevation_mrad"] * 1e-3]
print("daemon's pass %d: %d samples, bias %s" % (p["id"], p["samples"], p["bias_m_rad_rad"]))
print("its span of the capture: %s observations, replayed: bias %s" % (cap["span_obs"], got))
if int(cap["span_obs"]) != p["samples"]:
    print("FAIL: the span holds %s observations, the daemon's pass %d" % (cap["span_obs"], p["samples"]))
    sys.exit(1)
# same observations, same estimator: equal to the solver's convergence
# (measured ~1e-9 relative, not bit for bit: the worker and selfcal-replay
# set the solve up separately).  Tolerance 1e-6 sigma per component: one
# sample more or less moves an estimate by ~1e-2 sigma (7500 samples), so
# any difference in the data fails; the relative difference is printed
bad = 0
for k in range(3):
    dif = abs(got[k] - p["bias_m_rad_rad"][k])
    rel = dif / max(abs(p["bias_m_rad_rad"][k]), 1e-300)
    print("component %d: daemon %.17g, replay %.17g, difference %.3g (%.3g relative, %.3g sigma; tol 1e-6 sigma)" % (k, p["bias_m_rad_rad"][k], got[k], dif, rel, dif / p["sigma_m_rad_rad"][k]))
    bad |= dif > 1e-6 * p["sigma_m_rad_rad"][k]
sys.exit(bad)
PY
echo PASS
