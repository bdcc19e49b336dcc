#!/usr/bin/env bash
# test.sh - the README's test command: install what is missing, build with
# warnings as errors, run every test.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/scripts/deps.sh"
bash "$top/scripts/build.sh" "$top/build" -DSELFCAL_WERROR=ON
ctest --test-dir "$top/build" --output-on-failure -j"$(nproc)"
