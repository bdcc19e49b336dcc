#!/usr/bin/env bash
# deps.sh - install the Debian 12 packages selfcal needs, only those missing.
# Runs apt-get as root (directly, or through sudo when not root).
set -euo pipefail
# core: the library and tools; io: serial/Modbus/systemd for the daemon
# and its tests; ci: static analysis, fuzzing (clang's libFuzzer), systemd
# unit checks, headless Chromium for the report test, lintian and file
# (CPack's dpkg-shlibdeps step) for the Debian packages; net: the network
# messages (json-c) and selfcal-netd (libmosquitto), the broker and its
# clients for the network tests (which start their own broker on a free
# port: the package's system service is not used)
PKGS="build-essential cmake pkg-config libgsl-dev liberfa-dev libcmocka-dev tzdata
      libinih-dev libxml2-dev libserialport-dev libmodbus-dev libsystemd-dev python3
      libjson-c-dev libmosquitto-dev mosquitto mosquitto-clients"
[ "${1:-}" = "--ci" ] && PKGS="$PKGS cppcheck clang-14 libclang-rt-14-dev systemd chromium groff-base
      python3-venv lintian file"
# ci: another tool's CCSDS orbit-message parser (beyond, from PyPI) in a
# venv for sh_oem_beyond (which skips, 77, without it); a failed download
# leaves the test skipped, not the CI broken
ci_venv() {
  local v=/opt/selfcal-ci/venv
  [ -x "$v/bin/python" ] && "$v/bin/python" -c "import beyond.io.ccsds" 2>/dev/null && return 0
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO mkdir -p /opt/selfcal-ci && $SUDO python3 -m venv "$v" \
    && timeout 300 $SUDO "$v/bin/pip" install -q beyond==0.9 >/dev/null 2>&1 \
    || echo "deps.sh: beyond not installed (sh_oem_beyond will be skipped)" >&2
}
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
    || missing="$missing $p"
done
if [ -z "$missing" ]; then
  [ "${1:-}" = "--ci" ] && ci_venv
  exit 0
fi
echo "deps.sh: installing:$missing" >&2
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
[ "${1:-}" = "--ci" ] && ci_venv
exit 0
