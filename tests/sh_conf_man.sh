#!/usr/bin/env bash
# sh_conf_man.sh - every configuration key the programs accept is in its
# man page, in its section, and every key a man page documents exists.
#
# The keys are taken from the parsers themselves (the source files: the
# daemon's key table in daemon/scd_conf.c, the preprocessing sections of
# support/prepconf.c, the unit I/O keys of io/io_config.c and the Modbus
# map's of io/io_mbmap.c); the pages are rendered by groff (no
# hyphenation, long lines) and cut at their section headings:
#   man/selfcald.conf.5  [daemon] ... [corrections], [io]
#   man/selfcal.conf.5   [pipeline] ... [cutoff]
# A key "documented" = the key as a whole word in its section's text.  The
# reverse: every key-like word (with an underscore) in bold in an item's
# tag must be a key of that section.  Also: no page speaks of how the
# project was built (issue numbers).  Skips (77) without groff.
set -euo pipefail
SRC=${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
command -v groff >/dev/null || { echo "SKIP: groff is not installed (Debian package groff-base)"; exit 77; }
python3 -B - "$SRC" <<'PY'
import re, subprocess, sys
src = sys.argv[1]
def read(p):
    return open(src + "/" + p).read()

# --- the keys the parsers accept -------------------------------------------
keys = {}   # section -> set of keys
def add(sec, k):
    keys.setdefault(sec, set()).add(k)
for sec, k in re.findall(r'\{"(\w+)", "(\w+)", K_\w+', read("daemon/scd_conf.c")):
    add(sec, k)
pc = read("support/prepconf.c")
for k in re.findall(r'"pipeline"\) && KEY\("(\w+)"\)', pc):
    add("pipeline", k)
fn_sec = dict((f, s) for s, f in re.findall(r'!strcmp\(section, "(\w+)"\)\)\s*st = (set_\w+)\(', pc))
for fn, body in re.findall(r'\n(set_\w+)\([^)]*\)\s*\{(.*?)\n\}', pc, re.S):
    if fn in fn_sec:
        for k in re.findall(r'KEY\("(\w+)"\)', body):
            add(fn_sec[fn], k)
io = read("io/io_config.c")
unit_body = re.search(r'\nunit_set\(.*?\n\}', io, re.S).group(0)
for k in re.findall(r'strcmp\(k, "([\w.]+)"\)', unit_body):
    add("io", "unit.NAME." + k)
set_body = re.search(r'\nio_config_set\(.*?\n\}', io, re.S).group(0)
for k in re.findall(r'!strcmp\(key, "([\w.]+)"\)', set_body):
    add("io", k)
mb = read("io/io_mbmap.c")
names = re.search(r'io_mb_field_names\[IO_MB_NFIELDS\] = \{(.*?)\};', mb, re.S).group(1)
fields = re.findall(r'"(\w+)"', names)
for k in re.findall(r'!strcmp\(key, "([\w.]+)"\)', mb):
    add("io", "unit.NAME.map." + k)
need = {"selfcald.conf.5": ["daemon", "station", "pass", "estimator", "fusion", "campaign",
                            "eop", "met", "writeback", "corrections", "net", "io"],
        "selfcal.conf.5": ["pipeline", "unwrap", "noise", "outliers", "systematic",
                           "timetag", "refraction", "cutoff"]}
for page, secs in need.items():
    for s in secs:
        assert keys.get(s), "no keys found for [%s] in the sources (parser changed?)" % s
n_keys = sum(len(v) for v in keys.values())
assert n_keys > 150 and len(fields) >= 15, (n_keys, len(fields))

# --- the pages ---------------------------------------------------------------
bad = []
for page, secs in need.items():
    path = src + "/man/" + page
    text = subprocess.run(["groff", "-man", "-Tutf8", "-rHY=0", "-rLL=400n", "-P-cbou", path],
                          check=True, capture_output=True, text=True).stdout
    text = text.replace("\u2010", "-").replace("\u2212", "-")
    part, cur = {}, None
    for line in text.splitlines():
        m = re.match(r"^\[(\w+)\]\s*$", line)
        if m:
            cur = m.group(1)
            part[cur] = ""
        elif re.match(r"^[A-Z][A-Z ]+$", line):
            cur = None
        elif cur:
            part[cur] += line + "\n"
    for s in secs:
        if s not in part:
            bad.append("%s: no section [%s]" % (page, s))
            continue
        body = part[s]
        def documented(k):
            if re.search(r"(?<![\w.])" + re.escape(k) + r"(?![\w])", body):
                return True
            # "unit.NAME.map.status.a, .map.status.b": one item's tag line
            rest = k[len("unit.NAME"):] if k.startswith("unit.NAME.") else None
            return rest is not None and any(
                "unit.NAME." in ln and re.search(re.escape(rest) + r"(?![\w])", ln)
                for ln in body.splitlines())
        for k in sorted(keys[s]):
            if not documented(k):
                bad.append("%s [%s]: key %s not documented" % (page, s, k))
        if s == "io":
            for f in fields:
                if not re.search(r"(?<![\w.])" + f + r"(?![\w])", body):
                    bad.append("%s [io]: map field %s not documented" % (page, f))
    # reverse: bold key-like words in item tags belong to their section
    raw = open(path).read().splitlines()
    cur = None
    for i, line in enumerate(raw):
        m = re.match(r'^\.SH \[(\w+)\]', line)
        if m:
            cur = m.group(1)
        elif line.startswith(".SH"):
            cur = None
        if cur is None or i == 0 or raw[i - 1] != ".TP" or not re.match(r"^\.B[RI]? ", line):
            continue
        macro, rest = line.split(" ", 1)
        args = re.findall(r'"([^"]*)"|(\S+)', rest)
        args = [a or b for a, b in args]
        bold = args if macro == ".B" else args[0::2]
        for tok in bold:
            tok = tok.replace("\\-", "-").replace("\\&", "").strip()
            for w in re.findall(r"(?<![\w.])[a-z.][a-z0-9.]*_[a-z0-9_.]*", tok):
                w = w.strip(".")
                ok = w in keys.get(cur, ()) or any(
                    k.endswith("." + w) or k.endswith(w) and k[-len(w) - 1] == "."
                    for k in keys.get(cur, ()))
                if not ok:
                    bad.append("%s [%s]: documents %s, which the parser does not accept" %
                               (page, cur, w))
    for n, line in enumerate(raw, 1):
        if re.search(r"\bissue \d+|\bwhile the .* was being built", line):
            bad.append("%s:%d: speaks of how the project was built: %s" % (page, n, line))
for b in bad:
    print("FAIL:", b)
if bad:
    sys.exit(1)
print("sh_conf_man: OK (%d keys in %d sections, %d map fields)" % (n_keys, len(keys), len(fields)))
PY
