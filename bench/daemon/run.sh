#!/bin/bash
# bench/daemon/run.sh - the daemon's resources benchmark (issue 7,
# docs/resources.md): selfcald against the unit emulator (tools/selfcal-emu)
# at 100 Hz angles + 100 Hz range, every process started and stopped by
# its pid here.  A benchmark, not a test: it prints one table (quantity,
# target, measured, verdict) and, with --json FILE, writes it as JSON.
#
# Phases (default: serial, latency, modbus; about 4 minutes):
#   serial   emulator --serial --speed 1 --range-every 1 on a pty: a short
#            pass, IDLE s of idle, then a pass; CPU (utime+stime of all
#            threads, /proc/PID/stat, and the sum of /proc/PID/task/*/schedstat),
#            VmRSS / VmHWM, frames received (from the capture) and heap calls
#            (LD_PRELOAD bench/malloc_count.c) over WINDOW s inside the pass and
#            IDLE s idle; backtraces of the first allocations in the pass window
#   latency  two 10-minute passes at 100 Hz (about 60,800 angle + 60,800
#            range frames each) played --lat-speed times real time, write-back auto:
#            pass end -> verified write-back after the second, broken down
#            (LD_PRELOAD bench/daemon/handoff_trace.c, stderr time-stamped by
#            bench/daemon/tstamp.c); VmHWM after the two estimations
#   modbus   the serial phase over Modbus TCP (emulator --modbus-tcp
#            127.0.0.1:0, polled every --mb-poll-ms), MB_WINDOW s / MB_IDLE s
#   mblat    the latency phase over Modbus TCP (not in the default set:
#            about 80 s more; the daemon sees what its polls catch)
#
# usage: bench/daemon/run.sh [--build DIR] [--work DIR] [--json FILE]
#          [--phases LIST] [--window S] [--idle S] [--mb-window S] [--mb-idle S]
#          [--lat-speed X] [--mb-poll-ms N] [--mb-lat-speed X] [--keep]
# --work DIR keeps everything there (and reuses its simulated passes); by
# default a temporary directory, removed at the end unless --keep.
# Exit status: 0 ran (verdicts are in the table, a target not met is not an
# error); 1 a phase failed (message says which); 2 usage.
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
B=${SELFCAL_BINARY_DIR:-$SRC/build}
W=
JSON=
PHASES=serial,latency,modbus
WINDOW=60
IDLE=30
MB_WINDOW=30
MB_IDLE=15
LAT_SPEED=40
MB_POLL_MS=5
MB_LAT_SPEED=20
KEEP=0
usage() { sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-2}"; }
while [ $# -gt 0 ]; do
  case $1 in
    --build) B=$2; shift ;;
    --work) W=$2; shift ;;
    --json) JSON=$2; shift ;;
    --phases) PHASES=$2; shift ;;
    --window) WINDOW=$2; shift ;;
    --idle) IDLE=$2; shift ;;
    --mb-window) MB_WINDOW=$2; shift ;;
    --mb-idle) MB_IDLE=$2; shift ;;
    --lat-speed) LAT_SPEED=$2; shift ;;
    --mb-poll-ms) MB_POLL_MS=$2; shift ;;
    --mb-lat-speed) MB_LAT_SPEED=$2; shift ;;
    --keep) KEEP=1; shift 0 ;;
    -h|--help) usage 0 ;;
    *) echo "run.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
  shift
done
for x in selfcald selfcalctl tools/selfcal-emu tools/selfcal-sim; do
  [ -x "$B/$x" ] || { echo "run.sh: $B/$x not built (--build DIR)" >&2; exit 1; }
done
command -v python3 >/dev/null || { echo "run.sh: python3 needed" >&2; exit 1; }
TMPW=0
if [ -z "$W" ]; then W=$(mktemp -d /tmp/selfcald-bench.XXXXXX); TMPW=1; else mkdir -p "$W"; fi
W=$(cd "$W" && pwd)

