#!/usr/bin/env bash
# sh_tools_badinput.sh - selfcal-sim's command line, and the observation
# CSV reader through `selfcal-sim --check`, on bad input; the other tools'
# exit codes for bad option values, and what their -o does on an error.
#
#  - --help exits 0 and documents every option;
#  - each bad option exits 2 with a message naming the option;
#  - run-time errors (missing files, a pass that does not exist) exit 1;
#  - every fixture in data/bad/ exits 1 with "FILE:LINE: what" on stderr,
#    the line and the text given by the fixture's own "# expect:" line;
#  - a good simulated file passes --check (so the failures above are not
#    a reader that refuses everything);
#  - issue 14: bad option values of selfcal-replay / selfcal-mc exit 2, not
#    6; selfcal-tdm refuses an absurd range (it crashed); an output that
#    cannot be written leaves the target as it was: a device node is not
#    removed, a regular file not truncated or removed, a FIFO stays a FIFO,
#    and no temporary file is left behind.
# Run by CTest from tests/ with SELFCAL_BINARY_DIR set.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
sim="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
tdm="$SELFCAL_BINARY_DIR/tools/selfcal-tdm"
replay="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
mc="$SELFCAL_BINARY_DIR/tools/selfcal-mc"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
checks=0

fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_of PROGRAM CODE TEXT ARGS...: exit status CODE and TEXT (literal)
# on stderr (an empty TEXT: stderr not looked at)
expect_of() {
    local prog=$1 code=$2 text=$3 rc
    shift 3
    checks=$((checks + 1))
    "$prog" "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ "$rc" -ne "$code" ]; then
        fail "${prog##*/} $*: exit $rc, want $code; stderr: $(cat "$tmp/err")"
    elif [ -n "$text" ] && ! grep -qF -- "$text" "$tmp/err"; then
        fail "${prog##*/} $*: stderr lacks '$text': $(cat "$tmp/err")"
    fi
}
expect() { expect_of "$sim" "$@"; }

[ -x "$sim" ] || { echo "FAIL: $sim not built"; exit 1; }

# ---- --help ---------------------------------------------------------------
for h in --help -h; do
    checks=$((checks + 1))
    "$sim" $h >"$tmp/help" 2>"$tmp/err" || fail "$h exits $?"
    [ -s "$tmp/err" ] && fail "$h writes to stderr"
done
for opt in --station --elements --state --orbit-frame --epoch --span --rate --mask \
           --min-pass --bias --sigma --seed --gravity two-body j2 zonal6 20x20 40x40 \
           --sun-moon --no-sun-moon --no-light-time --tag receive transmit bounce \
           --frame-model --polar-motion --dut1 --pass --leap-seconds -o --check --help; do
    checks=$((checks + 1))
    grep -qF -- "$opt" "$tmp/help" || fail "--help does not document $opt"
done

# ---- bad options: exit 2 ----------------------------------------------------
ST=(--station 40,116,50)
EP=(--epoch 2026-03-01T04:00:00Z)
EL=(--elements 7178137,0.001,98,346.09502,90,287.574175)
RUN=("${ST[@]}" "${EP[@]}" "${EL[@]}" --span 900 --rate 1 --gravity j2 --no-sun-moon)
expect 2 "unknown option '--bogus'" --bogus
expect 2 "unexpected argument 'stray'" "${RUN[@]}" stray
expect 2 "--span needs a value" "${ST[@]}" --span
expect 2 "--no-sun-moon takes no value" --no-sun-moon=1
expect 2 "--station: expected LAT_DEG,LON_DEG,H_M" --station 40,116 "${EP[@]}" "${EL[@]}"
expect 2 "--station: expected LAT_DEG,LON_DEG,H_M, got '40,116,5O'" --station 40,116,5O
expect 2 "--station: latitude must be in [-90, 90]" --station 91,116,50 "${EP[@]}" "${EL[@]}"
expect 2 "--rate: expected a number, got 'fast'" "${RUN[@]}" --rate fast
expect 2 "--rate: must be in (0, 1000] Hz" "${RUN[@]}" --rate 0
expect 2 "--rate: expected a number" "${RUN[@]}" --rate=1e999
expect 2 "--rate: expected a number, got '0x10'" "${RUN[@]}" --rate 0x10
expect 2 "--span: must be in (0, 30 days]" "${RUN[@]}" --span -5
expect 2 "--mask: must be in [-90, 90)" "${RUN[@]}" --mask 95
expect 2 "--gravity: unknown value 'egm96'" "${RUN[@]}" --gravity egm96
expect 2 "--tag: unknown value 'later'" "${RUN[@]}" --tag later
expect 2 "--orbit-frame: unknown value 'j2000'" "${RUN[@]}" --orbit-frame j2000
expect 2 "--frame-model: unknown value" "${RUN[@]}" --frame-model iau1980
expect 2 "--bias: expected R_M,A_MRAD,E_MRAD[,DT_S]" "${RUN[@]}" --bias 1,2
expect 2 "--bias: too many values" "${RUN[@]}" --bias 1,2,3,4,5
expect 2 "--sigma: sigmas must be >= 0" "${RUN[@]}" --sigma 5,-0.1,0.1
expect 2 "--seed: expected a non-negative integer, got '-3'" "${RUN[@]}" --seed -3
expect 2 "--seed: expected a non-negative integer, got '1.5'" "${RUN[@]}" --seed 1.5
expect 2 "--pass: expected a pass number >= 1" "${RUN[@]}" --pass 0
expect 2 "--polar-motion: expected XP_ARCSEC,YP_ARCSEC" "${RUN[@]}" --polar-motion 0.1
expect 2 "--dut1: UT1 - UTC must be within 1 s" "${RUN[@]}" --dut1 1.5
expect 2 "--elements: eccentricity E must be in [0, 1)" "${ST[@]}" "${EP[@]}" \
       --elements 7178137,1.2,98,0,0,0
