#!/usr/bin/env bash
# check-unit.sh BUILD_DIR - systemd-analyze verify and the offline security
# score of the selfcald unit as configured in BUILD_DIR
# (conf/selfcald.service.in -> BUILD_DIR/conf/selfcald.service, paths from
# the install prefix), with ExecStart pointed at the built selfcald and the
# man pages of man/ on MANPATH (the unit's Documentation= lines are checked
# too).  Fails on an unsubstituted @VAR@, any verify message or an exposure
# above 2.0 (measured: 1.5).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
bin=$(find "$build" -maxdepth 2 -name selfcald -type f | head -1)
[ -x "$bin" ] || { echo "check-unit: no selfcald in $build" >&2; exit 1; }
unit=$build/conf/selfcald.service
[ -f "$unit" ] || { echo "check-unit: no $unit (configure $build again)" >&2; exit 1; }
if grep -n '@[A-Za-z_]*@' "$unit"; then
  echo "check-unit: $unit has unsubstituted variables" >&2; exit 1
fi
grep -q '^ExecStart=/[^ ]*/selfcald --config /[^ ]*/selfcal/selfcald.conf$' "$unit" ||
  { echo "check-unit: unexpected ExecStart= in $unit" >&2; exit 1; }
for s in 1 5 8; do mkdir -p "$tmp/man/man$s"; cp "$top"/man/*."$s" "$tmp/man/man$s/" 2>/dev/null || true; done
sed "s|^ExecStart=[^ ]*/selfcald |ExecStart=$bin |" "$unit" > "$tmp/selfcald.service"
out=$(cd "$tmp" && MANPATH="$tmp/man" systemd-analyze verify ./selfcald.service 2>&1) || true
if [ -n "$out" ]; then echo "$out"; echo "check-unit: systemd-analyze verify reported the above" >&2; exit 1; fi
score=$(cd "$tmp" && systemd-analyze security --offline=yes ./selfcald.service 2>&1 |
        sed -n 's/.*Overall exposure level for selfcald.service: \([0-9.]*\).*/\1/p')
echo "selfcald.service: verify clean, exposure $score ($(sed -n 's/^ExecStart=//p' "$unit"))"
awk -v s="$score" 'BEGIN { exit !(s != "" && s <= 2.0) }' || { echo "check-unit: exposure $score > 2.0" >&2; exit 1; }
