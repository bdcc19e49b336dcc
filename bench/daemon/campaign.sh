#!/bin/bash
# bench/daemon/campaign.sh - the rolling campaign's resources (issue 16): the
# simulated 3-day, 3-satellite campaign of sh_selfcald_campaign.sh (44
# passes at 10 Hz, tests/campaign-scenario.bash) played through the unit
# emulator on a pty at 500 times real time into selfcald (defaults: the
# campaign on, 40x40, the nine terms).  Measured:
#   - each campaign update's wall time (the daemon's log line "campaign N:
#     ... M ms"), for the last updates (40 passes and more);
#   - peak resident memory (VmHWM) of the daemon at the end;
#   - CPU of the daemon's main thread (the poll loop: frames, pass
#     detection) per second of pass, with the campaign on and, in a second
#     run over the first 12 passes, with [campaign] enable = no: the loop's
#     cost in a pass must not change (the campaign runs on its own thread).
# A benchmark, not a test: it prints a table (quantity, target, measured)
# and exits 0 when it ran.  About 10 minutes.
# usage: bench/daemon/campaign.sh [--build DIR] [--keep]
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
B=${SELFCAL_BINARY_DIR:-$SRC/build}
KEEP=0
while [ $# -gt 0 ]; do
  case $1 in
    --build) B=$(cd "$2" && pwd); shift 2 ;;
    --keep) KEEP=1; shift ;;
    *) echo "usage: $0 [--build DIR] [--keep]" >&2; exit 2 ;;
  esac
done
W=$(mktemp -d /tmp/bench_campaign.XXXXXX)
EPID=; PID=
cleanup() {
  [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null
  [ -n "$EPID" ] && kill -KILL "$EPID" 2>/dev/null
  if [ $KEEP = 1 ]; then echo "kept: $W"; else rm -rf "$W"; fi
}
trap cleanup EXIT
die() { echo "bench: $*" >&2; exit 1; }
# shellcheck source=tests/campaign-scenario.bash
. "$SRC/tests/campaign-scenario.bash"
make_campaign "$W" 259200 || die "simulating the campaign"

ticks=$(getconf CLK_TCK)
# run NAME N_PASSES EXTRA_CONF: emulator + daemon over the first N passes;
# samples the main thread's CPU while a pass is open; leaves W/NAME/
run() {
  local name=$1 n=$2 extra=$3 d="$W/$1" files targets kind pty t
  mkdir -p "$d/state"
  files=$(head -"$n" "$W/passes.txt" | awk '{print $1}')
  targets=$(head -"$n" "$W/passes.txt" | awk '{print $2}' | paste -sd, -)
  # shellcheck disable=SC2086
  "$B/tools/selfcal-emu" --serial --speed 500 --gap 1200 --stats-file "$d/emu.stats" \
    --targets "$targets" $files >"$d/emu.out" 2>"$d/emu.err" &
  EPID=$!
  for t in $(seq 1 200); do grep -q '^READY ' "$d/emu.out" && break; sleep 0.05; done
  read -r _ kind pty _ < <(grep '^READY ' "$d/emu.out")
  [ "$kind" = serial ] || die "emulator: $(cat "$d/emu.err")"
  cat > "$d/d.conf" <<CONF
[daemon]
state_dir = $d/state
control_socket = $d/ctl.sock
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
drag_b_m2_kg = 0
$extra
[io]
site = bench
year = 2026
unit.radar.id = 1
unit.radar.protocol = frames
unit.radar.port = $pty
unit.radar.unit_time = yes
CONF
  "$B/daemon/selfcald" --stderr --config "$d/d.conf" 2>"$d/log" &
  PID=$!
  local ctl="$B/tools/selfcalctl --socket $d/ctl.sock" prev="" cpu_pass=0 s_pass=0
  : > "$d/samples"
  # every 0.5 s: is a pass open; the main thread's utime+stime (ticks)
  while kill -0 $EPID 2>/dev/null; do
    local st active cpu
    st=$($ctl --json status 2>/dev/null | tr -d ' \n')
    active=$(echo "$st" | sed -n 's/.*"pass":{"active":\([a-z]*\).*/\1/p')
    cpu=$(awk '{print $14 + $15}' "/proc/$PID/task/$PID/stat" 2>/dev/null)
    echo "$(date +%s.%N) ${active:-x} ${cpu:-0}" >> "$d/samples"
    grep -q '^passes_done='"$n"'$' "$d/emu.stats" 2>/dev/null && break
    sleep 0.5
  done
  # the last update over all passes
  for t in $(seq 1 600); do
    $ctl --json status 2>/dev/null | tr -d ' \n' | grep -q '"campaign":{[^}]*"busy":false' && \
      ! $ctl --json status 2>/dev/null | tr -d ' \n' | grep -q '"pass":{"active":true' && break
    sleep 0.5
  done
  awk '/VmHWM/ {print $2}' "/proc/$PID/status" > "$d/hwm_kb"
  kill -TERM $PID; wait $PID; PID=
  kill -TERM $EPID; wait $EPID 2>/dev/null; EPID=
}
NP=$(wc -l < "$W/passes.txt")
run on "$NP" ""
run off 12 "enable = no"

python3 - "$W" "$ticks" "$NP" <<'PY'
import re, sys
w, hz, n = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
def loop_cpu(d):
    rows = [l.split() for l in open(w + "/" + d + "/samples")]
    busy = wall = 0.0
    for a, b in zip(rows, rows[1:]):
        if a[1] == "true" and b[1] == "true":
            wall += float(b[0]) - float(a[0])
            busy += (float(b[2]) - float(a[2])) / hz
    return 100 * busy / wall if wall else float("nan"), wall
ups = [(int(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))) for m in
       (re.search(r"campaign (\d+): (\d+) passes .* (\d+) ms \((\d+) ms CPU\)", l)
        for l in open(w + "/on/log")) if m]
last = [u[2] for u in ups if u[1] >= 40]
last_cpu = [u[3] for u in ups if u[1] >= 40]
hwm = int(open(w + "/on/hwm_kb").read()) / 1024
on, won = loop_cpu("on")
off, woff = loop_cpu("off")
print("%-62s %-12s %s" % ("quantity", "target", "measured"))
print("%-62s %-12s %s" % ("campaign update at pass end, 40-44 passes (%d updates)" % len(last),
      "< 200 ms", "%d .. %d ms, median %d" % (min(last), max(last), sorted(last)[len(last) // 2])
      if last else "n/a"))
print("%-62s %-12s %s" % ("  its solving thread's CPU time (the wall time less the emulator's share)",
      "", "%d .. %d ms, median %d" % (min(last_cpu), max(last_cpu),
                                      sorted(last_cpu)[len(last_cpu) // 2]) if last_cpu else "n/a"))
print("%-62s %-12s %.1f MiB" % ("peak resident memory of selfcald (3 days, %d passes)" % n, "< 32 MiB", hwm))
print("%-62s %-12s %.2f %% (campaign on, %.0f s of pass) / %.2f %% (off, %.0f s)" % (
      "main thread CPU in a pass (500x real time)", "unchanged", on, won, off, woff))
PY