expect 2 "--elements: expected A_M,E,I_DEG,RAAN_DEG,ARGP_DEG,M_DEG" "${ST[@]}" "${EP[@]}" \
       --elements 7178137,0.001,98
expect 2 "--state: the position is inside the Earth" "${ST[@]}" "${EP[@]}" \
       --state 1000,0,0,0,7000,0
expect 2 "the orbit is already given" "${ST[@]}" "${EP[@]}" "${EL[@]}" --state 7e6,0,0,0,7e3,0
expect 2 "no station" "${EP[@]}" "${EL[@]}"
expect 2 "no orbit" "${ST[@]}" "${EP[@]}"
expect 2 "no epoch" "${ST[@]}" "${EL[@]}"
expect 2 "--epoch: '2026-02-30T00:00:00Z' is not an ISO-8601 UTC time" "${ST[@]}" "${EL[@]}" \
       --epoch 2026-02-30T00:00:00Z
expect 2 "--check takes no simulation options" --check data/bad/nan.csv "${ST[@]}"

# ---- run-time errors: exit 1 ---------------------------------------------------
expect 1 "data/no-such-leap-file" "${RUN[@]}" --leap-seconds data/no-such-leap-file
expect 1 "data/no-such-file.csv: cannot open" --check data/no-such-file.csv
expect 1 "--pass 5: only 1 pass(es) found" "${RUN[@]}" --pass 5 -o "$tmp/p5.csv"
checks=$((checks + 1))
[ -e "$tmp/p5.csv" ] && fail "a failed run left $tmp/p5.csv behind"
expect 1 "no pass above the 89 deg mask" "${RUN[@]}" --mask 89 -o "$tmp/none.csv"

