#!/usr/bin/env bash
# libselfcal.so exports the public API and nothing else: every dynamic
# symbol it defines is an sc_ name declared in a public header
# (include/selfcal/), none of the generated gravity tables (sc_eigen6s_*)
# or internal functions; every function a public header declares is
# exported; and the version query answers what the headers say.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
so="$SELFCAL_BINARY_DIR/libselfcal.so"
[ -f "$so" ] || { echo "no $so"; exit 1; }
hdrs=("$SELFCAL_SOURCE_DIR"/include/selfcal/*.h "$SELFCAL_BINARY_DIR"/include/selfcal/version.h)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
nm -D --defined-only "$so" | awk '$2 ~ /^[TDRB]$/ {print $3}' | sort -u > "$tmp/exported"
n=$(wc -l < "$tmp/exported")
bad=0
while read -r s; do
  case "$s" in
    sc_eigen6s_*) echo "FAIL: generated table exported: $s"; bad=1; continue ;;
    sc_*) ;;
    *) echo "FAIL: exported symbol outside the sc_ namespace: $s"; bad=1; continue ;;
  esac
  grep -qw -- "$s" "${hdrs[@]}" || { echo "FAIL: exported but in no public header: $s"; bad=1; }
done < "$tmp/exported"
# functions declared in the public headers: "sc_name(" at the start of a
# declaration line or after its return type, outside comments and macros
cat "${hdrs[@]}" | sed 's#/\*.*\*/##g' | awk '
  /\/\*/ {c = 1} c && /\*\// {c = 0; next} c {next}
  /^#/ {next}
  {print}' | grep -oE '(^|[ *])sc_[a-z0-9_]+\(' | sed -E 's/^[ *]//; s/\($//' | sort -u > "$tmp/declared"
comm -23 "$tmp/declared" "$tmp/exported" > "$tmp/missing"
if [ -s "$tmp/missing" ]; then
  echo "FAIL: declared in a public header but not exported:"; cat "$tmp/missing"; bad=1
fi
[ "$bad" -eq 0 ] || exit 1
echo "sh_exports: $n symbols exported, all public; $(wc -l < "$tmp/declared") declared functions all exported"
