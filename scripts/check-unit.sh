#!/usr/bin/env bash
# check-unit.sh BUILD_DIR - systemd-analyze verify and the offline security
# score of conf/selfcald.service, with ExecStart pointed at the built
# selfcald and the man pages of man/ on MANPATH (the unit's Documentation=
# lines are checked too).  Fails on any verify message or an exposure
# above 2.0 (measured: 1.5).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
bin=$(find "$build" -maxdepth 2 -name selfcald -type f | head -1)
[ -x "$bin" ] || { echo "check-unit: no selfcald in $build" >&2; exit 1; }
for s in 1 5 8; do mkdir -p "$tmp/man/man$s"; cp "$top"/man/*."$s" "$tmp/man/man$s/" 2>/dev/null || true; done
sed "s|ExecStart=/usr/sbin/selfcald|ExecStart=$bin|" "$top/conf/selfcald.service" > "$tmp/selfcald.service"
out=$(cd "$tmp" && MANPATH="$tmp/man" systemd-analyze verify ./selfcald.service 2>&1) || true
if [ -n "$out" ]; then echo "$out"; echo "check-unit: systemd-analyze verify reported the above" >&2; exit 1; fi
score=$(cd "$tmp" && systemd-analyze security --offline=yes ./selfcald.service 2>&1 |
        sed -n 's/.*Overall exposure level for selfcald.service: \([0-9.]*\).*/\1/p')
echo "selfcald.service: verify clean, exposure $score"
awk -v s="$score" 'BEGIN { exit !(s != "" && s <= 2.0) }' || { echo "check-unit: exposure $score > 2.0" >&2; exit 1; }
