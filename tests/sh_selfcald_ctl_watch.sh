#!/bin/bash
# sh_selfcald_ctl_watch - selfcalctl's watch mode and UTC times (issue 16).
# selfcald (no units: a replay of nothing, --stay) is started here, waited
# for through its socket, stopped by pid.  Checks:
#  - `selfcalctl --interval 0.5 watch`, interrupted after ~3 s (SIGINT),
#    printed the status at least 3 times, each under a header with the UTC
#    time (ISO-8601), and exited 0;
#  - the same once the daemon is gone: it keeps trying and says "did not
#    answer", still exit 0 on SIGINT;
#  - `--interval 0.1` (below 0.2 s) is a usage error (exit 2);
#  - `selfcalctl status` (text) shows the campaign and EOP lines;
#    `selfcalctl campaign` answers "no update yet" (no passes).
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_ctl_watch
# the interrupted watch runs: a hung one is killed 10 s after its SIGINT
# (never a CI run waiting for it); LeakSanitizer's exit-time check off for
# them (in the sanitizer build its stop-the-world once hung for 25 minutes
# after the SIGINT; every other selfcalctl run here keeps it)
watch_for() {
  local secs=$1; shift
  # shellcheck disable=SC2086
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    timeout -k 10 --preserve-status -s INT "$secs" $CTL "$@"
}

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
CONF
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay /dev/null --stay 2>"$D/log" &
PID=$!
wait_for 's is not None' 10 "the daemon answering"

watch_for 3 --interval 0.5 watch > "$D/watch.txt"; rc=$?
n=$(grep -c '^selfcalctl watch: [0-9]\{4\}-[0-9][0-9]-[0-9][0-9]T[0-9:]\{8\}Z' "$D/watch.txt")
u=$(grep -c '^units: ' "$D/watch.txt")
echo "watch: exit $rc, $n headers, $u status blocks"
[ "$rc" -eq 0 ] || fail "watch exit status $rc"
[ "$n" -ge 3 ] && [ "$u" -ge 3 ] || fail "watch printed $n headers / $u status blocks (want >= 3)"

# shellcheck disable=SC2086
$CTL status > "$D/status.txt" || fail "status"
grep -q '^eop: none configured' "$D/status.txt" || fail "no eop line in the text status"
# shellcheck disable=SC2086
$CTL campaign > "$D/campaign.txt" || fail "campaign"
grep -q 'no update yet' "$D/campaign.txt" || fail "campaign: $(cat "$D/campaign.txt")"

# shellcheck disable=SC2086
$CTL --interval 0.1 watch > /dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] || fail "--interval 0.1: exit $rc, want 2"

stop_pid $PID selfcald; PID=
watch_for 2 --interval 0.5 --timeout 0.3 watch > "$D/watch2.txt"; rc=$?
[ "$rc" -eq 0 ] || fail "watch without a daemon: exit $rc"
grep -q 'did not answer' "$D/watch2.txt" || fail "watch without a daemon did not say so"
echo PASS
