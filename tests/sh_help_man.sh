#!/usr/bin/env bash
# sh_help_man.sh - the command lines and their documentation agree.  For
# every program this build has (no I/O layer: no selfcal-emu,
# selfcal-capture or selfcald; no daemon: no selfcald):
#  - --help and -h exit 0 with a usage on stdout and nothing on stderr;
#    --version exits 0;
#  - a value option given as --opt=value reaches the option (the value's
#    own check or the run answers, not an unknown-option error), and as
#    --opt value the same; an unknown option and a missing value are one
#    line "PROG: ..." and the --help hint, with the program's usage exit
#    status;
#  - every long option --help prints appears in the man page, and every
#    option of the man page's OPTIONS section appears in --help;
#  - the man page has no warnings from groff -ww (when groff is here).
# Run by CTest from tests/ with SELFCAL_SOURCE_DIR and SELFCAL_BINARY_DIR.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
B="$SELFCAL_BINARY_DIR"
S="${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
checks=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# the long options mentioned in a text on stdin (groff's \- and font
# escapes removed first), one per line, sorted
options_of() {
    sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\f(..//g' -e 's/\\&//g' |
        grep -o -- '--[a-z0-9][a-z0-9-]*' | sed 's/-*$//' | sort -u
}

# the OPTIONS section of a man page (to the next .SH)
options_section() {
    sed -n '/^\.SH OPTIONS/,/^\.SH /p' "$1" | sed '$d'
}

# expect_run PROG CODE TEXT ARGS...: exit status CODE, TEXT (literal) on
# stderr, and no unknown-option complaint
expect_run() {
    local exe=$1 code=$2 text=$3 rc
    shift 3
    checks=$((checks + 1))
    "$exe" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    rc=$?
    if [ "$rc" -ne "$code" ]; then
        fail "${exe##*/} $*: exit $rc, want $code; stderr: $(head -3 "$tmp/err")"
    elif ! grep -qF -- "$text" "$tmp/err"; then
        fail "${exe##*/} $*: stderr lacks '$text': $(head -3 "$tmp/err")"
    elif grep -qiE "unknown option|unrecognized option|bad argument" "$tmp/err"; then
        fail "${exe##*/} $*: an unknown-option error: $(head -3 "$tmp/err")"
    fi
}

# expect_usage PROG CODE TEXT ARGS...: a usage error: exit CODE, one line
# "PROG: ...TEXT..." then the --help hint, nothing more
expect_usage() {
    local exe=$1 code=$2 text=$3 p=${1##*/} rc
    shift 3
    checks=$((checks + 1))
    "$exe" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    rc=$?
    if [ "$rc" -ne "$code" ]; then
        fail "$p $*: exit $rc, want $code; stderr: $(head -3 "$tmp/err")"
    elif [ "$(wc -l <"$tmp/err")" -ne 2 ] || ! head -1 "$tmp/err" | grep -qF -- "$p: " ||
         ! head -1 "$tmp/err" | grep -qF -- "$text" ||
         ! sed -n 2p "$tmp/err" | grep -qF -- "$p --help"; then
        fail "$p $*: want '$p: ...$text...' and the --help hint; got: $(cat "$tmp/err")"
    fi
}

# the value options of each program, given both ways (a value its own
# check refuses, or a run that fails after the option was taken), and one
# without its value
value_option_checks() {
    local exe=$1 usage=$2 needs
    case ${exe##*/} in
    selfcal-tdm) needs=(to-tdm x.csv --object) ;;
    selfcal-capture) needs=(list x.cap --arc-gap) ;;
    selfcal-campmc | selfcal-multimc | selfcal-mc) needs=(--seed) ;;
    selfcal-emu) needs=(x.csv --map) ;;
    selfcalctl) needs=(status --socket) ;;
    selfcald) needs=(--config) ;;
    *) needs=(--json) ;;
    esac
    [ "${exe##*/}" = selfcal-sim ] && needs=(--span)
    expect_usage "$exe" "$usage" "${needs[-1]} needs a value" "${needs[@]}"
    case ${exe##*/} in
    selfcal-sim)
        expect_run "$exe" 2 "--rate: expected a number, got 'fast'" --rate=fast
        expect_run "$exe" 2 "--rate: expected a number, got 'fast'" --rate fast
        expect_run "$exe" 2 "--bias: expected R_M,A_MRAD,E_MRAD[,DT_S]" --bias=1,-2
        expect_run "$exe" 1 "data/no-such-file.csv: cannot open" --check=data/no-such-file.csv ;;
    selfcal-replay)
        expect_run "$exe" 2 "--step: expected a value in [0.01, 120] s" --step=1e-6 x.csv
        expect_run "$exe" 2 "--step: expected a value in [0.01, 120] s" --step 1e-6 x.csv
        expect_run "$exe" 2 "--dut1: UT1 - UTC must be within 1 s" --mode=linked \
                   --radar=A=40,116,50 --obs=x.csv@A@s1 --dut1=1e300 ;;
    selfcal-campaign)
        expect_run "$exe" 2 "--link-window: expected 0..1000 revolutions" --link-window=-1 x.csv
        expect_run "$exe" 2 "--link-window: expected 0..1000 revolutions" --link-window -1 x.csv ;;
    selfcal-mc)
        expect_run "$exe" 2 "--runs: expected an integer in [2, " --runs=1
        expect_run "$exe" 2 "--bias: R_M must be within 10 km" --bias 1e300,-1,0 ;;
    selfcal-multimc)
        expect_run "$exe" 2 "--config: unknown value 'nine'" --config=nine
        expect_run "$exe" 2 "--dt-ms: expected |X| <= 100 ms" --dt-ms -200 ;;
    selfcal-campmc)
        expect_run "$exe" 1 "--truth-drag off|exp|hp" --truth-drag=magic
        expect_run "$exe" 1 "--days in (0, 7]" --days=-1 ;;
    selfcal-tdm)
        expect_run "$exe" 2 "--range-units: unknown value 'furlong'" to-tdm x.csv \
                   --range-units=furlong
        expect_run "$exe" 2 "--segment-gap: expected S >= 0" to-tdm --segment-gap -1 x.csv ;;
    selfcal-capture)
        expect_run "$exe" 2 "--pass: expected an integer in [1, " cut --pass=0 x.cap -o y
        expect_run "$exe" 2 "cut: one of -o OUT" cut x.cap --output="$tmp/a" --dir="$tmp/b" ;;
    selfcal-emu)
        expect_run "$exe" 2 "--slave: expected an integer in [1, 247]" --slave=0 x.csv
        expect_run "$exe" 2 "--target: expected an integer in [0, 255]" --target -1 x.csv ;;
    selfcalctl)
        expect_run "$exe" 3 "$tmp/no.sock" --socket="$tmp/no.sock" status
        expect_run "$exe" 3 "$tmp/no.sock" status --socket "$tmp/no.sock" --timeout=1
        expect_run "$exe" 2 "--timeout: not a number of seconds" --timeout=-5 status ;;
    selfcald)
        expect_run "$exe" 1 "$tmp/no.conf" --config="$tmp/no.conf" --check
        expect_run "$exe" 1 "$tmp/no.conf" --check --config "$tmp/no.conf" ;;
    esac
}

