#!/usr/bin/env python3
"""group_compare.py JOINT_JSON GROUP_JSON - what a neighbourhood solve
(selfcal-netd --group N) loses against the joint solve of the same passes
(both selfcal-netd --json): per radar and term estimated by both, the
difference of the values in the joint solve's sigmas and the ratio of the
sigmas (group / joint); terms estimated by one solve only are listed.
Prints a table and the extremes; exit 0 (a measurement, not a check)."""
import json
import sys

UNIT = {"R0": (1.0, "m"), "RS": (1e6, "ppm"), "KR": (1.0, ""), "DT": (1e3, "ms")}


def main():
    joint = {c["radar"]: c for c in json.load(open(sys.argv[1]))["corrections"]}
    group = {c["radar"]: c for c in json.load(open(sys.argv[2]))["corrections"]}
    dvs, ratios = [], []
    print("%-6s %-5s %14s %14s %8s %7s" % ("radar", "term", "joint", "group", "dv/sig", "ratio"))
    for r in sorted(joint):
        if r not in group:
            print("%-6s: no corrections from the group solve" % r)
            continue
        j, g = joint[r], group[r]
        for t, jt in j["terms"].items():
            gt = g["terms"][t]
            je, ge = jt["status"] == "estimated", gt["status"] == "estimated"
            if je != ge:
                print("%-6s %-5s estimated by one only (joint %s, group %s)"
                      % (r, t, jt["status"], gt["status"]))
                continue
            if not je:
                continue
            s, u = UNIT.get(t, (1e3, "mrad"))
            dv = (gt["value"] - jt["value"]) / jt["sigma"]
            ratio = gt["sigma"] / jt["sigma"]
            dvs.append((abs(dv), r, t))
            ratios.append((ratio, r, t))
            print("%-6s %-5s %14.6g %14.6g %+8.3f %7.3f %s" % (r, t, jt["value"] * s,
                  gt["value"] * s, dv, ratio, u))
        print("%-6s passes: joint %d of %d in %d radars, group %d of %d in %d radars"
              % (r, len(j["pass_ids"]), j["n_passes_total"], j["n_radars"],
                 len(g["pass_ids"]), g["n_passes_total"], g["n_radars"]))
    if dvs:
        dvs.sort()
        ratios.sort()
        med = ratios[len(ratios) // 2][0]
        print("largest |dv| %.3f joint sigma (%s %s); sigma ratio median %.3f, "
              "range %.3f (%s %s) .. %.3f (%s %s)"
              % (dvs[-1][0], dvs[-1][1], dvs[-1][2], med, ratios[0][0], ratios[0][1],
                 ratios[0][2], ratios[-1][0], ratios[-1][1], ratios[-1][2]))


if __name__ == "__main__":
    main()
