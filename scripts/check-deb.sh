#!/usr/bin/env bash
# check-deb.sh BUILD_DIR - build the Debian packages (cpack -G DEB) and
# check them:
#  * BUILD_DIR is configured for packaging: prefix /usr, Release, no tests,
#    Debian's hardening flags (dpkg-buildflags, without -g: cpack strips);
#    an existing BUILD_DIR is rebuilt incrementally;
#  * lintian on each .deb: any error fails (warnings are printed; the kept
#    ones and why: docs/packaging.md);
#  * the packages unpacked with dpkg -x: the files that must be there,
#    the unit's paths, gzipped manual pages, no ldd "not found";
#  * the unpacked selfcal-replay on the demo pass (data/demo/demo-pass.csv,
#    scripts/demo.sh) prints the demo's answer (R0 +209.0494 m, ...);
#  * a consumer built against the unpacked libselfcal-dev (pkg-config) runs
#    with the unpacked libselfcal0;
#  * the sysusers.d and tmpfiles.d snippets applied to a scratch root.
# Nothing is installed on the machine.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
[ $# -eq 1 ] || { echo "usage: check-deb.sh BUILD_DIR" >&2; exit 2; }
mkdir -p "$1"
build=$(cd "$1" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "check-deb: $*" >&2; exit 1; }
t0=$(date +%s)

for tool in cpack dpkg-deb dpkg-shlibdeps dpkg-buildflags lintian file readelf; do
  command -v "$tool" >/dev/null || fail "$tool not found (bash scripts/deps.sh --ci)"
done

# --- build ------------------------------------------------------------------------
cflags="$(DEB_CFLAGS_MAINT_STRIP=-g dpkg-buildflags --get CFLAGS) $(dpkg-buildflags --get CPPFLAGS)"
ldflags=$(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --get LDFLAGS)
log=$build/check-deb.log
if ! { cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
         -DSELFCAL_BUILD_TESTS=OFF -DSELFCAL_WERROR=ON \
         -DCMAKE_C_FLAGS="$cflags" -DCMAKE_EXE_LINKER_FLAGS="$ldflags" \
         -DCMAKE_SHARED_LINKER_FLAGS="$ldflags" &&
       cmake --build "$build" -j2 &&
       rm -f "$build"/*.deb &&
       (cd "$build" && cpack -G DEB); } >"$log" 2>&1; then
  tail -40 "$log"; fail "build or cpack failed (log: $log)"
fi
mapfile -t debs < <(ls "$build"/*.deb)
[ ${#debs[@]} -eq 3 ] || fail "expected 3 packages, got ${#debs[@]}"
ver=$(sed -n 's/^project(selfcal VERSION \([0-9.]*\).*/\1/p' "$top/CMakeLists.txt")
arch=$(dpkg --print-architecture)
for p in libselfcal0 libselfcal-dev selfcal; do
  [ -f "$build/${p}_${ver}-1_${arch}.deb" ] || fail "no ${p}_${ver}-1_${arch}.deb"
done
t1=$(date +%s)

# --- lintian ----------------------------------------------------------------------
# root is warned about; the CI runs as root
lout=$(lintian --fail-on error "${debs[@]}" 2>&1 | grep -v 'running with root privileges') ||
  { echo "$lout"; fail "lintian reported errors"; }
[ -z "$lout" ] || echo "$lout"
echo "check-deb: lintian: $(grep -c '^E:' <<<"$lout" || true) errors, $(grep -c '^W:' <<<"$lout" || true) warnings"
t2=$(date +%s)

# --- unpacked -------------------------------------------------------------------
root=$tmp/root
for d in "${debs[@]}"; do dpkg -x "$d" "$root"; done
ma=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
lib=$root/usr/lib/$ma
for f in usr/bin/selfcal-replay usr/sbin/selfcald usr/bin/selfcalctl \
         "usr/lib/$ma/libselfcal.so.$ver" "usr/lib/$ma/libselfcal.a" \
         "usr/lib/$ma/pkgconfig/selfcal.pc" "usr/lib/$ma/cmake/selfcal/selfcalConfig.cmake" \
         usr/include/selfcal/selfcal.h lib/systemd/system/selfcald.service \
         usr/lib/sysusers.d/selfcal.conf usr/lib/tmpfiles.d/selfcal.conf \
         usr/share/selfcal/selfcald.conf.example usr/share/selfcal/gravity/eigen-6s-40.txt \
         usr/share/man/man8/selfcald.8.gz usr/share/man/man1/selfcal-replay.1.gz \
         usr/share/doc/selfcal/copyright usr/share/doc/libselfcal0/changelog.Debian.gz; do
  [ -e "$root/$f" ] || fail "no /$f in the packages"
done
readelf -d "$lib/libselfcal.so.$ver" | grep -q 'SONAME.*\[libselfcal\.so\.0\]' ||
  fail "libselfcal.so.$ver: SONAME is not libselfcal.so.0"
grep -qx 'ExecStart=/usr/sbin/selfcald --config /etc/selfcal/selfcald.conf' \
  "$root/lib/systemd/system/selfcald.service" || fail "selfcald.service: ExecStart= not /usr/sbin, /etc"
zgrep -q '/usr/share/selfcal/selfcald.conf.example' "$root/usr/share/man/man8/selfcald.8.gz" ||
  fail "selfcald.8 does not name the installed example configuration"
if find "$root/usr/share/man" -type f ! -name '*.gz' | grep .; then fail "uncompressed manual pages"; fi
for b in "$root"/usr/bin/* "$root"/usr/sbin/*; do
  if LD_LIBRARY_PATH=$lib ldd "$b" | grep 'not found'; then fail "$b: missing libraries"; fi
done
LD_LIBRARY_PATH=$lib "$root/usr/sbin/selfcald" --version | grep -qx "selfcald (selfcal) $ver" ||
  fail "unpacked selfcald --version"

# the demo pass through the unpacked selfcal-replay (the gravity field is
# compiled into the library: no data path needed); the README's numbers
out=$(LD_LIBRARY_PATH=$lib "$root/usr/bin/selfcal-replay" "$top/data/demo/demo-pass.csv") ||
  { echo "$out"; fail "unpacked selfcal-replay failed on the demo pass"; }
echo "$out"
for want in '7526 observations, T0 2026-03-01T04:06:32.750Z, converged after 9 iterations (success)' \
            'range bias     R0 =      +209.0494 m     +- 1.8575 m' \
            'azimuth bias   A0 =     +10.684884 mrad  +- 0.258712 mrad' \
            'elevation bias E0 =     -21.004462 mrad  +- 0.004005 mrad' \
            'corrections to apply (-bias): range -209.0494 m, azimuth -10.684884 mrad, elevation +21.004462 mrad'; do
  grep -qF -- "$want" <<<"$out" || fail "demo: no line '$want'"
done

# libselfcal-dev + libselfcal0: a consumer through the unpacked selfcal.pc
# (relocatable) against the unpacked shared library
# shellcheck disable=SC2046
cc -std=c99 -o "$tmp/consumer" "$top/tests/consumer/consumer.c" \
   $(PKG_CONFIG_PATH=$lib/pkgconfig pkg-config --cflags --libs selfcal) -lm
LD_LIBRARY_PATH=$lib "$tmp/consumer"
readelf -d "$tmp/consumer" | grep -q 'NEEDED.*\[libselfcal\.so\.0\]' || fail "consumer not linked to libselfcal.so.0"

# the user and directories the postinst makes, in a scratch root
sr=$tmp/sysroot; mkdir -p "$sr/etc" "$sr/var/lib"
systemd-sysusers --root="$sr" "$root/usr/lib/sysusers.d/selfcal.conf" >"$tmp/sysusers.log" 2>&1 ||
  { cat "$tmp/sysusers.log"; fail "systemd-sysusers on the sysusers snippet failed"; }
grep -q '^selfcal:' "$sr/etc/passwd" && grep -q '^dialout:.*selfcal' "$sr/etc/group" ||
  fail "sysusers snippet: no user selfcal in dialout"
systemd-tmpfiles --root="$sr" --create "$root/usr/lib/tmpfiles.d/selfcal.conf" ||
  fail "systemd-tmpfiles on the tmpfiles snippet failed"
for d in selfcal selfcal/captures selfcal/reports; do
  [ "$(stat -c %a "$sr/var/lib/$d" 2>/dev/null)" = 750 ] || fail "tmpfiles snippet: no /var/lib/$d, 0750"
done
t3=$(date +%s)
echo "check-deb: OK (${debs[*]##*/}); build+cpack $((t1 - t0)) s, lintian $((t2 - t1)) s, checks $((t3 - t2)) s"
