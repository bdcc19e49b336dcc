#!/usr/bin/env bash
# sh_netd_cli.sh - selfcal-netd's command line and its man page agree, as
# sh_help_man.sh checks the other programs: --help and -h exit 0 with the
# usage on stdout and nothing on stderr, --version exits 0; an unknown
# option, a missing value and an operand without --publish are one line
# "selfcal-netd: ..." and the --help hint, exit 2; a value given as
# --opt=value and as --opt value reaches the option's own check; every
# long option of --help is in man/selfcal-netd.1 and every option of its
# OPTIONS section in --help.  (groff -ww: sh_help_man's loop over man/.)
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
S="${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}"
N="$SELFCAL_BINARY_DIR/tools/selfcal-netd"
M="$S/man/selfcal-netd.1"
[ -x "$N" ] || { echo "no selfcal-netd in this build"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
options_of() {
    sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\f(..//g' -e 's/\\&//g' |
        grep -o -- '--[a-z0-9][a-z0-9-]*' | sed 's/-*$//' | sort -u
}
for h in --help -h; do
    "$N" $h >"$tmp/help" 2>"$tmp/err" || fail "$h: exit $?"
    [ -s "$tmp/err" ] && fail "$h: stderr: $(cat "$tmp/err")"
    grep -qi usage "$tmp/help" || fail "$h: no usage"
done
"$N" --version >/dev/null 2>&1 || fail "--version: exit $?"
# usage errors: exit 2, one line naming the problem, the --help hint
usage() {
    local text=$1 rc
    shift
    "$N" "$@" >/dev/null 2>"$tmp/err" </dev/null
    rc=$?
    if [ "$rc" -ne 2 ] || [ "$(wc -l <"$tmp/err")" -ne 2 ] ||
       ! head -1 "$tmp/err" | grep -qF -- "selfcal-netd: " || ! grep -qF -- "$text" "$tmp/err" ||
       ! sed -n 2p "$tmp/err" | grep -qF -- "selfcal-netd --help"; then
        fail "$*: exit $rc, want 2 and '$text' with the hint; got: $(cat "$tmp/err")"
    fi
}
usage "unknown option '--no-such-option'" --no-such-option=1
usage "unknown option '-Z'" -Z
usage "--json needs a value" --json
usage "unexpected operand 'x.csv'" x.csv
usage "--port: expected an integer in [1, 65535]" --port=0
usage "--port: expected an integer in [1, 65535]" --port 70000
usage "--settle: expected 0..3600 s" --settle=-1
usage "--terms: unknown term 'XX'" --terms R0,XX
usage "--client-id: expected 1-63 characters" --client-id 'a/b'
usage "--publish: no observation FILE" --publish --radar A=40,116,50
usage "--no-broker needs --store DIR" --publish --no-broker --radar A=40,116,50 x.csv
usage "--cert and --key go together" --cert c.pem
usage "--group: expected an integer in [1, 4]" --group 5
# the man page and --help
options_of <"$tmp/help" >"$tmp/help.opts"
options_of <"$M" >"$tmp/man.opts"
sed -n '/^\.SH OPTIONS/,/^\.SH /p' "$M" | sed '$d' | options_of >"$tmp/mansec.opts"
missing=$(comm -23 "$tmp/help.opts" "$tmp/man.opts" | tr '\n' ' ')
[ -z "$missing" ] || fail "in --help, not in selfcal-netd.1: $missing"
missing=$(comm -23 "$tmp/mansec.opts" "$tmp/help.opts" | tr '\n' ' ')
[ -z "$missing" ] || fail "in selfcal-netd.1 OPTIONS, not in --help: $missing"
grep -nE "[Ii]ssue [0-9]|being built" "$M" && fail "project history in the man page"
if command -v groff >/dev/null; then
    w=$(LC_ALL=C.UTF-8 groff -man -ww -Tutf8 "$M" 2>&1 >/dev/null)
    [ -z "$w" ] || fail "groff: $w"
fi
echo "sh_netd_cli: $(wc -l <"$tmp/help.opts") options, $fails failure(s)"
[ "$fails" -eq 0 ]
