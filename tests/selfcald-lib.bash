# selfcald-lib.bash - sourced by the daemon's end-to-end tests (not a test
# itself): the common start of a test (test_setup), waiting for estimated
# passes, saving the daemon's answers, stopping a process by its pid.
# After test_setup: B (the build directory), D (the test's directory), PID
# and EPID (the daemon's and the emulator's pids, killed on exit), CTL
# (the selfcalctl command) and fail.
#
# Tests wait for events, never for time: wait_for (the daemon's status),
# wait_emu (the emulator's live stats, --stats-file), wait_estimated.  A
# wait's SECONDS is a deadline, multiplied by DL (default 3,
# $SELFCAL_TEST_DEADLINE_SCALE): a wait that is met returns at once, so
# only a failing test waits the whole deadline, and a sanitizer build on a
# busy 2-core machine is not failed for being slow.
DL=${SELFCAL_TEST_DEADLINE_SCALE:-3}
SELFCAL_TESTS_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

# test_setup NAME: B from SELFCAL_BINARY_DIR, a fresh D, the exit trap
# (kill PID and EPID, remove D), CTL; exit 77 (skipped) without python3,
# which reads the daemon's JSON
test_setup() {
  B=${SELFCAL_BINARY_DIR:?}
  D=$(mktemp -d "/tmp/$1.XXXXXX")
  PID=
  EPID=
  trap test_cleanup EXIT
  CTL="$B/tools/selfcalctl --socket $D/ctl.sock"
  command -v python3 >/dev/null || { echo "python3 needed to read the JSON"; exit 77; }
}
test_cleanup() {
  [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null
  [ -n "$EPID" ] && kill -KILL "$EPID" 2>/dev/null
  # SELFCAL_TEST_KEEP=1: the test's directory kept (logs, stats, state)
  if [ -n "${SELFCAL_TEST_KEEP:-}" ]; then echo "kept: $D"; else rm -rf "$D"; fi
}
# fail WHAT: say it, show the daemon's last log lines, exit 1
fail() { echo "FAIL: $*"; [ -f "$D/log" ] && tail -30 "$D/log"; exit 1; }

# make_passes SPAN_S: three simulated passes of the seed's orbit (truth:
# range 12 m, azimuth 0.5 mrad, elevation -0.3 mrad) on three days, as
# $D/p1.csv .. $D/p3.csv, with the tropospheric refraction of the standard
# atmosphere that the daemon's pipeline removes by default (needs B, the
# build directory)
make_passes() {
  local i
  for i in 1 2 3; do
    "$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-0${i}T04:00:00Z \
      --elements 7178137,0.001,98,346.09502,90,287.574175 --span "$1" --rate 10 --mask 5 \
      --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed $i --gravity 20x20 \
      --refraction 1013.25,15,60 -o "$D/p$i.csv" \
      2>/dev/null || fail "selfcal-sim pass $i"
  done
}

# wait_for PYEXPR SECONDS WHAT: until PYEXPR is true (s: the daemon's
# status JSON, p: its passes, e: the emulator's live stats, lines(PATH,
# PREFIX); tests/selfcald_wait.py), polled every 50 ms by one python3;
# fails if the daemon dies or after SECONDS x DL
wait_for() {
  local out
  out=$(python3 -B "$SELFCAL_TESTS_DIR/selfcald_wait.py" --ctl "$CTL" ${PID:+--pid "$PID"} \
        --emu-stats "$D/emu.stats" --secs $(( $2 * DL )) --what "$3" "$1") || fail "$out"
}
# wait_emu PYEXPR SECONDS WHAT: wait_for on the emulator's stats alone
# (e: --stats-file $D/emu.stats, kept up to date by the emulator)
wait_emu() { wait_for "$@"; }
# emu_get KEY: one value of the emulator's live stats
emu_get() { sed -n "s/^$1=//p" "$D/emu.stats" 2>/dev/null; }

# wait_estimated N SECONDS: until selfcalctl reports N estimated passes
wait_estimated() {
  wait_for "s['pass']['estimated'] >= $1" "$2" "$1 passes estimated"
}

# SETTLED: every pass ended has been estimated or refused, none in
# progress, no campaign update running or due, no write-back due and not
# yet made, the link up: the daemon's
# answers are final (a pending write is made at the next loop turn)
SETTLED='not s["pass"]["active"] and s["pass"]["ended"] == s["pass"]["estimated"] + s["pass"]["unusable"] and not s["campaign"]["busy"] and (not s["writeback"]["pending"] or s["writeback"]["alarm"]) and s["units"]["link_up"]'

# save_answers: status, corrections and passes as JSON in $D
save_answers() {
  $CTL --json status > "$D/status.json" || fail "status"
  $CTL --json corrections > "$D/corr.json" || fail "corrections"
  $CTL --json passes > "$D/passes.json" || fail "passes"
}

# stop_pid PID WHAT: SIGTERM, wait, and require exit status 0
stop_pid() {
  local rc
  kill -TERM "$1"; wait "$1"; rc=$?
  [ $rc -eq 0 ] || fail "$2 exit status $rc after SIGTERM"
}

# start_emu_serial [EMU_OPTION...]: the emulator on a pty playing $D/p1.csv
# .. $D/p3.csv at 300 times real time with 2400 s (emulated; 8 s of wall
# time) between passes, its live stats in $D/emu.stats, the given options
# (faults, shifted tags) added; sets EPID and, once it printed READY, PTY.
# The gap's timing budget: the write-back after pass 2 must be verified
# before pass 3 starts (else pass 3 is kept out of the fusion and does not
# see b + c).  The daemon sees pass 2 end 1 s after its last sample and
# writes T later (the estimate and the fusion: 0.4-0.5 s plain, 0.95-1.42 s
# measured under ASan with three CPU hogs, 1.5 s seen on a loaded CI
# machine without ASan and 1.53 s here beside an ASan run; the read-back
# takes ~0.1 s): T < 6.9 s (with the 1500 s, 5 s, of before: T < 3.9 s)
start_emu_serial() {
  local t kind
  "$B/tools/selfcal-emu" --serial --speed 300 --gap 2400 --stats-file "$D/emu.stats" "$@" \
    "$D/p1.csv" "$D/p2.csv" "$D/p3.csv" >"$D/emu.out" 2>"$D/emu.err" &
  EPID=$!
  for t in $(seq 1 $(( 100 * DL ))); do
    grep -q '^READY ' "$D/emu.out" && break
    kill -0 $EPID 2>/dev/null || fail "emulator died: $(cat "$D/emu.err")"
    sleep 0.05
  done
  read -r _ kind PTY _ < <(grep '^READY ' "$D/emu.out")
  [ "$kind" = serial ] && [ -c "$PTY" ] || fail "emulator READY line: $(cat "$D/emu.out")"
}

# write_serial_conf SITE: $D/d.conf for one framed serial unit on $PTY
# with unit time tags (year 2026), auto write-back through the unit, a
# 1 s pass gap and captures, the state in $D/state; the campaign off
# unless CAMPAIGN=yes (CAMPAIGN_CONF: more [campaign] lines): these tests
# check the I/O paths against the fusion's deterministic write-backs
write_serial_conf() {
  mkdir -p "$D/state"
  cat > "$D/d.conf" <<CONF
[daemon]
state_dir = $D/state
control_socket = $D/ctl.sock
capture = yes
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
[corrections]
backend = io
[campaign]
enable = ${CAMPAIGN:-no}
${CAMPAIGN_CONF:-}
[io]
site = $1
year = 2026
unit.radar.id = 1
unit.radar.protocol = frames
unit.radar.port = $PTY
unit.radar.unit_time = yes
CONF
}

# run_daemon_to_settled: selfcald on $D/d.conf until three passes are
# estimated and its answers are final; the answers saved, then the daemon
# and the emulator stopped by their pids
run_daemon_to_settled() {
  "$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
  PID=$!
  wait_estimated 3 60
  wait_for "$SETTLED" 30 "the daemon settled"
  save_answers
  stop_pid $PID selfcald; PID=
  stop_pid $EPID emulator; EPID=
}

# save_rows: $D/rows, the data lines of $D/p1.csv .. p3.csv, then the
# samples decoded before the daemon's loop ran (not used: docs/daemon.md)
save_rows() {
  local i early
  for i in 1 2 3; do grep -vc '^#\|^utc' "$D/p$i.csv"; done > "$D/rows"
  early=$(sed -n 's/.*notice: \([0-9]*\) samples received during start-up.*/\1/p' "$D/log")
  echo "${early:-0}" >> "$D/rows"
}
