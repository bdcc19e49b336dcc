#!/bin/bash
# sh_selfcald_fault_disk - a full disk.  The daemon's state_dir is a 16 MiB
# tmpfs (in a private mount namespace, `unshare -m`, so nothing is left
# mounted whatever happens; exit 77 = skipped where it cannot be mounted,
# e.g. not root); the emulator (300 times real time, 10 s of wall time
# between passes) plays the three passes of sh_selfcald_live.sh.  While
# pass 1 is read, a ballast file fills the tmpfs to the last block: the
# capture's next write fails (ENOSPC), passes.txt cannot be replaced.
# After pass 1 has been estimated with the disk full, the ballast is
# removed.  (16 MiB: each pass's report - report.json ~2 MB, report.html
# ~1.4 MB - needs twice its size while it is replaced; with 4 MiB the
# reports alone filled the disk again after the ballast went.)  Both processes are started here, waited for and stopped by
# pid.  Checks: the daemon alive and answering; disk_full faults counted
# (the capture, the state file) with their log lines; the capture reported
# not writing, bytes not captured counted; pass 1 estimated while the disk
# was full, and passes.txt meanwhile either absent or a whole earlier
# version (a copy loads); once space is back passes.txt is written with
# every pass, the capture resumes in a new file; every capture file
# replays (capinfo: clean end or a torn last record); a restart on a copy
# of the state loads it; fused within 3 sigma, corrections verified.
set -u
B=${SELFCAL_BINARY_DIR:?}
if [ -z "${SCD_FAULT_DISK_NS:-}" ]; then
  [ "$(id -u)" -eq 0 ] || { echo "not root: cannot mount a tmpfs"; exit 77; }
  unshare -m true 2>/dev/null || { echo "unshare -m not possible here"; exit 77; }
  SCD_FAULT_DISK_NS=1 exec unshare -m --propagation private bash "$0" "$@"
