#!/usr/bin/env bash
# The layering rule (scripts/check-layers.py) holds on the source tree, and
# the check fails, naming file, line and layers, on a copy of the tree with
# one deliberately wrong include per kind: io including support, the tools
# including the daemon, support including a private lib header, a missing
# public header, a header name made ambiguous, and the umbrella header missing one.
set -euo pipefail
: "${SELFCAL_SOURCE_DIR:?}"
chk="$SELFCAL_SOURCE_DIR/scripts/check-layers.py"
python3 "$chk" "$SELFCAL_SOURCE_DIR"

tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
(cd "$SELFCAL_SOURCE_DIR" && tar -cf - lib include io support daemon tools tests bench) |
  tar -xf - -C "$tmp"
python3 "$chk" "$tmp" >/dev/null || { echo "FAIL: the unchanged copy fails"; exit 1; }
sed -i '1i #include "obsfile.h"' "$tmp/io/io_crc.c"
sed -i '1i #include "scd_log.h"' "$tmp/tools/selfcal-mc.c"
sed -i '1i #include "util.h"' "$tmp/support/jsonw.c"
sed -i '1i #include <selfcal/nothere.h>' "$tmp/lib/time.c"
cp "$tmp/support/jsonw.h" "$tmp/io/jsonw.h"
sed -i '/#include "selfcal\/npoint.h"/d' "$tmp/include/selfcal/selfcal.h"
set +e
out=$(python3 "$chk" "$tmp"); rc=$?
set -e
echo "$out"
[ "$rc" -eq 1 ] || { echo "FAIL: check exit $rc on the broken copy, want 1"; exit 1; }
for want in 'io/io_crc.c:1: layer io includes "obsfile.h" of layer support' \
            'tools/selfcal-mc.c:1: layer tools includes "scd_log.h" of layer daemon' \
            'support/jsonw.c:1: layer support includes "util.h" of layer lib-private' \
            'lib/time.c:1: <selfcal/nothere.h> is no public header' \
            'jsonw.h: header name in 2 folders (io, support): ambiguous' \
            'include/selfcal/selfcal.h: does not include "selfcal/npoint.h"'; do
  grep -qF "$want" <<<"$out" || { echo "FAIL: not reported: $want"; exit 1; }
done
echo "sh_layers: rule holds on the tree; 6 of 6 planted violations reported"