PIDS=()   # every process started here, stopped by its pid
cleanup() {
  local p
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null; done
  # a temporary work directory goes unless --keep; --work DIR is kept
  # (its simulated passes are reused by the next run)
  [ $KEEP = 1 ] || [ $TMPW = 0 ] || rm -rf "$W"
}
trap cleanup EXIT
die() { echo "run.sh: $*" >&2; exit 1; }
forget() { local p n=(); for p in "${PIDS[@]}"; do [ "$p" = "$1" ] || n+=("$p"); done; PIDS=("${n[@]}"); }
# stop PID: SIGTERM, wait for it (our child: not from a subshell), exit status in RC
stop() { kill -TERM "$1" 2>/dev/null; wait "$1"; RC=$?; forget "$1"; }
now() { date +%s.%N; }
sleep_until() {
  local d
  d=$(awk -v a="$1" -v b="$(now)" 'BEGIN { d = a - b; printf "%.3f", (d > 0 ? d : 0) }')
  sleep "$d"
}
add() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.6f", a + b }'; }

# ---- helpers built here unless the build tree has them ----------------------
TOOLS=$W/tools
mkdir -p "$TOOLS"
find_or_build() {   # NAME SOURCE KIND(so|exe)
  local f
  for f in "$B/bench/daemon/$1" "$B/bench/$1"; do [ -e "$f" ] && { echo "$f"; return; }; done
  f=$TOOLS/$1
  if [ ! -e "$f" ] || [ "$2" -nt "$f" ]; then
    if [ "$3" = so ]; then cc -std=c99 -O2 -g -fPIC -shared -o "$f" "$2" -ldl || return 1
    else cc -std=c99 -O2 -g -o "$f" "$2" || return 1; fi
  fi
  echo "$f"
}
MC=$(find_or_build libmalloc_count.so "$SRC/bench/malloc_count.c" so) || die "cannot build malloc_count"
HT=$(find_or_build libhandoff_trace.so "$HERE/handoff_trace.c" so) || die "cannot build handoff_trace"
TS=$(find_or_build selfcald-tstamp "$HERE/tstamp.c" exe) || die "cannot build tstamp"

# ---- passes: the seed's orbit (sh_selfcald_live.sh), rises 16.45 s after T0 --
# with the standard atmosphere's refraction when selfcal-sim has it (the
# daemon's pipeline removes it by default, as in tests/selfcald-lib.bash)
REFR=()
"$B/tools/selfcal-sim" --help 2>/dev/null | grep -q -- --refraction && REFR=(--refraction 1013.25,15,60)
sim() {   # OUT DAY SPAN_S
  [ -s "$1" ] && return 0
  "$B/tools/selfcal-sim" --station 40,116,50 --epoch "2026-03-0$2T04:00:00Z" \
    --elements 7178137,0.001,98,346.09502,90,287.574175 --span "$3" --rate 100 --mask 5 \
    --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed "$2" --gravity 20x20 "${REFR[@]}" \
    -o "$1.tmp" 2>/dev/null && mv "$1.tmp" "$1" || die "selfcal-sim $1"
}

