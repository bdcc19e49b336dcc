#!/usr/bin/env bash
# deps.sh - install the Debian 12 packages selfcal needs, only those missing.
# Runs apt-get as root (directly, or through sudo when not root).
set -euo pipefail
# core: the library and tools; io: serial/Modbus/systemd for the daemon
# and its tests; ci: static analysis, fuzzing (clang's libFuzzer), systemd
# unit checks, headless Chromium for the report test
PKGS="build-essential cmake pkg-config libgsl-dev liberfa-dev libcmocka-dev tzdata
      libinih-dev libserialport-dev libmodbus-dev libsystemd-dev python3"
[ "${1:-}" = "--ci" ] && PKGS="$PKGS cppcheck clang-14 libclang-rt-14-dev systemd chromium groff-base"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
    || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "deps.sh: installing:$missing" >&2
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
