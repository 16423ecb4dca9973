#!/usr/bin/python3
"""Draws the paper report's reviewer figures that no study draws (issue #19; `opspace paper`
calls it).

  /usr/bin/python3 studies/plots/plot_paper_figures.py <paper folder>/figures

Reads what studies/opspace/studies/paper/figure_data.hpp writes and draws, each as .png and .svg:

  ellipses_arms.json -> ellipses_arms   the classic inertia-ellipse figure: the planar 2R and the
        PUMA 560 (its vertical plane) drawn at a few configurations, with the operational point's
        ellipse. The translational Lambda_v (kg) and, for the PUMA, the rotational Lambda_w
        (kg m^2) are drawn apart, each with its own scale key (an ellipse of semi-axis s sqrt(m)
        stands for the effective mass m along that axis; the key's circle is a round mass near the
        median of the largest ones). The PUMA's ellipsoids are cut by the arm's plane (x-z); the
        legend gives each configuration's smallest and largest eigenvalue.
  theorem3_ellipses.json -> theorem3_ellipses   Theorem 3 (eq. 33) on the two-arm carry: the
        translational ellipses of Lambda_L (the object alone), of each Lambda_i (each arm alone at
        the object's point) and of Lambda_+ (the closed chain, Simbody's constrained dynamics)
        side by side, one scale for all, with the sum Lambda_L + sum Lambda_i dashed over Lambda_+.

Uses Debian's python3-matplotlib (Agg) and python3-numpy.
"""

import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

from figure_files import save_figure  # noqa: E402


def fail(message):
    sys.stderr.write("plot_paper_figures: error: " + message + "\n")
    sys.exit(2)


def load(folder, name):
    path = os.path.join(folder, name + ".json")
    if not os.path.isfile(path):
        fail(path + ": missing")
    with open(path) as f:
        return json.load(f)


AXES = {"xy": (0, 1), "xz": (0, 2)}


def section(M, plane):
    """The ellipse of u^T M^-1 u = 1 (semi-axes sqrt of M's eigenvalues) cut by the plane: the 2 x 2
    block of M^-1 on the plane's axes; returns its semi-axes and the angle of the first (deg)."""
    M = np.array(M, dtype=float)
    i, j = AXES[plane]
    if plane == "xy" and abs(M[2, 2]) == 0.0:
        Q = np.linalg.inv(M[:2, :2])
    else:
        Q = np.linalg.inv(M)[np.ix_([i, j], [i, j])]
    w, V = np.linalg.eigh(Q)
    semi = 1.0 / np.sqrt(np.maximum(w, 1e-300))
    return semi, math.degrees(math.atan2(V[1, 0], V[0, 0]))


def draw_ellipse(ax, centre, semi, angle, scale, **kw):
    ax.add_patch(Ellipse(centre, 2 * scale * semi[0], 2 * scale * semi[1], angle=angle, fill=False, **kw))


def draw_segments(ax, segments, plane, **kw):
    i, j = AXES[plane]
    for a, b in segments:
        ax.plot([a[i], b[i]], [a[j], b[j]], **kw)


