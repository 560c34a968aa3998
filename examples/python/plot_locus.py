"""Hunting locus of a case: limit-cycle amplitude versus speed, stable solid, unstable dashed,
the folds marked. Usage: python3 plot_locus.py CASE.ini [OUT.png]
Plotting needs matplotlib (Debian: python3-matplotlib); without it the locus is only printed."""
import sys

import numpy as np

import dfcont

case = dfcont.Case(sys.argv[1] if len(sys.argv) > 1 else "cases/wheelset_deadband.ini")
locus = case.hunting()
p = case.parameter
cols, unit = locus.columns, locus.column_units
vc = locus.results["nonlinear_critical_speed"]
print(f"nonlinear critical speed {vc:.6g} {locus.result_units['nonlinear_critical_speed']}")
for fold in (s for s in locus.special_points if s["kind"] == "fold"):
    print(f"fold at {p} = {fold['values'][p]:.6g} {unit[p]}, amplitude {fold['values']['amplitude']:.4g} {unit['amplitude']}")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)

regular = cols["label"] == ""
fig, ax = plt.subplots()
for b in np.unique(cols["branch"]):
    on = regular & (cols["branch"] == b)
    x, y, stable = cols[p][on], cols["amplitude"][on], cols["stable"][on] == 1
    for part, style in ((stable, "-"), (~stable, "--")):
        ax.plot(np.where(part, x, np.nan), np.where(part, y, np.nan), style, color="C0")
folds = cols["label"] == "fold"
ax.plot(cols[p][folds], cols["amplitude"][folds], "o", color="C3", label="fold")
ax.set_xlabel(f"{p} ({unit[p]})")
ax.set_ylabel(f"limit-cycle amplitude ({unit['amplitude']})")
ax.set_title(f"Hunting locus: {locus.model}")
ax.legend()
fig.savefig(sys.argv[2] if len(sys.argv) > 2 else "locus.png", dpi=150)
