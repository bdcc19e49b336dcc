#!/usr/bin/env python3
"""make_campaign_passes.py - cut selfcal-sim files of several satellites
into one file per pass, in the order a radar would track them.

usage: make_campaign_passes.py OUTDIR TARGET=FILE.csv ...

Each FILE.csv is one satellite's selfcal-sim output over days (several
passes, separated by gaps).  Every pass becomes OUTDIR/pNNN.csv with the
file's header lines (its '# pass_N' lines dropped).  A radar tracks one
satellite at a time: a pass that starts before the previous kept one ended
(plus 60 s) is dropped.  Prints one line per kept pass: "PATH TARGET
START_UTC SAMPLES", in time order.  Not a test: a helper of
sh_selfcald_campaign.sh.
"""
import os
import sys
from datetime import datetime


def utc(s):
    return datetime.strptime(s.rstrip("Z")[:26], "%Y-%m-%dT%H:%M:%S.%f")


def passes(path):
    head, cols, cur, out, last = [], None, [], [], None
    for line in open(path):
        if line.startswith("#"):
            if not line.startswith("# pass_"):
                head.append(line)
            continue
        if cols is None:
            cols = line
            continue
        t = utc(line.split(",", 1)[0])
        if last is not None and (t - last).total_seconds() > 60 and cur:
            out.append(cur)
            cur = []
        cur.append((t, line))
        last = t
    if cur:
        out.append(cur)
    return head, cols, out


def main():
    outdir, specs = sys.argv[1], sys.argv[2:]
    all_p = []
    for spec in specs:
        target, path = spec.split("=", 1)
        head, cols, ps = passes(path)
        for p in ps:
            all_p.append((p[0][0], p[-1][0], int(target), head, cols, p))
    all_p.sort(key=lambda x: x[0])
    kept, end = [], None
    for p in all_p:
        if end is not None and (p[0] - end).total_seconds() < 60:
            continue
        kept.append(p)
        end = p[1]
    for i, (t0, _, target, head, cols, rows) in enumerate(kept):
        name = os.path.join(outdir, "p%03d.csv" % (i + 1))
        with open(name, "w") as f:
            f.writelines(head)
            f.write("# target: %d\n" % target)
            f.write(cols)
            f.writelines(r[1] for r in rows)
        print(name, target, t0.isoformat() + "Z", len(rows))


main()
