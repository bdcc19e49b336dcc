# fault-lib.bash - sourced by the daemon's live fault and kill tests
# (tests/sh_selfcald_fault_*.sh, tests/sh_selfcald_kill_live.sh) after
# tests/selfcald-lib.bash: start the emulator and wait for its READY line,
# write the daemon's configuration, start the daemon and wait for its
# control socket, read one value of `selfcalctl --json status`.  Every
# process is started here with its pid kept (EPID, PID) and stopped by
# that pid.  Needs B (build directory), D (the test's directory), CTL and
# a fail function.

# start_emu ARGS...: selfcal-emu ARGS in the background (its live stats in
# $D/emu.stats), its READY line awaited (10 s x DL); sets EPID, EKIND,
# EWHERE (pty path or HOST:PORT)
start_emu() {
  local t
  : > "$D/emu.out"
  "$B/tools/selfcal-emu" --stats-file "$D/emu.stats" "$@" >"$D/emu.out" 2>"$D/emu.err" &
  EPID=$!
  for t in $(seq 1 $(( 200 * DL ))); do
    grep -q '^READY ' "$D/emu.out" && break
    kill -0 "$EPID" 2>/dev/null || fail "emulator died: $(cat "$D/emu.err")"
    sleep 0.05
  done
  read -r _ EKIND EWHERE _ < <(grep '^READY ' "$D/emu.out" | head -1)
  [ -n "${EWHERE:-}" ] || fail "no READY line from the emulator: $(cat "$D/emu.out")"
}

# write_conf FILE STATE_DIR PROTOCOL PORT [EXTRA [io] LINES...]: the
# configuration of sh_selfcald_live.sh (auto write-back, backend io,
# captures on, max_gap_s 1 for serial frames / 5 for Modbus, or
# $MAX_GAP_S).  The campaign is off unless CAMPAIGN=yes (CAMPAIGN_CONF:
# more [campaign] lines): the fault tests check the I/O paths against the
# fusion's deterministic write-backs; the campaign's own tests turn it on
write_conf() {
  local f=$1 st=$2 proto=$3 port=$4 gap=1
  shift 4
  [ "$proto" = frames ] || gap=5
  gap=${MAX_GAP_S:-$gap}
  cat > "$f" <<CONF
[daemon]
state_dir = $st
control_socket = $D/ctl.sock
capture = yes
status_interval_s = 0.5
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
max_gap_s = $gap
[writeback]
mode = auto
[corrections]
backend = io
[campaign]
enable = ${CAMPAIGN:-no}
${CAMPAIGN_CONF:-}
[io]
site = selfcald fault test
year = 2026
unit.radar.id = 1
unit.radar.protocol = $proto
unit.radar.port = $port
unit.radar.unit_time = yes
CONF
  local l
  for l in "$@"; do echo "$l" >> "$f"; done
}

# start_daemon CONF [ENV=VALUE...]: selfcald --stderr (log appended to
# $D/log) with the given environment, its control socket awaited (10 s x
# DL); sets PID
start_daemon() {
  local conf=$1 t
  shift
  rm -f "$D/ctl.sock"
  env "$@" "$B/daemon/selfcald" --stderr --config "$conf" 2>>"$D/log" &
  PID=$!
  for t in $(seq 1 $(( 200 * DL ))); do
    $CTL status >/dev/null 2>&1 && return 0
    kill -0 "$PID" 2>/dev/null || fail "selfcald died at start-up"
    sleep 0.05
  done
  fail "selfcald's control socket did not answer within $(( 10 * DL )) s"
}

# status_get PYEXPR: one value of the status JSON (s = the parsed object)
status_get() {
  $CTL --json status 2>/dev/null | python3 -c "import json,sys; s=json.load(sys.stdin); print($1)"
}

# play_times CSV...: for each pass, "start end" in the emulator's play
# time (emulated s from the start; passes joined by GAP, env EMU_GAP)
play_times() {
  python3 - "${EMU_GAP:?}" "$@" <<'PY'
import sys, datetime
gap = float(sys.argv[1]); t = 0.0
def sec(s):
    return datetime.datetime.strptime(s[:23], "%Y-%m-%dT%H:%M:%S.%f").timestamp()
for k, f in enumerate(sys.argv[2:]):
    rows = [l.split(",")[0] for l in open(f) if l[0].isdigit()]
    d = sec(rows[-1]) - sec(rows[0])
    if k:
        t += gap
    print("%.3f %.3f" % (t, t + d))
    t += d
PY
}

# shim_clockstep / shim_capinfo: the helpers of tests/shim (built by
# tests/shim/CMakeLists.txt into $B/tests/shim; built here with cc into
# $D when that build has not got them); print the path, or fail
shim_clockstep() {
  local so="$B/tests/shim/libscd_clockstep.so" src
  src="$(dirname "${BASH_SOURCE[0]}")/clockstep.c"
  [ -f "$so" ] && { echo "$so"; return 0; }
  cc -std=gnu99 -O2 -shared -fPIC -o "$D/libscd_clockstep.so" "$src" -ldl -lpthread \
    || fail "cannot build the clock shim"
  echo "$D/libscd_clockstep.so"
}
shim_capinfo() {
  local exe="$B/tests/shim/capinfo" src top
  src="$(dirname "${BASH_SOURCE[0]}")"
  top="$src/../.."
  [ -x "$exe" ] && { echo "$exe"; return 0; }
  [ -x "$D/capinfo" ] && { echo "$D/capinfo"; return 0; }
  cc -std=c99 -O2 -I "$top/io" -I "$top/include" -I "$top/support" -o "$D/capinfo" \
    "$src/capinfo.c" "$B/support/libselfcal_support.a" "$B/io/libselfcal_io.a" "$B/libselfcal.a" \
    -linih -lmodbus -lserialport -lgsl -lgslcblas -lerfa -lm || fail "cannot build capinfo"
  echo "$D/capinfo"
}

# capinfo_get FILE KEY: one value of a capinfo output file
capinfo_get() { sed -n "s/^$2=//p" "$1"; }
