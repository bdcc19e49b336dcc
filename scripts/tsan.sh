#!/usr/bin/env bash
# tsan.sh [BUILD_DIR] - the library on two threads under ThreadSanitizer:
# configures BUILD_DIR (default build-tsan) with -DSELFCAL_TSAN=ON and the
# tools, daemon and io/ off, builds only test_threads (and what it links)
# and runs it with halt_on_error=1: any data race fails the run.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$top/build-tsan}
cmake -S "$top" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSELFCAL_TSAN=ON \
    -DSELFCAL_WERROR=ON -DSELFCAL_BUILD_TOOLS=OFF -DSELFCAL_BUILD_DAEMON=OFF \
    -DSELFCAL_BUILD_IO=OFF >/dev/null
cmake --build "$dir" -j"$(nproc)" --target test_threads
cd "$top/tests"
# setarch -R: TSan's shadow memory wants the fixed layout that address
# randomisation with large mmap_rnd_bits can break on newer kernels
run=("$dir/tests/test_threads")
if command -v setarch >/dev/null && setarch "$(uname -m)" -R true 2>/dev/null; then
    run=(setarch "$(uname -m)" -R "${run[@]}")
fi
TSAN_OPTIONS="halt_on_error=1 ${TSAN_OPTIONS:-}" "${run[@]}"
