#!/usr/bin/env bash
# make-demo.sh - regenerate the shipped demo pass from conf/demo-pass.args
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/scripts/build.sh" "$top/build" >/dev/null
# shellcheck disable=SC2046
"$top/build/tools/selfcal-sim" $(grep -v '^#' "$top/conf/demo-pass.args") \
    -o "$top/data/demo/demo-pass.csv"
