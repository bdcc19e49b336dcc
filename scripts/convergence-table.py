#!/usr/bin/env python3
"""convergence-table.py - docs/convergence-grid.md from the output of
`build/tests/test_convergence_grid table`: one row per pass geometry and
mode, the iterations of each bias set (r = refused as too low, with the
estimator's reason; - = no pass in this geometry).

usage: build/tests/test_convergence_grid table | scripts/convergence-table.py > docs/convergence-grid.md
"""
import re
import sys

BIASES = ["0 / 0 / 0", "210 / 11 / -21", "+2k / +50 / +50", "+2k / +50 / -50",
          "+2k / -50 / +50", "+2k / -50 / -50", "-2k / +50 / +50", "-2k / +50 / -50",
          "-2k / -50 / +50", "-2k / -50 / -50"]
LINE = re.compile(r"^(lat .*?(?:no refr|refr\+pipeline)) +\( *([\d.]+)\)  bias +(\S+) +(\S+) +(\S+): "
                  r"st +(-?\d+) it +(\d+)")
NOPASS = re.compile(r"^(lat .*?(?:no refr|refr\+pipeline)) *: no pass")

rows, order = {}, []
for line in sys.stdin:
    m = LINE.match(line)
    if m:
        geo = re.sub(r" +", " ", m.group(1)).strip()
        if geo not in rows:
            rows[geo] = {"el": m.group(2), "it": []}
            order.append(geo)
        st, it = int(m.group(6)), int(m.group(7))
        rows[geo]["it"].append(str(it) if st >= 0 else "r")
        continue
    m = NOPASS.match(line)
    if m:
        geo = re.sub(r" +", " ", m.group(1)).strip()
        rows[geo] = {"el": "-", "it": ["-"] * len(BIASES)}
        order.append(geo)

print("# Convergence grid: iterations per case\n")
print("Made by `build/tests/test_convergence_grid table | scripts/convergence-table.py`;")
print("what the grid is and how it is checked: [convergence.md](convergence.md).")
print("Columns: the biases R0 m / A0 mrad / E0 mrad added to the same noisy pass;")
print("each cell the iterations of both stages (the most of any pipeline round),")
print("`r` refused as too low (highest elevation below 15 deg), `-` no pass.\n")
print("| station, orbit, pass, wanted max el, data | max el | " + " | ".join(BIASES) + " |")
print("|" + "---|" * (2 + len(BIASES)))
for geo in order:
    r = rows[geo]
    cells = r["it"] + [""] * (len(BIASES) - len(r["it"]))
    print("| %s | %s | %s |" % (geo, r["el"], " | ".join(cells)))
