#!/usr/bin/env bash
# support/fuzz/run-all.sh - every libFuzzer harness of support/ (clang-14,
# -fsanitize=fuzzer,address,undefined): fuzz_tdm (CCSDS TDM, KVN and XML), fuzz_obsfile
# (observation CSV), fuzz_leapfile (leap-seconds.list), fuzz_prepconf
# (the preprocessing INI file), fuzz_csvmap (a station's own CSV through a
# column mapping), fuzz_tle (two-line element sets), fuzz_ndm (CCSDS OEM
# and OPM), fuzz_cpf (ILRS CPF predictions),
# fuzz_metfile (meteorology series), fuzz_eop (IERS Earth orientation).
#
#   run-all.sh SECONDS              build all, run each for SECONDS
#   run-all.sh --list               the harness names
#   run-all.sh --build WORK         build all into WORK
#   run-all.sh --run WORK NAME SECONDS   run one harness built in WORK
#
# Seeds: support/fuzz/corpus-NAME/ (corpus/ for tdm) and the test data;
# they are not written to (new inputs go to WORK/corpus_NAME).  One line
# per harness: "fuzz_NAME: N executions in S s, no finding", or
# "fuzz_NAME: FINDING (...) reproducer: PATH".  Exit 0 when nothing was
# found, 1 otherwise.  Environment: CC (default clang-14), FUZZ_DIR (the
# work directory of the SECONDS form, default a mktemp, kept on a finding).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cc=${CC:-clang-14}
names=(tdm obsfile leapfile prepconf csvmap tle ndm cpf metfile eop)

build() {
    local w=$1 lib=(-lerfa $(pkg-config --libs gsl) -lm)
    local flags=(-std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                 -I"$top/include" -I"$top/support")
    # the lib/ and support/ modules the readers use; parse.c (the decimal
    # number parser) and inipolicy.c (the INI key policy) where the tree has them
    local tl=("$top/lib/time.c" "$top/lib/status.c" $(ls "$top/lib/parse.c" 2>/dev/null))
    gen_version "$w"
    flags+=(-I"$w/gen")
    bg "$cc" "${flags[@]}" $(pkg-config --cflags libxml-2.0) -o "$w/fuzz_tdm" "$here/fuzz_tdm.c" \
        "$top/support/tdm.c" "$top/support/tdmxml.c" "$top/support/obsfile.c" "${tl[@]}" \
        "$top/lib/frames.c" $(pkg-config --libs libxml-2.0) "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_obsfile" "$here/fuzz_obsfile.c" "$top/support/obsfile.c" \
        "${tl[@]}" "$top/lib/frames.c" "${lib[@]}"
    join
    bg "$cc" "${flags[@]}" -o "$w/fuzz_leapfile" "$here/fuzz_leapfile.c" "$top/support/leapfile.c" \
        "${tl[@]}" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_csvmap" "$here/fuzz_csvmap.c" "$top/support/csvmap.c" \
        "$top/support/obsfile.c" "${tl[@]}" "$top/lib/frames.c" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_tle" "$here/fuzz_tle.c" "$top/support/tle.c" "$top/support/textfile.c" \
        "${tl[@]}" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_ndm" "$here/fuzz_ndm.c" "$top/support/ndm.c" "$top/support/textfile.c" \
        "${tl[@]}" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_cpf" "$here/fuzz_cpf.c" "$top/support/cpf.c" "$top/support/textfile.c" \
        "${tl[@]}" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_metfile" "$here/fuzz_metfile.c" "$top/support/metfile.c" \
        "$top/support/textfile.c" "${tl[@]}" "${lib[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_eop" "$here/fuzz_eop.c" "$top/support/eop.c" \
        "$top/support/textfile.c" "${tl[@]}" "${lib[@]}"
    # prepconf's INI key policy, where the tree has it as its own module
    bg "$cc" "${flags[@]}" -o "$w/fuzz_prepconf" "$here/fuzz_prepconf.c" "$top/support/prepconf.c" \
        $(ls "$top/support/inipolicy.c" 2>/dev/null) \
        "$top/lib/prep.c" "$top/lib/prep_stat.c" "$top/lib/refraction.c" "$top/lib/normal.c" \
        "$top/lib/chol.c" "${tl[@]}" "$top/lib/frames.c" \
        $(pkg-config --libs inih) "${lib[@]}"
    join
}

seeds() {
    case $1 in
    tdm) echo "$here/corpus" ;;
    *) echo "$here/corpus-$1" ;;
    esac
}

# shellcheck source=scripts/fuzz-lib.bash
. "$top/scripts/fuzz-lib.bash"
fuzz_main support "$@"
