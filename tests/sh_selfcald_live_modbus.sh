#!/bin/bash
# sh_selfcald_live_modbus - sh_selfcald_live.sh over Modbus TCP: the
# emulator (tools/selfcal-emu) is a Modbus TCP server on 127.0.0.1 with a
# free port (port 0, the port it got in its READY line) playing three
# simulated passes with known biases in its default register map; the
# daemon polls its input block on a timer from the poll loop (each image
# captured before decoding), detects the passes, estimates and fuses them,
# and in auto write-back mode writes the zero values into the emulator's
# holding registers and reads them back.  Both processes are started by this script,
# waited for (the emulator's READY line, the daemon's control socket) and
# stopped by pid; the emulator injects Modbus exceptions.  Checks: three
# passes estimated; the injected faults counted; exactly one correction,
# verified; the zero registers hold it (the emulator's stats); the
# pass after it sees b + c; the fused raw bias within 3 sigma of the truth;
# a non-empty capture under state_dir/captures.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_live_modbus

# truth: range 12 m, azimuth 0.5 mrad, elevation -0.3 mrad; 400 s passes
# (the replay test's 900 s ones, shortened to keep this test near 40 s)
make_passes 400

# 50 times real time: a 400 s pass in 8 s, polled every 1 ms (in practice
# a few ms: most of the 10 Hz samples); max_gap_s = 5 s of data = 100 ms of
# wall time between polls tolerated (50 ms at 100 times broke passes up on
# a loaded 2-core machine: Modbus has no buffer, a sample not polled is
# gone); --gap 600 s = 12 s of wall time, in which the unit repeats its last
# sample (the pipe drops repeats), the daemon sees it go quiet (5 s of
# wall time), estimates the pass and writes back before the next pass
# (with 350 s, 7 s, an ASan build under a CPU hog took 2.2 s to estimate
# pass 2 and wrote after pass 3 had begun: pass 3 did not see b + c).
# --start-on-poll: the play clock
# starts at the daemon's first poll of the input block (its loop runs);
# --max-lag-ms 2: inside a pass it runs at most 2 ms of wall time (one
# 10 Hz sample interval at 50 times real time) past the daemon's last poll,
# so the daemon reads every sample however seldom a busy machine lets it
# poll (stats: holds, held_ms; with 1 ms, half an interval, a quiet run
# took 82 s instead of 37)
# injected faults (seeded): 0.2 % of the replies are exception 6 (busy)
"$B/tools/selfcal-emu" --modbus-tcp 127.0.0.1:0 --start-on-poll --max-lag-ms 2 --speed 50 --gap 600 \
  --stats-file "$D/emu.stats" \
  --seed 7 --exception 0.002 \
  "$D/p1.csv" "$D/p2.csv" "$D/p3.csv" >"$D/emu.out" 2>"$D/emu.err" &
EPID=$!
for t in $(seq 1 $(( 100 * DL ))); do
  grep -q '^READY ' "$D/emu.out" && break
  kill -0 $EPID 2>/dev/null || fail "emulator died: $(cat "$D/emu.err")"
  sleep 0.05
done
read -r _ kind pty _ < <(grep '^READY ' "$D/emu.out")
[ "$kind" = modbus-tcp ] && [ -n "$pty" ] || fail "emulator READY line: $(cat "$D/emu.out")"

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
max_gap_s = 5
[writeback]
mode = auto
[corrections]
backend = io
[io]
site = sh_selfcald_live
year = 2026
unit.radar.id = 1
unit.radar.protocol = modbus-tcp
unit.radar.port = $pty
unit.radar.poll_ms = 1
# 4 ms at 50 times real time: the default idle poll of 200 ms of real time
unit.radar.idle_poll_ms = 4
unit.radar.unit_time = yes
CONF

"$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
PID=$!
# three passes of 8 s with 12 s gaps: estimated within 60 s (x DL)
wait_estimated 3 60
save_answers
stop_pid $PID selfcald; PID=
stop_pid $EPID emulator; EPID=
cap=$(ls "$D"/state/captures/*.cap 2>/dev/null | head -1)
[ -n "$cap" ] && [ -s "$cap" ] || fail "no capture written"
echo "capture: $(stat -c %s "$cap") bytes"
cat "$D/emu.stats"

python3 -B - "$D" "$(dirname "$0")" <<'PY' || fail "checks on the daemon's answers"
import sys
sys.path.insert(0, sys.argv[2])
from selfcald_answers import Answers, fused_three, one_verified, saw_b_plus_c
a = Answers(sys.argv[1])
st, emu = a.st, a.emu
ok = fused_three(a)
c = one_verified(a)
print("injected: %s busy exceptions; daemon faults modbus %d port %d" % (
    emu["exceptions"], st["faults"]["modbus"], st["faults"]["port"]))
assert int(emu["exceptions"]) > 0, emu
assert st["faults"]["modbus"] + st["faults"]["port"] > 0, st["faults"]
saw_b_plus_c(a, c)
sys.exit(0 if ok else 1)
PY
echo PASS
