#!/usr/bin/env bash
# Every program answers --version ("PROG (selfcal) VERSION", the project's
# version from the build, exit 0) and --help (exit 0, a usage on stdout);
# programs this build does not have (no I/O layer, no daemon) are skipped.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
B="$SELFCAL_BINARY_DIR"
want=$(sed -n 's/^#define SELFCAL_VERSION_STRING "\(.*\)"/\1/p' "$B/include/selfcal/version.h")
[ -n "$want" ] || { echo "FAIL: no version in version.h" >&2; exit 1; }
n=0
for p in selfcal-replay selfcal-sim selfcal-mc selfcal-multimc selfcal-campmc selfcal-campaign \
         selfcal-tdm selfcal-emu selfcal-capture selfcalctl selfcald; do
  exe="$B/tools/$p"
  [ "$p" = selfcald ] && exe="$B/daemon/$p"
  [ -x "$exe" ] || { echo "  $p: not in this build"; continue; }
  got=$("$exe" --version) || { echo "FAIL: $p --version: exit $?" >&2; exit 1; }
  [ "$got" = "$p (selfcal) $want" ] || { echo "FAIL: $p --version: '$got'" >&2; exit 1; }
  "$exe" --help > /tmp/sh_version.$$ 2>&1 || { echo "FAIL: $p --help: exit $?" >&2; exit 1; }
  grep -qi "usage" /tmp/sh_version.$$ || { echo "FAIL: $p --help: no usage" >&2; exit 1; }
  rm -f /tmp/sh_version.$$
  n=$((n + 1))
done
# the programs every build with tools has (the emulator, the capture tool and
# the daemon need the I/O layer)
[ "$n" -ge 8 ] || { echo "FAIL: only $n programs found" >&2; exit 1; }
echo "sh_version: OK ($n programs, $want)"
