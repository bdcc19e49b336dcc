#!/usr/bin/env bash
# demo.sh - the README's main job on the shipped demo: installs what is
# missing, builds, simulates the demo pass (an 800 km near-polar orbit over
# a radar at 40 N 116 E, 10 Hz, biases 100 m / 5 mrad / -3 mrad, noise
# 5 m / 0.14 mrad / 0.14 mrad: the seed paper's case) and prints its summary.
# Until the estimator lands this stops at the simulated pass.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/scripts/deps.sh"
bash "$top/scripts/build.sh" "$top/build" >/dev/null
out=${1:-$top/build/demo-pass.csv}
"$top/build/tools/selfcal-sim" $(grep -v '^#' "$top/conf/demo-pass.args") -o "$out"
echo "demo: pass written to $out ($(grep -vc '^#' "$out") lines incl. header)"
