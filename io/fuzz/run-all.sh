#!/usr/bin/env bash
# io/fuzz/run-all.sh - every libFuzzer harness of io/ (clang-14,
# -fsanitize=fuzzer,address,undefined): fuzz_lexer (the frame lexer),
# fuzz_capture (capture replay), fuzz_mbmap (Modbus register maps and the
# decoding of an input block), fuzz_mbreply (the Modbus master's reply
# handling, io_port_mb.c over libmodbus), fuzz_met (the meteorological
# sensor's NMEA lines and Modbus registers, io_met.c).
#
#   run-all.sh SECONDS              build all, run each for SECONDS
#   run-all.sh --list               the harness names
#   run-all.sh --build WORK         build all into WORK
#   run-all.sh --run WORK NAME SECONDS   run one harness built in WORK
#
# Seeds: io/fuzz/corpus/NAME/; they are not written to (new inputs go to
# WORK/corpus_NAME); dictionaries io/fuzz/NAME.dict.  One line per
# harness: "fuzz_NAME: N executions in S s, no finding", or
# "fuzz_NAME: FINDING (...) reproducer: PATH".  Exit 0 when nothing was
# found, 1 otherwise.  Environment: CC (default clang-14), FUZZ_DIR (the
# work directory of the SECONDS form, default a mktemp, kept on a finding).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cc=${CC:-clang-14}
names=(lexer capture mbmap mbreply met)

build() {
    local w=$1
    local flags=(-std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                 -I"$top/include" -I"$top/io")
    # lib/parse.c: the decimal number parser of io_config.c, where the tree has it
    local io_all=("$top"/io/io_*.c "$top/lib/time.c" "$top/lib/status.c"
                  $(ls "$top/lib/parse.c" 2>/dev/null))
    local libs=(-lserialport -lmodbus $(pkg-config --libs erfa gsl) -lm)
    gen_version "$w"
    flags+=(-I"$w/gen")
    bg "$cc" "${flags[@]}" -o "$w/fuzz_lexer" "$here/fuzz_lexer.c" "$top/io/io_frames.c" \
        "$top/io/io_crc.c"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_capture" "$here/fuzz_capture.c" "${io_all[@]}" "${libs[@]}"
    join
    bg "$cc" "${flags[@]}" -o "$w/fuzz_mbmap" "$here/fuzz_mbmap.c" "${io_all[@]}" "${libs[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_mbreply" "$here/fuzz_mbreply.c" "${io_all[@]}" "${libs[@]}"
    join
    bg "$cc" "${flags[@]}" -o "$w/fuzz_met" "$here/fuzz_met.c" "${io_all[@]}" "${libs[@]}"
    join
}

seeds() {
    echo "$here/corpus/$1"
}

# shellcheck source=scripts/fuzz-lib.bash
. "$top/scripts/fuzz-lib.bash"
fuzz_main io "$@"
