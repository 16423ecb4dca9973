#!/usr/bin/python3
"""Draws, for each claim of `opspace paper`, how close each of its judged checks came to its
tolerance, sample by sample (issue #19; `opspace paper` calls it).

  /usr/bin/python3 studies/plots/plot_claim_checks.py <paper folder>

Reads <paper folder>/checks.csv (claim, check, ratio = residual / tolerance of one judged
sample) and writes checks/<claim>.png and .svg:
one row per check, every sample as a dot at log10(ratio) with a little vertical jitter, the
median as a bar, and the tolerance (ratio 1) as a red line. A check holds when every dot is
left of the line. A ratio of 0 is drawn at the left edge; a non-finite one at the right edge, in
red. Uses Debian's python3-matplotlib (Agg) and python3-numpy.
"""

import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from figure_files import save_figure  # noqa: E402


def fail(message):
    sys.stderr.write("plot_claim_checks: error: " + message + "\n")
    sys.exit(2)


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_claim_checks.py <paper folder>")
    folder = sys.argv[1]
    path = os.path.join(folder, "checks.csv")
    if not os.path.isfile(path):
        fail(path + ": missing")
    claims = {}  # claim -> {check: [ratios]}, in file order
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != ["claim", "check", "ratio"]:
            fail(path + ": expected the header claim,check,ratio")
        for row in reader:
            claims.setdefault(row["claim"], {}).setdefault(row["check"], []).append(float(row["ratio"]))
    out = os.path.join(folder, "checks")
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(20261222)
    for claim, checks in claims.items():
        names = list(checks)
        finite = [r for v in checks.values() for r in v if math.isfinite(r) and r > 0]
        lo = math.floor(math.log10(min(finite))) - 1 if finite else -16
        hi = max(1, math.ceil(math.log10(max(finite))) + 1) if finite else 1
        fig, ax = plt.subplots(figsize=(7.5, 0.55 * len(names) + 1.6))
        for i, name in enumerate(names):
            v = np.array(checks[name])
            bad = ~np.isfinite(v)
            x = np.where(v > 0, np.log10(np.where(v > 0, v, 1.0)), lo)
            x = np.where(bad, hi, x)
            y = i + rng.uniform(-0.18, 0.18, size=len(v))
            ax.scatter(x[~bad], y[~bad], s=6, alpha=0.5, color="tab:blue")
            if bad.any():
                ax.scatter(x[bad], y[bad], s=10, color="red", marker="x")
            ok = v[np.isfinite(v)]
            if len(ok):
                med = np.median(ok)
                ax.plot([math.log10(med) if med > 0 else lo] * 2, [i - 0.3, i + 0.3], color="k", lw=1.5)
            held = np.all(np.isfinite(v)) and np.all(v <= 1.0)
            ax.text(hi + 0.1, i, "%d samples, %s" % (len(v), "holds" if held else "FAILS"), va="center", fontsize=7,
                    color="k" if held else "red")
        ax.axvline(0.0, color="red", ls="--", lw=1.0, label="tolerance (residual / tolerance = 1)")
        ax.set_yticks(range(len(names)))
        ax.set_yticklabels(names, fontsize=8)
        ax.set_xlim(lo - 0.3, hi + 0.3)
        ax.invert_yaxis()
        ax.set_xlabel(r"$\log_{10}$(residual / tolerance) per judged sample (median: black bar)")
        ax.set_title("claim '%s': how close each judged check came to its tolerance" % claim, fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
        save_figure(fig, out, claim, dpi=100)


if __name__ == "__main__":
    main()
