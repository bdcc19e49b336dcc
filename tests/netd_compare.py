#!/usr/bin/env python3
"""netd_compare.py CAMPAIGN_JSON NETD_JSON [TOL] - the network solver's
solution (selfcal-netd --json: each radar's corrections, SI) against
selfcal-campaign's multi-radar solve of the same passes (--json, report
units): every term estimated by both, value and sigma, within TOL (default
1e-6) of the campaign's sigma.  Prints the largest differences; exit 0
when every term is within, 1 otherwise."""
import json
import sys

SCALE = {"m": 1.0, "mrad": 1e3, "ppm": 1e6, "ms": 1e3, "": 1.0}


def main():
    camp = json.load(open(sys.argv[1]))
    net = json.load(open(sys.argv[2]))
    tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-6
    corr = {c["radar"]: c for c in net["corrections"]}
    worst_v = worst_s = 0.0
    n = 0
    bad = []
    for r in camp["radars"]:
        c = corr.get(r["name"])
        if c is None:
            bad.append("radar %s: no correction from selfcal-netd" % r["name"])
            continue
        for t in r["terms"]:
            nt = c["terms"][t["name"]]
            if t["estimated"] != (nt["status"] == "estimated"):
                bad.append("%s.%s: estimated by one solve only" % (r["name"], t["name"]))
                continue
            if not t["estimated"]:
                continue
            u = SCALE[t.get("unit", "")]
            dv = abs(nt["value"] * u - t["value"]) / t["sigma"]
            ds = abs(nt["sigma"] * u - t["sigma"]) / t["sigma"]
            worst_v, worst_s = max(worst_v, dv), max(worst_s, ds)
            n += 1
            if dv > tol or ds > tol:
                bad.append("%s.%s: value %.3g sigma, sigma %.3g relative apart"
                           % (r["name"], t["name"], dv, ds))
    print("netd_compare: %d terms, largest difference %.2e sigma (values), %.2e (sigmas), "
          "tolerance %g" % (n, worst_v, worst_s, tol))
    for b in bad:
        print("FAIL: " + b)
    return 1 if bad or n == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
