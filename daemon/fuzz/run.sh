#!/usr/bin/env bash
# daemon/fuzz/run.sh - the daemon's libFuzzer harnesses (clang-14,
# -fsanitize=fuzzer,address,undefined): fuzz_conf (selfcald.conf),
# fuzz_state (passes.txt / corrections.txt), fuzz_fuse (the fusion
# loaded from a state file), fuzz_ctl (the control socket's requests),
# fuzz_netmsg (the network messages a broker delivers: support/netmsg.c;
# only where json-c is installed).
# The daemon's modules and the libraries under them are built by CMake
# into WORK/build (selfcald_core, instrumented: -fsanitize=fuzzer-no-link,
# address,undefined), each harness linked against them (and json-c and
# libmosquitto when present: the network mode, SELFCAL_BUILD_NET).
#
#   run.sh SECONDS              build all, run each for SECONDS
#   run.sh --list               the harness names
#   run.sh --build WORK         build all into WORK
#   run.sh --run WORK NAME SECONDS   run one harness built in WORK
#
# Seeds: daemon/fuzz/corpus/NAME/ (not written to: new inputs go to
# WORK/corpus_NAME); dictionaries daemon/fuzz/NAME.dict.  One line per
# harness: "fuzz_NAME: N executions in S s, no finding", or
# "fuzz_NAME: FINDING (...) reproducer: PATH".  Exit 0 when nothing was
# found, 1 otherwise.  Environment: CC (default clang-14), FUZZ_DIR (the
# work directory of the SECONDS form, default a mktemp, kept on a finding).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
cc=${CC:-clang-14}
names=(conf state fuse ctl)
# the network messages: in libselfcal_support with SELFCAL_BUILD_NET (json-c)
pkg-config --exists json-c 2>/dev/null && names+=(netmsg)


build() {
    local w=$1 bd="$1/build" san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
    local flags=(-std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                 -I"$top/include" -I"$bd/include" -I"$top/daemon" -I"$top/support" -I"$top/io")
    local libs=("$bd/daemon/libselfcald_core.a" "$bd/io/libselfcal_io.a"
                "$bd/support/libselfcal_support.a" "$bd/libselfcal.a"
                $(pkg-config --libs inih libxml-2.0 libserialport libmodbus erfa gsl)
                $(pkg-config --libs libsystemd 2>/dev/null || true)
                $(pkg-config --libs json-c libmosquitto 2>/dev/null || true) -lpthread -lm)
    mkdir -p "$w"
    cmake -S "$top" -B "$bd" -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_C_FLAGS="-O1 -g $san" -DSELFCAL_BUILD_TOOLS=OFF -DSELFCAL_BUILD_TESTS=OFF \
        > "$w/cmake.log" 2>&1 || { tail -20 "$w/cmake.log" >&2; exit 2; }
    cmake --build "$bd" --target selfcald_core -j2 >> "$w/cmake.log" 2>&1 ||
        { tail -30 "$w/cmake.log" >&2; exit 2; }
    bg "$cc" "${flags[@]}" -o "$w/fuzz_conf" "$here/fuzz_conf.c" "${libs[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_state" "$here/fuzz_state.c" "${libs[@]}"
    join
    bg "$cc" "${flags[@]}" -o "$w/fuzz_fuse" "$here/fuzz_fuse.c" "${libs[@]}"
    bg "$cc" "${flags[@]}" -o "$w/fuzz_ctl" "$here/fuzz_ctl.c" "${libs[@]}"
    join
    if pkg-config --exists json-c; then
        bg "$cc" "${flags[@]}" -o "$w/fuzz_netmsg" "$here/fuzz_netmsg.c" "${libs[@]}"
        join
    fi
}

seeds() {
    echo "$here/corpus/$1"
}

# shellcheck source=scripts/fuzz-lib.bash
. "$top/scripts/fuzz-lib.bash"
fuzz_main daemon "$@"