fi
D=$(mktemp -d /tmp/sh_selfcald_fault_disk.XXXXXX)
PID=
EPID=
cleanup() {
  [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null
  [ -n "$EPID" ] && kill -KILL "$EPID" 2>/dev/null
  # gone before the unmount (their files keep the tmpfs busy): children
  # of this shell, waited for by pid
  [ -n "$PID$EPID" ] && wait $PID $EPID 2>/dev/null
  mountpoint -q "$D/state" && umount "$D/state"
  rm -rf "$D"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; [ -f "$D/log" ] && tail -30 "$D/log"; exit 1; }
command -v python3 >/dev/null || { echo "python3 needed to read the JSON"; exit 77; }
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
CTL="$B/tools/selfcalctl --socket $D/ctl.sock"
CAPINFO=$(shim_capinfo) || exit 1

mkdir -p "$D/state"
mount -t tmpfs -o size=16m,mode=0755 tmpfs "$D/state" 2>/dev/null || { echo "cannot mount a tmpfs"; exit 77; }
make_passes 900
start_emu --serial --speed 300 --gap 3000 "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
start_daemon "$D/d.conf"

wait_for 's["pass"]["active"] and s["capture"]["writing"]' 20 "pass 1 being read and captured"
dd if=/dev/zero of="$D/state/ballast" bs=4k 2>/dev/null  # until ENOSPC
echo "tmpfs: $(df -k --output=avail "$D/state" | tail -1) KiB left after the ballast"
wait_for 's["faults"]["disk_full"] >= 1 and not s["capture"]["writing"]' 10 "the capture's ENOSPC counted"
wait_estimated 1 20
wait_for 's["faults"]["disk_full"] >= 2' 10 "passes.txt not written: disk_full counted"
# (the second disk_full may be a report's: the state file's own log line)
wait_for "lines('$D/log', 'selfcald: warning: state: ') >= 1" 10 "the state file's ENOSPC logged"
# meanwhile the state file is absent or whole: a copy loads
mkdir -p "$D/copy1"
cp "$D"/state/passes.txt "$D"/state/corrections.txt "$D/copy1/" 2>/dev/null
n_full=$(grep -c '^pass ' "$D/copy1/passes.txt" 2>/dev/null)
sed -e "s|^state_dir = .*|state_dir = $D/copy1|" -e "s|^control_socket = .*|control_socket = $D/copy1.sock|" \
    -e "s|^capture = yes|capture = no|" -e '/^\[io\]/,$d' -e 's|^backend = io|backend = none|' -e 's|^mode = auto|mode = off|' \
    "$D/d.conf" > "$D/copy.conf"
"$B/daemon/selfcald" --stderr --config "$D/copy.conf" --replay /dev/null 2>"$D/copy1.log"
grep -q "err: state" "$D/copy1.log" && fail "state written while the disk was full does not load: $(cat "$D/copy1.log")"
rm -f "$D/state/ballast"
echo "space back; passes.txt held ${n_full:-0} passes while the disk was full"
wait_for 's["capture"]["writing"]' 30 "the capture resumed"
wait_estimated 3 50
wait_for "$SETTLED" 20 "every pass recorded"
# the state written since: passes.txt holds every pass the daemon reports
# (it is rewritten at a state tick, status_interval_s = 0.5)
wait_for "lines('$D/state/passes.txt', 'pass ') == len(p)" 10 "passes.txt written with every pass"
save_answers
df -k "$D/state" | tail -1
ls -l "$D/state/reports/latest" | tail -n +2
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep -E "No space left|disk" "$D/log" | head -5
grep -q "warning: capture .*: No space left on device; file closed" "$D/log" \
  || fail "no log line for the capture's ENOSPC"
grep -q "warning: state: .*/passes.txt not written: No space left on device" "$D/log" \
  || fail "no log line for passes.txt not written"

# every capture replays; the state loads after all this
for c in "$D"/state/captures/*.cap; do
  "$CAPINFO" "$c" > "$c.info"; rc=$?
  [ $rc -le 1 ] || fail "capture $c not replayable (capinfo exit $rc)"
  echo "$(basename "$c"): $(capinfo_get "$c.info" records) records, $(capinfo_get "$c.info" obs) observations, torn=$(capinfo_get "$c.info" torn)"
done
n_caps=$(ls "$D"/state/captures/*.cap | wc -l)
[ "$n_caps" -ge 2 ] || fail "want >= 2 capture files (the one the disk filled, the resumed one), got $n_caps"
n_pass=$(grep -c '^pass ' "$D/state/passes.txt")
mkdir -p "$D/copy2" && cp "$D"/state/*.txt "$D/copy2/"
sed -i "s|copy1|copy2|g" "$D/copy.conf"
"$B/daemon/selfcald" --stderr --config "$D/copy.conf" --replay /dev/null 2>"$D/copy2.log"
grep -q "err: state" "$D/copy2.log" && fail "the final state does not load: $(cat "$D/copy2.log")"

python3 - "$D" "$n_pass" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d, n_file = sys.argv[1], int(sys.argv[2])
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
allp = json.load(open(d + "/passes.json"))["passes"]
truth = [12.0, 0.5e-3, -0.3e-3]
bad = []
def want(ok, what, w, g):
    if not ok:
        bad.append("%s: want %s, got %s" % (what, w, g))
for p in allp:
    print("pass %d: %s, %d samples, %.0f s, estimated %s" % (p["id"], p["quality"], p["samples"], p["duration_s"], p["estimated"]))
print("faults:", {k: v for k, v in st["faults"].items() if v})
print("capture:", st["capture"])
want(st["faults"]["disk_full"] >= 2, "disk_full faults (capture, state)", ">= 2", st["faults"]["disk_full"])
want(st["capture"]["bytes_not_captured"] > 0, "bytes not captured while full", "> 0", st["capture"]["bytes_not_captured"])
want(st["capture"]["writing"], "capture writing at the end", True, st["capture"]["writing"])
want(n_file == len(allp), "passes in passes.txt = passes the daemon reports", len(allp), n_file)
est = [p for p in allp if p["estimated"]]
want(len(est) >= 3, "estimated passes", ">= 3", len(est))
for c in corr:
    want(c["result"] == "verified", "correction %d" % c["id"], "verified", c["result"])
f = st["fused"]
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    want(abs(z) < 3, "fused component %d within 3 sigma" % k, "< 3", "%.2f" % z)
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo PASS
