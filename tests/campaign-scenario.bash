# campaign-scenario.bash - sourced (not a test): the simulated 3-satellite
# campaign of sh_selfcald_campaign.sh and bench/daemon/campaign.sh.
# make_campaign DIR SPAN_S: three satellites (800 km 98 deg, 650 km 53 deg,
# 1000 km 74 deg, nodes 60 deg apart) over SPAN_S from 2026-03-01T04:00Z,
# simulated by selfcal-sim (40x40 + Sun + Moon, a standard atmosphere's
# refraction, 5 m / 0.14 mrad at CAMPAIGN_RATE Hz (default 10), R0 12 m, IA 0.18, IE -0.12, CA 0.10,
# NPAE -0.08, TN 0.06, TE -0.05, TF 0.15 mrad, RS 8 ppm), cut into passes
# in the order one radar tracks them (tests/make_campaign_passes.py):
# DIR/passes/pNNN.csv and DIR/passes.txt ("PATH TARGET START SAMPLES").
# Needs B (the build directory); returns non-zero when a step fails.
CAMPAIGN_SCENARIO_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
make_campaign() {
  local d=$1 span=$2 common p1 p2
  common="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --span $span --rate ${CAMPAIGN_RATE:-10} --mask 5
 --min-pass 240 --bias 11.999904,0.18,-0.12 --pointing 0.10,-0.08,0.078102497,-39.805571,0.15
 --range-scale 8,0 --sigma 5,0.14,0.14 --gravity 40x40 --refraction 1013.25,15,60"
  # shellcheck disable=SC2086
  "$B/tools/selfcal-sim" $common --seed 11 --elements 7178137,0.001,98,346.09502,90,287.574175 \
    -o "$d/s1.csv" 2>/dev/null & p1=$!
  # shellcheck disable=SC2086
  "$B/tools/selfcal-sim" $common --seed 12 --elements 7028137,0.0015,53,46.09502,30,100 \
    -o "$d/s2.csv" 2>/dev/null & p2=$!
  wait $p1 || return 1
  wait $p2 || return 1
  # shellcheck disable=SC2086
  "$B/tools/selfcal-sim" $common --seed 13 --elements 7378137,0.002,74,106.09502,200,20 \
    -o "$d/s3.csv" 2>/dev/null || return 1
  mkdir -p "$d/passes"
  python3 -B "$CAMPAIGN_SCENARIO_DIR/make_campaign_passes.py" "$d/passes" 1="$d/s1.csv" \
    2="$d/s2.csv" 3="$d/s3.csv" > "$d/passes.txt"
}
