#!/usr/bin/env bash
# io/fuzz/run.sh SECONDS - build the libFuzzer harnesses with clang-14
# (-fsanitize=fuzzer,address,undefined) and run each for SECONDS seconds
# from the committed seed corpora in io/fuzz/corpus/ (not written to:
# new inputs go to a scratch copy).  Exit 0 when no harness found anything;
# otherwise 1, with the crashing input left in the scratch directory.
# Environment: CC (default clang-14), FUZZ_DIR (scratch, default a mktemp).
set -euo pipefail
secs=${1:?usage: run.sh SECONDS}
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cc=${CC:-clang-14}
work=${FUZZ_DIR:-$(mktemp -d /tmp/selfcal-fuzz.XXXXXX)}
mkdir -p "$work"
flags=(-std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -I"$top/include" -I"$top/io")
io_all=("$top"/io/io_*.c "$top/lib/time.c" "$top/lib/status.c")
libs=(-lserialport -lmodbus $(pkg-config --libs erfa gsl) -lm)

"$cc" "${flags[@]}" -o "$work/fuzz_lexer" "$here/fuzz_lexer.c" \
    "$top/io/io_frames.c" "$top/io/io_crc.c"
"$cc" "${flags[@]}" -o "$work/fuzz_capture" "$here/fuzz_capture.c" "${io_all[@]}" "${libs[@]}"

status=0
for h in lexer capture; do
  mkdir -p "$work/corpus_$h"
  echo "fuzz_$h: ${secs}s"
  if ! "$work/fuzz_$h" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$work/crash_$h-" -print_final_stats=1 \
        "$work/corpus_$h" "$here/corpus/$h" > "$work/fuzz_$h.log" 2>&1; then
    echo "fuzz_$h: FOUND a problem (log: $work/fuzz_$h.log)"
    tail -40 "$work/fuzz_$h.log"
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$work/fuzz_$h.log" || true
  fi
done
[ -n "${FUZZ_DIR:-}" ] || [ "$status" -ne 0 ] || rm -rf "$work"
exit $status