# ---- one snapshot of the daemon: NAME PID DIR ------------------------------
snap() {
  local f=$3/snap.$1 pid=$2 st ticks sched=0 t x
  t=$(now)
  read -r -a st < "/proc/$pid/stat" || die "daemon $pid gone"
  # fields 14 utime, 15 stime (clock ticks, all threads); comm has no blanks
  ticks=$(( st[13] + st[14] ))
  for x in /proc/"$pid"/task/*/schedstat; do
    read -r a _ < "$x" 2>/dev/null && sched=$((sched + a))
  done
  {
    echo "t_real=$t"
    echo "ticks=$ticks"
    echo "sched_ns=$sched"
    awk '/^VmRSS|^VmHWM|^Threads|^voluntary_ctxt_switches|^nonvoluntary_ctxt_switches/ { gsub(":", ""); print $1 "=" $2 }' "/proc/$pid/status"
    if [ -s "$3/mc.cnt" ]; then
      od -A n -t u8 -v -N 136 "$3/mc.cnt" | tr -s ' \n' '  ' | awk '{
        n = split("magic pid malloc calloc realloc free posix_memalign aligned_alloc memalign bytes main other trace_left traces live peak big", k, " ")
        for (i = 1; i <= n; i++) print "mc_" k[i] "=" $i }'
    fi
  } > "$f"
}
# ask the shim for backtraces of the next N allocations: DIR N
arm_trace() {
  python3 -c 'import struct,sys; f=open(sys.argv[1],"r+b"); f.seek(96); f.write(struct.pack("=Q", int(sys.argv[2])))' "$1/mc.cnt" "$2"
}

# ---- emulator and daemon -----------------------------------------------------
EPID= PID= TPID=
start_emu() {   # DIR ARGS... ; sets EPID, EKIND, EWHERE, E0
  local d=$1 t; shift
  "$B/tools/selfcal-emu" "$@" --stats-file "$d/emu.stats" >"$d/emu.out" 2>"$d/emu.err" &
  EPID=$!; PIDS+=("$EPID")
  for t in $(seq 1 200); do
    grep -q '^READY ' "$d/emu.out" && break
    kill -0 "$EPID" 2>/dev/null || die "emulator died: $(cat "$d/emu.err")"
    sleep 0.02
  done
  E0=$(now)
  read -r _ EKIND EWHERE _ < <(grep '^READY ' "$d/emu.out") || die "no READY from the emulator"
}
write_conf() {  # DIR PROTOCOL PORT EXTRA_UNIT_LINES
  mkdir -p "$1/state"
  cat > "$1/d.conf" <<CONF
[daemon]
state_dir = $1/state
control_socket = $1/ctl.sock
capture = yes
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
[io]
site = selfcald-bench
year = 2026
unit.radar.id = 1
unit.radar.protocol = $2
unit.radar.port = $3
unit.radar.unit_time = yes
$4
CONF
}
start_daemon() {   # DIR PRELOAD [BIG] ; stderr time-stamped into DIR/log; sets PID TPID
  local d=$1 t
  rm -f "$d/log.fifo"; mkfifo "$d/log.fifo"
  "$TS" < "$d/log.fifo" > "$d/log" &
  TPID=$!; PIDS+=("$TPID")
  env LD_PRELOAD="$2" MALLOC_COUNT_FILE="$d/mc.cnt" MALLOC_COUNT_TRACE="$d/mc.trace" \
    MALLOC_COUNT_BIG="${3:-}" \
    HANDOFF_TRACE_FILE="$d/handoff.trace" \
    "$B/daemon/selfcald" --stderr --config "$d/d.conf" 2>"$d/log.fifo" &
  PID=$!; PIDS+=("$PID")
  for t in $(seq 1 250); do
    [ -S "$d/ctl.sock" ] && return 0
    kill -0 "$PID" 2>/dev/null || die "selfcald died: $(tail -5 "$d/log")"
    sleep 0.02
  done
  die "selfcald: no control socket after 5 s"
}
ctl() { "$B/tools/selfcalctl" --socket "$1/ctl.sock" --json status > "$1/$2.json" 2>/dev/null; }
stop_all() {   # DIR
  stop "$PID"; echo "daemon_exit=$RC" >> "$1/meta"
  wait "$TPID" 2>/dev/null; forget "$TPID"
  stop "$EPID"; echo "emu_exit=$RC" >> "$1/meta"
  # captures: the state dir's, oldest first (rotation may have cut several)
  ls -1tr "$1"/state/captures/*.cap 2>/dev/null > "$1/captures"
}

# ---- steady state (serial or Modbus) -----------------------------------------
# DIR EMU_MODE_ARGS PROTOCOL WINDOW IDLE UNIT_LINES
steady() {
  local d=$W/$1 win=$4 idle=$5 gap t_idle0 t_main t_win0 t_end
  mkdir -p "$d"; : > "$d/meta"
  gap=$(( idle + 8 ))
  # a 1.5 s piece of a pass at 60 deg (too short: recorded, not estimated),
  # gap, the measured pass
  sim "$W/day1.csv" 1 400
  [ -s "$W/short.csv" ] || awk '/^#/ || /^utc,/ || (++n > 30000 && n <= 30150)' "$W/day1.csv" > "$W/short.csv"
  sim "$W/main-$win.csv" 2 $(( win + 32 ))
  start_emu "$d" $2 --speed 1 --range-every 1 --gap "$gap" "$W/short.csv" "$W/main-$win.csv"
  write_conf "$d" "$3" "$EWHERE" "$6"
  start_daemon "$d" "$MC"
  echo "phase=$1 window_s=$win idle_s=$idle e0=$E0 pid=$PID" >> "$d/meta"
  # idle: from 5 s after the emulator started (short pass over, quiet seen)
  t_idle0=$(add "$E0" 5)
  sleep_until "$t_idle0"; ctl "$d" st.idle0; snap idle0 "$PID" "$d"
  sleep_until "$(add "$t_idle0" "$idle")"; snap idle1 "$PID" "$d"; ctl "$d" st.idle1
  # the pass: 1.55 s + gap after the start; the window from 5 s into it
  t_main=$(add "$E0" "$(add 1.55 "$gap")")
  t_win0=$(add "$t_main" 5)
  sleep_until "$(add "$t_win0" -1)"; ctl "$d" st.win0
  sleep_until "$t_win0"; snap win0 "$PID" "$d"; arm_trace "$d" 200
  t_end=$(add "$t_win0" "$win")
  sleep_until "$t_end"; snap win1 "$PID" "$d"; arm_trace "$d" 0; ctl "$d" st.win1
  snap end "$PID" "$d"
  stop_all "$d"
}

# ---- latency: two 10-minute passes, write-back after the second --------------
# DIR EMU_MODE_ARGS PROTOCOL SPEED UNIT_LINES
latency() {
  local d=$W/$1 speed=$4 gap_s t
  mkdir -p "$d"; : > "$d/meta"
  # 620 s span: about 60,800 samples at 100 Hz (the pass rises at 16.45 s)
  sim "$W/lat1.csv" 1 620
  sim "$W/lat2.csv" 2 620
  # 10 s of wall time between passes: quiet (1 s), estimation, write
  gap_s=$(awk -v s="$speed" 'BEGIN { print 10 * s }')
  start_emu "$d" $2 --speed "$speed" --range-every 1 --gap "$gap_s" "$W/lat1.csv" "$W/lat2.csv"
  write_conf "$d" "$3" "$EWHERE" "$5"
  # the hand-off trace, and the heap counter for the peak (its cost, a few
  # atomic adds per allocation, is inside the estimation time measured)
  start_daemon "$d" "$HT $MC" 1048576
  echo "phase=$1 speed=$speed e0=$E0 pid=$PID" >> "$d/meta"
  # both passes played: 2 x 600 s / speed + 10 s; then up to 60 s for the write
  t=$(add "$E0" "$(awk -v s="$speed" 'BEGIN { print 2 * 583.6 / s + 10 }')")
  sleep_until "$t"
  for t in $(seq 1 600); do
    grep -q 'write-back [0-9]* verified' "$d/log" && break
    grep -q 'write-back ALARM' "$d/log" && break
    kill -0 "$PID" 2>/dev/null || die "selfcald died: $(tail -5 "$d/log")"
    sleep 0.1
  done
  sleep 0.5
  ctl "$d" st.end; snap end "$PID" "$d"
  "$B/tools/selfcalctl" --socket "$d/ctl.sock" --json passes > "$d/passes.json" 2>/dev/null
  stop_all "$d"
}

# the commit measured: that of the build's source tree (a git checkout, or
# a tree exported with git archive and a COMMIT file in it)
bsrc=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$B/CMakeCache.txt" 2>/dev/null)
if git -C "${bsrc:-/nonexistent}" rev-parse HEAD >/dev/null 2>&1; then
  commit=$(git -C "$bsrc" rev-parse --short HEAD)
  dirty=$(git -C "$bsrc" status --porcelain --untracked-files=no | grep -c . || true)
else
  commit=$(cat "$bsrc/COMMIT" 2>/dev/null || echo unknown); dirty=0
fi
echo "commit=$commit dirty_files=$dirty build=$B" > "$W/run.meta"
MB_LINES="unit.radar.poll_ms = $MB_POLL_MS"
IFS=, read -r -a phase_list <<< "$PHASES"
for ph in "${phase_list[@]}"; do
  case $ph in
    serial) steady serial --serial frames "$WINDOW" "$IDLE" "" ;;
    modbus) steady modbus "--modbus-tcp 127.0.0.1:0" modbus-tcp "$MB_WINDOW" "$MB_IDLE" "$MB_LINES" ;;
    latency) latency latency --serial frames "$LAT_SPEED" "" ;;
    mblat) latency mblat "--modbus-tcp 127.0.0.1:0" modbus-tcp "$MB_LAT_SPEED" \
             "unit.radar.poll_ms = 1" ;;
    *) die "unknown phase '$ph'" ;;
  esac
done
python3 "$HERE/analyze.py" "$W" ${JSON:+--json "$JSON"}
