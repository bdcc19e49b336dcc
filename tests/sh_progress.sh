#!/usr/bin/env bash
# sh_progress.sh - the Monte Carlo tools' progress line: on a terminal
# (stderr a pty) "run N/M, T s[, ~R s left]" rewritten in place with \r,
# ending at "run M/M"; with --quiet none; with stderr not a terminal (a
# file, as every other test captures it) none, and stdout the same in all
# three.  selfcal-mc, selfcal-multimc (runs) and selfcal-campaign (the
# passes of its files); skipped (77) without python3.
# Run by CTest from tests/ with SELFCAL_BINARY_DIR set.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
B="$SELFCAL_BINARY_DIR"
command -v python3 >/dev/null || { echo "sh_progress: no python3: skipped"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# on_pty OUT ERR CMD...: CMD with stderr on a pty (stdin /dev/null, stdout
# to OUT), what it wrote to the pty into ERR; exit status CMD's
on_pty() {
    python3 - "$@" <<'EOF'
import os, pty, subprocess, sys
out, err, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
master, slave = pty.openpty()
with open(out, "wb") as fo:
    p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=fo, stderr=slave)
os.close(slave)
got = b""
while True:   # read as it comes (a full pty would stall the child) until EOF
    try:
        b = os.read(master, 4096)
    except OSError:   # EIO: the child closed its end
        break
    if not b:
        break
    got += b
open(err, "wb").write(got)
sys.exit(p.wait())
EOF
}

# check NAME WHAT M CMD...: the three runs of CMD (M WHATs: run, pass)
check() {
    local name=$1 what=$2 m=$3
    shift 3
    on_pty "$tmp/tty.out" "$tmp/tty.err" "$@" || fail "$name on a pty: exit $?"
    tr '\r' '\n' <"$tmp/tty.err" >"$tmp/tty.lines"
    grep -qE "$what $m/$m, [0-9]+ s" "$tmp/tty.lines" ||
        fail "$name on a pty: no '$what $m/$m, T s' line: $(head -c 300 "$tmp/tty.err" | od -c | head -5)"
    grep -q $'\r' "$tmp/tty.err" || fail "$name on a pty: the line is not rewritten with \\r"
    on_pty "$tmp/quiet.out" "$tmp/quiet.err" "$@" --quiet || fail "$name --quiet: exit $?"
    grep -q "$what [0-9]*/$m" "$tmp/quiet.err" && fail "$name --quiet: a progress line on the pty"
    "$@" >"$tmp/file.out" 2>"$tmp/file.err" </dev/null || fail "$name: exit $?"
    grep -q "$what [0-9]*/$m" "$tmp/file.err" && fail "$name: a progress line in a captured stderr"
    grep -q $'\r' "$tmp/file.err" && fail "$name: a \\r in a captured stderr"
    # the results do not depend on where stderr goes (the timings aside)
    for f in tty quiet; do
        sed -E 's/[0-9.]+ s per solve//' "$tmp/$f.out" >"$tmp/$f.cmp"
    done
    sed -E 's/[0-9.]+ s per solve//' "$tmp/file.out" >"$tmp/file.cmp"
    cmp -s "$tmp/tty.cmp" "$tmp/file.cmp" || fail "$name: stdout differs with stderr on a pty"
    # (selfcal-campaign's --quiet also drops its summary from stdout)
    [ "$what" = pass ] || cmp -s "$tmp/quiet.cmp" "$tmp/file.cmp" ||
        fail "$name: stdout differs with --quiet"
    echo "  $name: ok ($(grep -c . "$tmp/tty.lines") progress lines on the pty)"
}

check selfcal-mc run 12 "$B/tools/selfcal-mc" --runs 12 --rate 1
check selfcal-multimc run 4 "$B/tools/selfcal-multimc" --config single --runs 4 --rate 1
# a campaign over files: the passes' solves counted (the demo pass as two
# satellites' passes: two clusters, the zero values only)
demo="$(cd "$(dirname "$0")/.." && pwd)/data/demo/demo-pass.csv"
check selfcal-campaign pass 2 "$B/tools/selfcal-campaign" --radar A=40,116,50 --terms R0,IA,IE \
    "$demo@A@S1" "$demo@A@S2"
# the per-run CSV still holds every run when the progress line counts them
on_pty "$tmp/o" "$tmp/e" "$B/tools/selfcal-mc" --runs 12 --rate 1 --csv "$tmp/runs.csv" ||
    fail "selfcal-mc --csv on a pty: exit $?"
[ "$(wc -l <"$tmp/runs.csv")" -eq 13 ] || fail "selfcal-mc --csv on a pty: $(wc -l <"$tmp/runs.csv") lines, want 13"

echo "sh_progress: $fails failure(s)"
[ "$fails" -eq 0 ]
