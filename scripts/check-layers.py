#!/usr/bin/env python3
"""check-layers.py [ROOT] - the layering rule of the source tree.

The layers, each a folder and a library; dependencies run one way:

    lib/ + include/selfcal/   libselfcal          (nothing above it)
    io/                       libselfcal_io       <- lib
    support/                  libselfcal_support  <- lib
    daemon/                   selfcald            <- io, support, lib
    tools/ (+ tools/common/)  the programs        <- io, support, lib
    tests/, bench/            the tests and benchmarks, over everything

io and support sit beside each other and include neither the other; the
daemon and the tools include neither the other; lib's private headers
(lib/*.h) are lib's own (and the tests'); the public headers include only
public headers; the umbrella header selfcal/selfcal.h includes every
public header.  A quoted #include is resolved by its name against the
folders above (a name found in two folders is itself an error, so the
answer cannot depend on the include path); an angle include of a project
header (<selfcal/...>) is resolved the same way.

Exit 0 when the tree obeys the rule; 1 with one line per violation,
FILE:LINE: what and why.
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(__file__), ".."))

# folder -> layer of the files in it (the longest matching prefix wins)
FOLDERS = {
    "include/selfcal": "public",
    "lib": "lib",
    "io": "io",
    "io/tests": "io-tests",
    "io/fuzz": "io-tests",
    "support": "support",
    "support/fuzz": "support-tests",
    "daemon": "daemon",
    "tools": "tools",
    "tools/common": "tools",
    "tests": "tests",
    "tests/shim": "tests",
    "tests/consumer": "consumer",
    "bench": "tests",
    "bench/daemon": "tests",
}
# the folders a header is looked up in by name, and the layer it belongs to
HEADER_DIRS = {
    "include/selfcal": "public",
    "lib": "lib-private",
    "io": "io",
    "support": "support",
    "daemon": "daemon",
    "tools/common": "tools",
    "tests": "tests",
    "bench": "tests",
}
# what each layer may include
ALLOWED = {
    "public": {"public"},
    "lib": {"public", "lib-private"},
    "io": {"public", "io"},
    "io-tests": {"public", "io", "tests"},
    "support": {"public", "support"},
    "support-tests": {"public", "support"},
    "daemon": {"public", "io", "support", "daemon"},
    "tools": {"public", "io", "support", "tools"},
    "tests": {"public", "lib-private", "io", "support", "daemon", "tools", "tests"},
    "consumer": {"public"},
}
# generated at build time (CMake): name -> layer
GENERATED = {"selfcal/version.h": "public"}

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


def layer_of(rel):
    d = os.path.dirname(rel)
    best = None
    for folder, layer in FOLDERS.items():
        if d == folder or d.startswith(folder + "/"):
            if best is None or len(folder) > len(best[0]):
                best = (folder, layer)
    return best[1] if best else None


def header_index():
    idx = {}
    for folder, layer in HEADER_DIRS.items():
        p = os.path.join(ROOT, folder)
        if not os.path.isdir(p):
            continue
        for name in os.listdir(p):
            if name.endswith(".h"):
                key = "selfcal/" + name if folder == "include/selfcal" else name
                idx.setdefault(key, []).append((folder, layer))
            elif name.endswith(".h.in") and folder == "include/selfcal":
                idx.setdefault("selfcal/" + name[:-3], []).append((folder, layer))
    return idx


def sources():
    for top in sorted(set(f.split("/")[0] for f in FOLDERS)):
        for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, top)):
            dirnames[:] = sorted(d for d in dirnames if d not in ("corpus", "captures"))
            for name in sorted(filenames):
                if name.endswith((".c", ".h", ".h.in")):
                    yield os.path.relpath(os.path.join(dirpath, name), ROOT)


def check():
    idx = header_index()
    bad = []
    for key, where in sorted(idx.items()):
        if len(where) > 1:
            bad.append("%s: header name in %d folders (%s): ambiguous"
                       % (key, len(where), ", ".join(w[0] for w in where)))
    for rel in sources():
        layer = layer_of(rel)
        if layer is None:
            continue
        with open(os.path.join(ROOT, rel), encoding="utf-8", errors="replace") as f:
            for lineno, line in enumerate(f, 1):
                m = INCLUDE_RE.match(line)
                if not m:
                    continue
                kind, name = m.groups()
                if kind == "<" and not name.startswith("selfcal/"):
                    continue                     # a system or package header
                if name in GENERATED:
                    target = GENERATED[name]
                elif name in idx:
                    target = idx[name][0][1]
                elif kind == "<":
                    bad.append("%s:%d: <%s> is no public header" % (rel, lineno, name))
                    continue
                else:
                    continue                     # e.g. a system header in quotes
                if target not in ALLOWED[layer]:
                    bad.append("%s:%d: layer %s includes \"%s\" of layer %s"
                               % (rel, lineno, layer, name, target))
    # the umbrella header includes every public header
    umb = os.path.join(ROOT, "include/selfcal/selfcal.h")
    if os.path.exists(umb):
        with open(umb, encoding="utf-8") as f:
            inc = set(m.group(2) for m in map(INCLUDE_RE.match, f) if m)
        for key, where in sorted(idx.items()):
            if where[0][1] == "public" and key != "selfcal/selfcal.h" and key not in inc:
                bad.append("include/selfcal/selfcal.h: does not include \"%s\"" % key)
    return bad


def main():
    bad = check()
    for b in bad:
        print("check-layers: " + b)
    if bad:
        print("check-layers: %d violation(s) of the layering rule" % len(bad))
        return 1
    print("check-layers: layering rule holds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
