#!/usr/bin/env bash
# stress-tests.sh [-n ROUNDS] [-j JOBS] [-R REGEX] [-o LOGDIR] BUILD_DIR...
#
# The daemon's end-to-end tests (ctest -R '^sh_selfcald', as CI runs them:
# -j2, an ASan build with CI's ASAN_OPTIONS / UBSAN_OPTIONS) ROUNDS times
# (default 5) in each BUILD_DIR, every round while a CPU hog keeps every
# core busy: stress-ng --cpu N (Debian package stress-ng, installed here
# with apt-get when missing and this runs as root), else N busy shell
# loops.  The hog is started before each round and stopped after it by its
# pid(s).  Not part of CI (docs/testing.md).  Per round one line: build,
# round, passed / failed tests, wall time, load average; each round's
# ctest output in LOGDIR (default /tmp/selfcal-stress.XXXXXX).  Exit 0
# when no test failed in any round, 1 otherwise, 2 usage.
#
#   bash scripts/stress-tests.sh -n 5 build build-asan
set -uo pipefail
rounds=5 jobs=2 regex='^sh_selfcald' logdir=
while getopts n:j:R:o:h o; do
  case $o in
    n) rounds=$OPTARG ;;
    j) jobs=$OPTARG ;;
    R) regex=$OPTARG ;;
    o) logdir=$OPTARG ;;
    *) sed -n '2,15p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { sed -n '2,15p' "$0"; exit 2; }
for b in "$@"; do
  [ -f "$b/CTestTestfile.cmake" ] || { echo "stress-tests: $b is not a build directory"; exit 2; }
done
[ -n "$logdir" ] || logdir=$(mktemp -d /tmp/selfcal-stress.XXXXXX)
mkdir -p "$logdir"
ncpu=$(nproc)

if ! command -v stress-ng >/dev/null && [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq stress-ng >/dev/null 2>&1 ||
    echo "stress-tests: stress-ng not installed; busy loops instead"
fi
HOG=()
hog_start() {
  HOG=()
  if command -v stress-ng >/dev/null; then
    stress-ng --cpu "$ncpu" --quiet &
    HOG+=($!)
  else
    local k
    for k in $(seq 1 "$ncpu"); do
      ( while :; do :; done ) &
      HOG+=($!)
    done
  fi
}
hog_stop() {
  local p
  for p in "${HOG[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${HOG[@]}"; do wait "$p" 2>/dev/null; done
  HOG=()
}
trap hog_stop EXIT
trap 'exit 130' INT TERM

hog_name=$(command -v stress-ng >/dev/null && echo "stress-ng --cpu $ncpu" || echo "$ncpu busy loops")
echo "stress-tests: $rounds round(s) of ctest -R '$regex' -j$jobs in $* under $hog_name; logs in $logdir"
fails=0
for r in $(seq 1 "$rounds"); do
  for b in "$@"; do
    name=$(basename "$b")
    log="$logdir/$name-round$r.log"
    env=()
    if grep -q '^SELFCAL_SANITIZE:BOOL=ON' "$b/CMakeCache.txt" 2>/dev/null; then
      env=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1)
    fi
    hog_start
    t0=$(date +%s.%N)
    env "${env[@]}" ctest --test-dir "$b" -R "$regex" -j"$jobs" --output-on-failure > "$log" 2>&1
    rc=$?
    t1=$(date +%s.%N)
    load=$(cut -d' ' -f1-3 /proc/loadavg)
    hog_stop
    summary=$(grep -E 'tests passed' "$log" | tail -1)
    failed=$(grep -E '^\s+[0-9]+ - ' "$log" | awk '{print $3}' | tr '\n' ' ')
    printf '%s round %d: %s; %.0f s; load %s%s\n' "$name" "$r" "${summary:-no summary (rc $rc)}" \
      "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" "$load" "${failed:+; FAILED: $failed}"
    [ $rc -eq 0 ] || fails=$((fails + 1))
  done
done
echo "stress-tests: $fails failed round(s) of $((rounds * $#))"
[ $fails -eq 0 ]
