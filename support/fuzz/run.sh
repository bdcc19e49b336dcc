#!/bin/bash
# support/fuzz/run.sh [SECONDS] - build the CCSDS TDM reader's libFuzzer
# harness (clang-14, -fsanitize=fuzzer,address,undefined) and run it for
# SECONDS (default 60) on 2 workers' worth of one process.  Exit status 0:
# no finding; non-zero: a crash, leak or sanitizer report (the reproducer
# is left in $WORK/crash-* and its path printed).
# Seed corpus: support/fuzz/corpus/ (small valid and broken TDMs) plus the
# test fixture.  Work files go to $WORK (default: a fresh temporary dir).
set -euo pipefail
SECS=${1:-60}
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
WORK=${WORK:-$(mktemp -d /tmp/fuzz-tdm.XXXXXX)}
CC=${CC:-clang-14}
mkdir -p "$WORK/corpus"
cp "$HERE"/corpus/* "$SRC/tests/data/tdm/radar-pass.tdm" "$WORK/corpus/"
$CC -g -O1 -std=c99 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$SRC/include" -I"$SRC/support" \
    "$HERE/fuzz_tdm.c" "$SRC/support/tdm.c" "$SRC/support/obsfile.c" \
    "$SRC/lib/time.c" "$SRC/lib/frames.c" "$SRC/lib/status.c" \
    -lerfa -lgsl -lgslcblas -lm -o "$WORK/fuzz_tdm"
echo "fuzz_tdm: running $SECS s, work dir $WORK"
cd "$WORK"
# -max_len: a TDM line is at most 254 characters; 4 kB holds a dozen segments
"$WORK/fuzz_tdm" -max_total_time="$SECS" -max_len=4096 -timeout=10 -rss_limit_mb=1024 \
    -print_final_stats=1 -dict="$HERE/tdm.dict" "$WORK/corpus" 2>&1 | tail -25
status=${PIPESTATUS[0]}
if [ "$status" -ne 0 ]; then
    echo "fuzz_tdm: FINDING (exit $status); reproducers:" "$WORK"/crash-* "$WORK"/leak-* "$WORK"/timeout-* 2>/dev/null
    exit "$status"
fi
echo "fuzz_tdm: no finding in $SECS s"