n=0
for p in selfcal-replay selfcal-sim selfcal-mc selfcal-multimc selfcal-campmc selfcal-campaign \
         selfcal-tdm selfcal-emu selfcal-capture selfcalctl selfcald; do
    exe="$B/tools/$p"
    man="$S/man/$p.1"
    usage=2
    [ "$p" = selfcald ] && exe="$B/daemon/$p" && man="$S/man/selfcald.8"
    [ "$p" = selfcal-campmc ] && usage=1   # its documented usage status
    [ -x "$exe" ] || { echo "  $p: not in this build"; continue; }
    n=$((n + 1))
    for h in --help -h; do
        checks=$((checks + 1))
        if ! "$exe" $h >"$tmp/help" 2>"$tmp/err"; then
            fail "$p $h: exit $?"
        elif [ -s "$tmp/err" ] || ! grep -qi usage "$tmp/help"; then
            fail "$p $h: no usage on stdout, or something on stderr"
        fi
    done
    checks=$((checks + 1))
    "$exe" --version >/dev/null 2>&1 || fail "$p --version: exit $?"
    expect_usage "$exe" "$usage" "unknown option '--no-such-option'" --no-such-option=1
    expect_usage "$exe" "$usage" "unknown option '-Z'" -Z
    value_option_checks "$exe" "$usage"
    # --help against the man page
    if [ ! -f "$man" ]; then
        fail "$p: no man page $man"
        continue
    fi
    options_of <"$tmp/help" >"$tmp/help.opts"
    options_of <"$man" >"$tmp/man.opts"
    options_section "$man" | options_of >"$tmp/mansec.opts"
    checks=$((checks + 2))
    missing=$(comm -23 "$tmp/help.opts" "$tmp/man.opts" | tr '\n' ' ')
    [ -z "$missing" ] || fail "$p: in --help, not in ${man##*/}: $missing"
    missing=$(comm -23 "$tmp/mansec.opts" "$tmp/help.opts" | tr '\n' ' ')
    [ -z "$missing" ] || fail "$p: in ${man##*/} OPTIONS, not in --help: $missing"
done
[ "$n" -ge 8 ] || fail "only $n programs found"

# the programs' man pages: no groff warnings, no word about how the project
# was built (the configuration pages are sh_conf_man's)
for man in "$S"/man/selfcal-*.1 "$S"/man/selfcalctl.1 "$S"/man/selfcald.8; do
    checks=$((checks + 1))
    if grep -nE "[Ii]ssue [0-9]|being built" "$man" >"$tmp/hist"; then
        fail "${man##*/}: project history in a man page: $(cat "$tmp/hist")"
    fi
    if command -v groff >/dev/null; then
        checks=$((checks + 1))
        w=$(LC_ALL=C.UTF-8 groff -man -ww -Tutf8 "$man" 2>&1 >/dev/null)
        [ -z "$w" ] || fail "${man##*/}: groff: $w"
    fi
done

echo "sh_help_man: $n programs, $checks checks, $fails failure(s)"
[ "$fails" -eq 0 ]
