#!/bin/bash
# sh_selfcald_hostile_ctl - the control socket against hostile and broken
# peers (issue 14, defects 4 and 12).  selfcald (no units: a replay of
# nothing, --stay) is started here, waited for through its socket and
# stopped by pid; so is the holder of idle connections.  Checks:
#  - 12 idle connections held open (each one dropped by the daemon is
#    opened again 20 ms later): 40 `selfcalctl pause`, each either exit 0
#    with the daemon's confirmation on stdout or a non-zero exit with a
#    message; none silent exit 0, none killed by SIGPIPE; afterwards
#    `status` says paused; the daemon told the dropped idle clients why
#    (the holder read "error: busy");
#  - a request with a NUL byte gets an "error: malformed request" reply
#    at once (it was dropped after 2 s without a word);
#  - the daemon stopped (SIGSTOP): selfcalctl --timeout 2 exits 3 within
#    its timeout (it used to hang); the daemon gone (SIGKILL, the socket
#    file left): exit 3 at once.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_ctl
HPID=
cleanup_hostile() { [ -n "$HPID" ] && kill -KILL "$HPID" 2>/dev/null; test_cleanup; }
trap cleanup_hostile EXIT

mkdir -p "$D/state"
cat > "$D/d.conf" <<CONF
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
[writeback]
mode = auto
[corrections]
backend = file
file = $D/state/unit-corr.txt
CONF
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay /dev/null --stay 2>"$D/log" &
PID=$!
wait_for 's is not None and not s["writeback"]["paused"]' 10 "the daemon answering, not paused"

# ---- 12 idle connections, kept open ----------------------------------------
python3 - "$D/ctl.sock" "$D/holder" <<'PY' &
import os, select, socket, sys, time
path, out = sys.argv[1], sys.argv[2]
N = 12
conns, busy, reopened = {}, 0, 0
def connect():
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    conns[s.fileno()] = s
for _ in range(N):
    connect()
open(out + ".ready", "w").write("ready %d\n" % len(conns))
due = []
while True:
    r, _, _ = select.select(list(conns.values()), [], [], 0.02)
    for s in r:
        try:
            data = s.recv(256)
        except OSError:
            data = b""
        if b"error: busy" in data:
            busy += 1
        del conns[s.fileno()]
        s.close()
        due.append(time.monotonic() + 0.02)
    now = time.monotonic()
    while due and due[0] <= now and len(conns) < N:
        due.pop(0)
        try:
            connect()
            reopened += 1
        except OSError:
            due.append(now + 0.02)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("open=%d\nbusy=%d\nreopened=%d\n" % (len(conns), busy, reopened))
    os.replace(tmp, out)
PY
HPID=$!
wait_for "lines('$D/holder.ready', 'ready 12')" 10 "12 idle connections open"

silent=0 sigpipe=0 ok=0 refused=0
for i in $(seq 1 40); do
  out=$($CTL pause 2>"$D/pause.err"); rc=$?
  case $rc in
    0) if [ "$out" = "write-back paused" ]; then ok=$((ok + 1)); else silent=$((silent + 1)); echo "call $i: exit 0, stdout '$out'"; fi ;;
    141) sigpipe=$((sigpipe + 1)) ;;
    *) refused=$((refused + 1)); [ -s "$D/pause.err" ] || { echo "call $i: exit $rc without a message"; silent=$((silent + 1)); } ;;
  esac
done
cat "$D/holder"
echo "40 pause calls with 12 idle connections: $ok confirmed, $refused non-zero with a message, $silent silent, $sigpipe SIGPIPE"
[ "$silent" -eq 0 ] || fail "$silent pause calls said nothing (want 0)"
[ "$sigpipe" -eq 0 ] || fail "$sigpipe pause calls died of SIGPIPE (want 0)"
[ "$ok" -ge 1 ] || fail "no pause call confirmed (want >= 1)"
wait_for 's["writeback"]["paused"]' 10 "write-back paused after the pause calls"
busy=$(sed -n 's/^busy=//p' "$D/holder")
[ "${busy:-0}" -ge 1 ] || fail "the dropped idle clients were not told 'error: busy' (got ${busy:-0})"
kill -KILL $HPID; wait $HPID 2>/dev/null; HPID=

# ---- a NUL byte in a request -------------------------------------------------
python3 - "$D/ctl.sock" <<'PY' || fail "NUL byte request"
import socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.settimeout(1.5)   # the old daemon dropped it silently after 2 s
s.connect(sys.argv[1])
t = time.monotonic()
s.sendall(b"status\x00 json\n")
data = b""
while True:
    d = s.recv(4096)
    if not d:
        break
    data += d
print("NUL byte request: %r after %.3f s" % (data, time.monotonic() - t))
assert data.startswith(b"error: malformed request"), data
PY
$CTL resume >/dev/null || fail "resume"

# ---- a stopped daemon, then none --------------------------------------------
kill -STOP "$PID"
t0=$(date +%s.%N)
$CTL --timeout 2 status >/dev/null 2>"$D/stopped.err"; rc=$?
t1=$(date +%s.%N)
kill -CONT "$PID"
dt=$(python3 -c "print('%.2f' % ($t1 - $t0))")
echo "stopped daemon: exit $rc after $dt s: $(cat "$D/stopped.err")"
[ $rc -eq 3 ] || fail "selfcalctl against a stopped daemon: exit $rc (want 3)"
python3 -c "import sys; sys.exit(0 if 1.9 <= $dt <= 2 + 8 * $DL else 1)" \
  || fail "selfcalctl against a stopped daemon gave up after $dt s (want its timeout, 2 s)"
grep -q "daemon unreachable" "$D/stopped.err" || fail "no 'daemon unreachable' message"
$CTL pause >/dev/null || fail "pause after SIGCONT"
kill -KILL "$PID"; wait "$PID" 2>/dev/null; PID=
$CTL --timeout 2 pause >/dev/null 2>"$D/gone.err"; rc=$?
echo "no daemon: exit $rc: $(cat "$D/gone.err")"
[ $rc -eq 3 ] || fail "selfcalctl with no daemon: exit $rc (want 3)"
echo PASS