def key(ax, scale, value, label, where=(0.04, 0.04)):
    """A circle standing for `value` (kg or kg m^2) in the lower right corner of the axes, `where`
    (fractions of the axes) from its edges, labelled on its left."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    r = scale * math.sqrt(value)
    cx, cy = x1 - where[0] * (x1 - x0) - r, y0 + where[1] * (y1 - y0) + r
    ax.add_patch(Ellipse((cx, cy), 2 * r, 2 * r, fill=False, color="k", lw=1.2))
    ax.text(cx - r - 0.02 * (x1 - x0), cy, label, va="center", ha="right", fontsize=8)


def nice(value):
    """The largest of 1, 2, 5 x 10^k not above value."""
    k = math.floor(math.log10(value))
    for m in (5, 2, 1):
        if m * 10 ** k <= value:
            return m * 10 ** k
    return 10 ** k


def ellipses_arms(folder):
    data = load(folder, "ellipses_arms")
    robots = {r["name"]: r for r in data["robots"]}
    if "planar_2r" not in robots or "puma560" not in robots:
        fail("ellipses_arms.json: expected the planar_2r and puma560 entries")
    fig, axes = plt.subplots(1, 3, figsize=(16, 6.2))
    panels = [(axes[0], robots["planar_2r"], "Lambda_v", r"planar 2R: the tip's translational $\Lambda_v$", "kg"),
              (axes[1], robots["puma560"], "Lambda_v", r"PUMA 560: the wrist's translational $\Lambda_v$, x-z section", "kg"),
              (axes[2], robots["puma560"], "Lambda_w", r"PUMA 560: the wrist's rotational $\Lambda_\omega$, x-z section", "kg m$^2$")]
    for ax, robot, block, title, unit in panels:
        plane = robot["plane"]
        i, j = AXES[plane]
        dim = 2 if plane == "xy" else 3
        configs = [c for c in robot["configurations"] if c[block] is not None]
        colours = plt.cm.viridis(np.linspace(0.05, 0.85, len(configs)))
        pts = np.array([p for c in configs for s in c["segments"] for p in s])
        lo, hi = pts[:, [i, j]].min(axis=0), pts[:, [i, j]].max(axis=0)
        span = max(hi - lo)
        semis = [section(c[block], plane)[0].max() for c in configs]
        # One scale per panel: most ellipses about a fifth of the arm's span; the one nearest a
        # singularity may be cut at the panel's edge (its masses are in the legend).
        scale = 0.2 * span / np.percentile(semis, 70)
        largest = []
        for k, c in enumerate(configs):
            masses = np.linalg.eigvalsh(np.array(c[block])[:dim, :dim])
            largest.append(masses.max())
            q = c["q"]
            label = "%s: %.3g .. %.3g %s" % (
                "q = (%.2f, %.2f)" % (q[0], q[1]) if plane == "xy" else "q2, q3 = %.2f, %.2f" % (q[1], q[2]), masses.min(), masses.max(),
                unit)
            draw_segments(ax, c["segments"], plane, color=colours[k], lw=2.0, solid_capstyle="round")
            p = c["point"]
            ax.plot(p[i], p[j], "o", color=colours[k], ms=4, label=label)
            semi, angle = section(c[block], plane)
            draw_ellipse(ax, (p[i], p[j]), semi, angle, scale, color=colours[k], lw=1.4)
        ax.plot(0, 0, "ks", ms=6)
        margin = 0.35 * span
        ax.set_xlim(lo[0] - margin, hi[0] + margin)
        ax.set_ylim(lo[1] - margin, hi[1] + margin)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("%s (m)" % "xyz"[j])
        ax.set_title(title + " (" + unit + ")", fontsize=9.5)
        ax.legend(fontsize=6.5, loc="upper right", title="eigenvalues, smallest .. largest", title_fontsize=6.5)
        value = nice(float(np.median(largest)))
        key(ax, scale, value, "key: %g %s" % (value, unit))
    fig.suptitle("Inertia ellipses (paper section 4) at the operational point, the arms drawn: semi-axes proportional to the square "
                 "root of the effective mass (inertia) along them", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save_figure(fig, folder, "ellipses_arms")


def theorem3_ellipses(folder):
    d = load(folder, "theorem3_ellipses")
    point = d["point"]
    parts = [("$\\Lambda_L$ (object alone)", d["Lambda_L"])]
    parts += [("$\\Lambda_%d$ (arm %d alone)" % (k + 1, k + 1), L) for k, L in enumerate(d["Lambda_arms"])]
    parts += [("$\\Lambda_\\oplus$ (closed chain, Simbody)", d["Lambda_plus"])]

    def block(L):  # the translational block of the (x, y, theta) matrix, padded to 3 x 3
        M = np.zeros((3, 3))
        M[:2, :2] = np.array(L)[:2, :2]
        return M

    semis = [section(block(L), "xy") for _, L in parts]
    reach = max(max(abs(p[0]), abs(p[1])) for s in d["segments"] for p in s)
    scale = 0.18 * reach / max(s[0].max() for s in semis)
    fig, axes = plt.subplots(1, len(parts), figsize=(3.6 * len(parts), 4.4), sharex=True, sharey=True)
    for ax, (label, L), (semi, angle) in zip(axes, parts, semis):
        draw_segments(ax, d["segments"], "xy", color="0.6", lw=1.6)
        box = np.array(d["object_outline"])
        ax.plot(box[:, 0], box[:, 1], color="0.35", lw=1.0)
        draw_ellipse(ax, (point[0], point[1]), semi, angle, scale, color="tab:blue", lw=1.6)
        m = np.linalg.eigvalsh(np.array(L)[:2, :2])
        ax.set_title(label + "\nmasses %.3g, %.3g kg" % (m[0], m[1]), fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
    s_sum, a_sum = section(block(d["Lambda_sum"]), "xy")
    draw_ellipse(axes[-1], (point[0], point[1]), s_sum, a_sum, scale, color="tab:red", lw=1.2, ls="--")
    axes[-1].plot([], [], "r--", label="$\\Lambda_L + \\sum_i \\Lambda_i$ (rel. diff. %.1e)" % d["relative_difference"])
    axes[-1].legend(fontsize=7, loc="lower right")
    axes[0].set_ylabel("y (m)")
    key(axes[0], scale, 1.0, "key: 1 kg")
    fig.suptitle("Theorem 3 (eq. 33) on %s: the translational blocks (kg) of the parts and of the augmented object, one scale"
                 % d["system"], fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    save_figure(fig, folder, "theorem3_ellipses")


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_paper_figures.py <paper folder>/figures")
    folder = sys.argv[1]
    if not os.path.isdir(folder):
        fail(folder + ": not a folder")
    ellipses_arms(folder)
    theorem3_ellipses(folder)


if __name__ == "__main__":
    main()
