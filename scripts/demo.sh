#!/usr/bin/env bash
# demo.sh - the README's main job on the shipped demo: installs what is
# missing, builds, and calibrates the radar from the shipped demo pass
# data/demo/demo-pass.csv (the seed paper's Table 1 case 1 biases
# R0 210 m, A0 11 mrad, E0 -21 mrad, with the seed's noise 5 m, 0.14 mrad,
# 0.14 mrad; an 800 km near-polar LEO, the 70-degree pass over 40 N 116 E,
# 10 Hz).  Prints the recovered biases with their sigmas and writes the
# JSON report to build/demo-report.json.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/scripts/deps.sh"
bash "$top/scripts/build.sh" "$top/build" >/dev/null
"$top/build/tools/selfcal-replay" --json "$top/build/demo-report.json" \
    "$top/data/demo/demo-pass.csv"
echo "demo: truth R0 +210 m, A0 +11 mrad, E0 -21 mrad; report in build/demo-report.json"
