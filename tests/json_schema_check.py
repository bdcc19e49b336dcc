"""json_schema_check - check selfcal JSON documents against the schema as
docs/report-schema.md writes it (the document is the reference: its tables
are read here, nothing is restated).

    python3 json_schema_check.py docs/report-schema.md FILE[=KIND] ...

Each FILE must hold one JSON object whose "schema" is the version the
document names and whose "kind" is KIND (when given); every
member must be in the kind's table with its type, every member not marked
optional must be there, and the blocks (objects of a named type) are
checked the same way, recursively, wherever they appear.  Exit 0 when
every file conforms; otherwise each error is printed as FILE: PATH: what.

The document's tables: a heading "### block `NAME`" or "### document
`KIND`" followed by a table | key | type | meaning |, one key per row
(`a`, `b` in one cell: several keys of the same type; a key cell "(the
members of block `NAME`)" includes that block's members).  Types: string,
int, number (a JSON number, or null for a value that is not finite), bool,
object (not checked inside), object `NAME` (a block), array of T; ",
optional" after the type: the member may be absent.  One rule beyond the
tables (report.json's decimation): in the blocks `residuals` and
`sky_track` every array holds one entry per `index` entry, `index`
increases within [0, points_total), and `decimated` is true exactly when
it holds fewer than `points_total`.
"""
import json
import re
import sys

HEAD = re.compile(r"^###\s+(block|document)\s+`([^`]+)`")
SCHEMA = re.compile(r"`\"schema\"`[^`]*`\"(selfcal-report/\d+)\"`")


def parse_doc(path):
    """{("block"|"document", name): {key: (type, optional)}}, version"""
    tables, cur, version = {}, None, None
    for line in open(path, encoding="utf-8"):
        m = HEAD.match(line)
        if m:
            cur = tables.setdefault((m.group(1), m.group(2)), {})
            continue
        if line.startswith("#"):
            cur = None
        if version is None:
            v = SCHEMA.search(line)
            if v:
                version = v.group(1)
        if cur is None or not line.startswith("|"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 2 or cells[0] in ("key", "") or set(cells[0]) <= set("-: "):
            continue
        ty = cells[1]
        inc = re.fullmatch(r"\(the members of block `([^`]+)`\)", cells[0])
        if inc:
            cur.setdefault("", []).append(inc.group(1))
            continue
        opt = ty.endswith(", optional")
        if opt:
            ty = ty[: -len(", optional")]
        for key in re.findall(r"`([^`]+)`", cells[0]):
            cur[key] = (ty, opt)
    if version is None:
        sys.exit("%s: no `\"schema\"` ... `\"selfcal-report/N\"` line" % path)
    return tables, version


class Checker:
    def __init__(self, tables, name):
        self.tables, self.name, self.errors = tables, name, []

    def err(self, path, what):
        self.errors.append("%s: %s: %s" % (self.name, path or "(top)", what))

    def value(self, path, v, ty):
        if ty.startswith("array of "):
            if not isinstance(v, list):
                return self.err(path, "not an array: %r" % (v,))
            for i, x in enumerate(v):
                self.value("%s[%d]" % (path, i), x, ty[len("array of "):])
            return None
        m = re.fullmatch(r"object `([^`]+)`", ty)
        if m:
            if not isinstance(v, dict):
                return self.err(path, "not an object (%s)" % m.group(1))
            return self.members(path, v, ("block", m.group(1)))
        ok = {
            "string": isinstance(v, str),
            "int": isinstance(v, int) and not isinstance(v, bool),
            "number": v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)),
            "bool": isinstance(v, bool),
            "object": isinstance(v, dict),
        }
        if ty not in ok:
            return self.err(path, "the document gives an unknown type '%s'" % ty)
        if not ok[ty]:
            self.err(path, "%r is not a %s" % (v, ty))
        return None

    def spec(self, table):
        """a table's members, with the blocks it includes"""
        spec = dict(self.tables[table])
        for name in spec.pop("", []):
            spec.update(self.spec(("block", name)))
        return spec

    def members(self, path, obj, table):
        if table not in self.tables:
            return self.err(path, "no table for %s `%s` in the document" % table)
        spec = self.spec(table)
        for k, v in obj.items():
            if k not in spec:
                self.err(path, "member '%s' not in the %s `%s` table" % ((k,) + table))
                continue
            self.value((path + "." if path else "") + k, v, spec[k][0])
        for k, (ty, opt) in spec.items():
            if not opt and k not in obj:
                self.err(path, "member '%s' (%s) missing from %s `%s`" % ((k, ty) + table))
        if table in (("block", "residuals"), ("block", "sky_track")):
            self.decimation(path, obj)
        return None

    def decimation(self, path, obj):
        """a series block's subset: index increasing within points_total,
        decimated exactly when it holds fewer, every array one per index"""
        idx, total = obj.get("index"), obj.get("points_total")
        if not isinstance(idx, list) or not isinstance(total, int):
            return
        if any(not isinstance(i, int) for i in idx):
            return
        if idx != sorted(set(idx)) or (idx and (idx[0] < 0 or idx[-1] >= total)):
            self.err(path, "index not increasing within [0, points_total)")
        if obj.get("decimated") != (len(idx) < total):
            self.err(path, "decimated %r with %d of %d points" % (obj.get("decimated"), len(idx),
                                                                    total))
        arrays = [(k, v) for k, v in obj.items() if isinstance(v, list) and k != "index"]
        arrays += [(k + "." + k2, v2) for k, v in obj.items() if isinstance(v, dict)
                   for k2, v2 in v.items() if isinstance(v2, list)]
        for k, v in arrays:
            if len(v) != len(idx):
                self.err(path, "%s has %d entries, index %d" % (k, len(v), len(idx)))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    tables, version = parse_doc(argv[1])
    args, bad = argv[2:], 0
    for arg in args:
        path, _, kind = arg.partition("=")
        doc = json.load(open(path))
        c = Checker(tables, path)
        if not isinstance(doc, dict):
            c.err("", "not a JSON object")
        elif doc.get("schema") != version:
            c.err("schema", "%r, want %r" % (doc.get("schema"), version))
        elif list(doc)[:2] != ["schema", "kind"]:
            c.err("", "the first two members are %s, want schema, kind" % list(doc)[:2])
        elif kind and doc["kind"] != kind:
            c.err("kind", "%r, want %r" % (doc["kind"], kind))
        else:
            c.members("", doc, ("document", doc["kind"]))
        for e in c.errors:
            print(e)
        bad += len(c.errors)
        print("%s: %s, kind %s: %s" % (path, version, doc.get("kind") if isinstance(doc, dict)
                                       else "?", "conforms" if not c.errors else
                                       "%d errors" % len(c.errors)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
