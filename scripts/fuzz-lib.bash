# fuzz-lib.bash - sourced by the per-folder fuzz scripts (io/fuzz/run-all.sh,
# support/fuzz/run-all.sh, daemon/fuzz/run.sh), not run itself: one
# harness's run with its summary line, and the scripts' common command
# line, the generated version header, parallel compile jobs.  The sourcing
# script defines top (the source tree), here (its folder), names (its
# harnesses), build WORK (compiles fuzz_NAME into WORK) and seeds NAME (the
# seed corpus folders of one harness).

# gen_version WORK: selfcal/version.h, which CMake makes from project(VERSION), into WORK/gen
gen_version() {
    local v
    v=$(sed -n 's/^project(selfcal VERSION \([0-9.]*\).*/\1/p' "$top/CMakeLists.txt")
    mkdir -p "$1/gen/selfcal"
    sed -e "s/@PROJECT_VERSION_MAJOR@/${v%%.*}/" -e "s/@PROJECT_VERSION_PATCH@/${v##*.}/" \
        -e "s/@PROJECT_VERSION_MINOR@/$(echo "$v" | cut -d. -f2)/" -e "s/@PROJECT_VERSION@/$v/" \
        "$top/include/selfcal/version.h.in" > "$1/gen/selfcal/version.h"
}

# bg CMD... / join: compile jobs two at a time; any failure fails the build
pids=()
bg() { "$@" & pids+=($!); }
join() {
    local p st=0
    for p in "${pids[@]}"; do wait "$p" || st=1; done
    pids=()
    [ "$st" -eq 0 ] || { echo "fuzz build failed" >&2; exit 2; }
}

# fuzz_run_one WORK NAME SECONDS: one summary line; status 1 on a finding
fuzz_run_one() {
    local w=$1 n=$2 secs=$3 log dict=() st=0 execs art
    log="$w/fuzz_$n.log"
    mkdir -p "$w/corpus_$n"
    [ -f "$here/$n.dict" ] && dict=(-dict="$here/$n.dict")
    # shellcheck disable=SC2046 # seeds prints one folder per word
    "$w/fuzz_$n" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
        -artifact_prefix="$w/$n-" -print_final_stats=1 "${dict[@]}" \
        "$w/corpus_$n" $(seeds "$n") > "$log" 2>&1 || st=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    if [ "$st" -ne 0 ]; then
        art=$(ls "$w/$n"-* 2>/dev/null | tr '\n' ' ')
        echo "fuzz_$n: FINDING (exit $st, ${execs:-?} executions; log $log) reproducer: ${art:-none}"
        grep -E "^SUMMARY|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error" "$log" \
            | head -3 | sed "s/^/fuzz_$n:   /"
        return 1
    fi
    echo "fuzz_$n: ${execs:-?} executions in $secs s, no finding"
}

# fuzz_main TAG ARGS...: SECONDS (build into a scratch folder, run every
# harness, remove the folder unless something was found or FUZZ_DIR was
# given) | --list | --build WORK | --run WORK NAME SECONDS
fuzz_main() {
    local tag=$1 secs work status n
    shift
    case ${1:?usage: SECONDS | --list | --build WORK | --run WORK NAME SECONDS} in
    --list) printf '%s\n' "${names[@]}" ;;
    --build) build "${2:?WORK}" ;;
    --run) fuzz_run_one "${2:?WORK}" "${3:?NAME}" "${4:?SECONDS}" ;;
    *)
        secs=$1
        work=${FUZZ_DIR:-$(mktemp -d "/tmp/selfcal-fuzz-$tag.XXXXXX")}
        build "$work"
        status=0
        for n in "${names[@]}"; do
            fuzz_run_one "$work" "$n" "$secs" || status=1
        done
        [ -n "${FUZZ_DIR:-}" ] || [ "$status" -ne 0 ] || rm -rf "$work"
        return $status ;;
    esac
}
