#!/usr/bin/env bash
# scripts/fuzz-all.sh SECONDS - every libFuzzer harness of the tree, each
# for SECONDS, two at a time (the CI machine has 2 cores): io/ (lexer,
# capture, mbmap, mbreply), support/ (tdm, obsfile, leapfile, prepconf),
# daemon/ (conf, state, fuse, ctl).  Each folder's script builds its
# harnesses first (io/fuzz/run-all.sh, support/fuzz/run-all.sh,
# daemon/fuzz/run.sh --build); then one line per harness as it ends:
# "fuzz_NAME: N executions in S s, no finding" or "fuzz_NAME: FINDING
# (...) reproducer: PATH".  Wall time about (harnesses / 2) x SECONDS
# plus the builds (~2-3 minutes).  Exit 0 when no harness found
# anything, 1 on a finding, 2 when a build failed.  The work directory
# (FUZZ_DIR, default a mktemp) is kept when something was found.
set -euo pipefail
secs=${1:?usage: fuzz-all.sh SECONDS}
top=$(cd "$(dirname "$0")/.." && pwd)
work=${FUZZ_DIR:-$(mktemp -d /tmp/selfcal-fuzz-all.XXXXXX)}
mkdir -p "$work"
scripts=("$top/io/fuzz/run-all.sh" "$top/support/fuzz/run-all.sh" "$top/daemon/fuzz/run.sh")
jobs=()
t0=$(date +%s)
for s in "${scripts[@]}"; do
    d="$work/$(basename "$(dirname "$(dirname "$s")")")"
    echo "== building $(realpath --relative-to="$top" "$s") into $d"
    if ! bash "$s" --build "$d" > "$d.build.log" 2>&1; then
        echo "build failed: $s (log $d.build.log)"
        tail -20 "$d.build.log" || true
        exit 2
    fi
    for n in $(bash "$s" --list); do
        jobs+=("$s|$d|$n")
    done
done
echo "== ${#jobs[@]} harnesses, ${secs} s each, 2 at a time (built in $(( $(date +%s) - t0 )) s)"

status=0
run_job() {
    local s=${1%%|*} rest=${1#*|}
    local d=${rest%%|*} n=${rest#*|}
    bash "$s" --run "$d" "$n" "$secs" > "$d/summary_$n.txt" 2>&1
}
pids=()
names=()
finish() { # wait for the first of the running jobs; print its summary
    local k p st
    while :; do
        for k in "${!pids[@]}"; do
            p=${pids[$k]}
            if ! kill -0 "$p" 2>/dev/null; then
                st=0
                wait "$p" || st=$?
                cat "${names[$k]}"
                [ "$st" -eq 0 ] || status=1
                unset 'pids[k]' 'names[k]'
                return
            fi
        done
        sleep 1
    done
}
for j in "${jobs[@]}"; do
    if [ "${#pids[@]}" -ge 2 ]; then
        finish
    fi
    rest=${j#*|}
    run_job "$j" &
    pids+=($!)
    names+=("${rest%%|*}/summary_${rest#*|}.txt")
done
while [ "${#pids[@]}" -gt 0 ]; do
    finish
done
echo "== fuzz-all: ${#jobs[@]} harnesses in $(( $(date +%s) - t0 )) s: $([ $status -eq 0 ] && echo 'no finding' || echo "FINDINGS (work dir $work)")"
[ -n "${FUZZ_DIR:-}" ] || [ "$status" -ne 0 ] || rm -rf "$work"
exit $status