# ---- malformed observation files: exit 1, FILE:LINE: what ------------------------
n_fix=0
for f in data/bad/*.csv; do
    n_fix=$((n_fix + 1))
    spec=$(sed -n 's/^# expect: //p' "$f")
    line=${spec#line=}
    line=${line%% *}
    text=${spec#* error=}
    if [ -z "$spec" ] || [ -z "$line" ] || [ -z "$text" ]; then
        fail "$f has no '# expect: line=N error=TEXT' line"
        continue
    fi
    expect 1 "$f:$line: " --check "$f"
    grep -F -- "$f:$line: " "$tmp/err" | grep -qF -- "$text" ||
        fail "$f: the message for line $line lacks '$text': $(cat "$tmp/err")"
    [ -s "$tmp/out" ] && fail "$f: --check printed a summary for a bad file"
done
[ "$n_fix" -ge 10 ] || fail "only $n_fix fixtures in data/bad/"

# ---- a good file passes ---------------------------------------------------------------
checks=$((checks + 1))
if "$sim" "${RUN[@]}" --bias 100,5,-3 -o "$tmp/good.csv" 2>"$tmp/err"; then
    grep -qF "pass 1 of 1" "$tmp/err" || fail "no pass summary on stderr: $(cat "$tmp/err")"
    grep -qF "# station: lat_deg=40 lon_deg=116 h_m=50" "$tmp/good.csv" ||
        fail "the station is not recorded in the file"
    "$sim" --check "$tmp/good.csv" >"$tmp/out" 2>"$tmp/err" ||
        fail "--check of a simulated file: $(cat "$tmp/err")"
    grep -qF "valid: " "$tmp/out" || fail "--check printed no summary"
else
    fail "the good run failed: $(cat "$tmp/err")"
fi

# ---- issue 14: option values are usage errors (2), bad data data errors (1) ----
expect 2 "--epoch: year 9999 outside the supported 1972..2100" "${ST[@]}" "${EL[@]}" \
       --epoch 9999-03-01T04:00:00Z
good=$tmp/good.csv
expect_of "$replay" 2 "--dut1: UT1 - UTC must be within 1 s" --dut1 1e300 "$good"
expect_of "$replay" 2 "--polar-motion: pole coordinates must be within 10 arcsec" \
          --polar-motion 1e300,0 "$good"
expect_of "$replay" 2 "--step: expected a value in [0.01, 120] s" --step 1e-6 "$good"
# the multi-arc mode bounds them the same (it took 1e300 and exited 6)
expect_of "$replay" 2 "--dut1: UT1 - UTC must be within 1 s" --mode linked \
          --radar A=40,116,50 --obs "$good@A@s1" --dut1 1e300
expect_of "$replay" 2 "--polar-motion: pole coordinates must be within 10 arcsec" \
          --mode indep --radar A=40,116,50 --obs "$good@A@s1" --polar-motion 0,1e300
# --json to a device: written in place, never replaced or removed; to a
# directory that does not exist: refused, nothing left behind
expect_of "$replay" 1 "/dev/full" --json /dev/full "$good"
[ -c /dev/full ] || fail "/dev/full is gone"
expect_of "$replay" 1 "cannot open for writing" --json "$tmp/no/such/r.json" "$good"
expect_of "$replay" 2 "--step: expected a value in [0.01, 120] s" --step 1e-300 "$good"
expect_of "$replay" 1 "data/bad/year-9999.csv:6: " data/bad/year-9999.csv
expect_of "$mc" 2 "--bias: R_M must be within 10 km" --bias 1e300,0,0
expect_of "$tdm" 1 "data/bad/range-huge.csv:6: range_m 1e+41 above 1e+09 m" \
          to-tdm data/bad/range-huge.csv -o "$tmp/huge.tdm"
checks=$((checks + 1))
[ -e "$tmp/huge.tdm" ] && fail "a refused to-tdm left $tmp/huge.tdm behind"

# ---- issue 14: -o never removes or damages what the tool did not create ------
# no_temps DIR: nothing but what the test made is left in DIR
no_temps() {
    checks=$((checks + 1))
    local left
    left=$(find "$1" -name '*.??????' -newer "$good" | head -3)
    [ -z "$left" ] || fail "temporary files left behind: $left"
}
out=$tmp/out-dir
mkdir -p "$out"
# a device node that fails every write: a private copy of /dev/full when we
# may make one (root), else /dev/full itself (which we could not remove)
dev=$out/full
mknod "$dev" c 1 7 2>/dev/null || dev=/dev/full
expect 1 "write error" "${RUN[@]}" -o "$dev"
expect_of "$tdm" 1 "write error" to-tdm "$good" -o "$dev"
checks=$((checks + 1))
[ -c "$dev" ] || fail "$dev is no longer a character device after a write error"
# a regular file: a refused write leaves it byte for byte, mode and all
printf 'precious\n' >"$out/keep.csv"
chmod 640 "$out/keep.csv"
cp -p "$out/keep.csv" "$out/keep.orig"
expect 1 "outside [-90, 90]" "${RUN[@]}" --bias 0,0,600 -o "$out/keep.csv"
{ sed -n '1,/^utc,/p' "$good" | sed '$d'
  printf '# long: %0300d\n' 0
  sed -n '/^utc,/,$p' "$good"; } >"$tmp/longmeta.csv"
expect_of "$tdm" 1 "does not fit a COMMENT line" to-tdm "$tmp/longmeta.csv" -o "$out/keep.csv"
checks=$((checks + 1))
cmp -s "$out/keep.csv" "$out/keep.orig" || fail "a failed write changed $out/keep.csv"
checks=$((checks + 1))
[ "$(stat -c %a "$out/keep.csv")" = 640 ] || fail "a failed write changed the mode of keep.csv"
# ... and a successful one replaces it whole, keeping its mode
expect_of "$tdm" 0 "" to-tdm "$good" -o "$out/keep.csv"
checks=$((checks + 1))
head -1 "$out/keep.csv" | grep -qF "CCSDS_TDM_VERS = 2.0" || fail "to-tdm did not replace keep.csv"
[ "$(stat -c %a "$out/keep.csv")" = 640 ] || fail "to-tdm changed the mode of keep.csv"
# a FIFO is written through, not renamed over
mkfifo "$out/fifo"
timeout 60 cat "$out/fifo" >"$tmp/fifo.out" &
reader=$!
expect_of "$tdm" 0 "" to-tdm "$good" -o "$out/fifo"
wait "$reader"
checks=$((checks + 1))
[ -p "$out/fifo" ] || fail "the FIFO was replaced"
grep -qF "CCSDS_TDM_VERS = 2.0" "$tmp/fifo.out" || fail "nothing came through the FIFO"
no_temps "$out"

echo "sh_tools_badinput: $checks checks, $n_fix fixtures, $fails failure(s)"
[ "$fails" -eq 0 ]
