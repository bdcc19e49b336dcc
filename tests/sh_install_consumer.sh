#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, then builds and runs a tiny
# consumer against it twice: with CMake's find_package(selfcal) and with
# pkg-config (static and shared).
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
if [ "${SELFCAL_SANITIZE:-OFF}" = "ON" ]; then
  # the library was built with ASan/UBSan: its consumers must link the runtimes
  export CFLAGS="-fsanitize=address,undefined" LDFLAGS="-fsanitize=address,undefined"
fi
cmake --install "$SELFCAL_BINARY_DIR" --prefix "$tmp/prefix" >/dev/null
test -f "$tmp/prefix/include/selfcal/selfcal.h"
test -f "$tmp/prefix/share/selfcal/gravity/eigen-6s-40.txt"
libdir=$(find "$tmp/prefix" -name selfcal.pc -printf '%h\n' | head -1)/..
test -f "$libdir/libselfcal.a"
ls "$libdir"/libselfcal.so* >/dev/null

echo "-- find_package(selfcal)"
cmake -S "$SELFCAL_SOURCE_DIR/tests/consumer" -B "$tmp/b" \
      -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/b" >/dev/null
LD_LIBRARY_PATH="$libdir" "$tmp/b/consumer"

echo "-- pkg-config (shared)"
export PKG_CONFIG_PATH="$libdir/pkgconfig"
# shellcheck disable=SC2046
cc -std=c99 ${CFLAGS:-} -o "$tmp/c1" "$SELFCAL_SOURCE_DIR/tests/consumer/consumer.c" \
   $(pkg-config --cflags --libs selfcal) -lm
LD_LIBRARY_PATH="$libdir" "$tmp/c1"
echo "-- pkg-config (static)"
# shellcheck disable=SC2046
# the archive itself, then what the .pc says a static link needs besides it
static_libs=$(pkg-config --libs --static selfcal | sed 's/-lselfcal\b//')
cc -std=c99 ${CFLAGS:-} -o "$tmp/c2" "$SELFCAL_SOURCE_DIR/tests/consumer/consumer.c" \
   $(pkg-config --cflags selfcal) "$libdir/libselfcal.a" $static_libs -lm
# no libselfcal.so anywhere on the search path: must run stand-alone
env -u LD_LIBRARY_PATH "$tmp/c2"
echo "install consumer: OK"
