#!/usr/bin/python3
"""Draws the plot of a finished study run folder (issue #9; `opspace study run` calls it).

  /usr/bin/python3 studies/plots/plot_study.py notebooks-data/<study>/<run-id>

The spec's [study] plot names the figure:
  eigenvalues  histograms of log10 of each eigenvalue of Lambda, and cond(Lambda) against
               sigma_min(J)
  ellipses     the translational inertia ellipses (planar tasks) or the ellipsoids'
               cross-sections in a plane of the base frame (3-D tasks; [study] plot_plane =
               "x-y", "x-z" (default) or "y-z"), drawn at the operational point over the
               workspace; semi-axes proportional to the square root of the effective mass
  anisotropy   the effective-mass anisotropy m_max / m_min against sigma_min / sigma_max of J
  margins      Theorem 2's relative margins: a histogram per eigenvalue and the worst
  mass-ratio   Theorem 2's worst margin (minimum, median, maximum over the configurations)
               against the mini mass scale
  theorem1     Theorem 1's eq. 20 residual of Jbar, J+ and DLS against cond(Lambda)
  theorem3     Theorem 3's relative Lambda, mu and p differences (additive against Simbody's
               constrained dynamics) against cond(Lambda_+), per grasp width
Each figure is written as <study>.png and <study>.svg, atomically (a temporary name, then a
rename). Uses Debian's python3-matplotlib (Agg backend) and python3-numpy.
"""

import csv
import math
import os
import sys
import textwrap
import tomllib

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse
from figure_files import save_figure  # noqa: E402


def fail(message):
    sys.stderr.write("plot_study: error: " + message + "\n")
    sys.exit(2)


def load(folder):
    with open(os.path.join(folder, "spec.toml"), "rb") as f:
        spec = tomllib.load(f)
    with open(os.path.join(folder, "samples.csv"), newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        fail(folder + "/samples.csv: no samples")
    header = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return spec, {name: data[:, i] for i, name in enumerate(header)}


def save(fig, folder, stem):
    save_figure(fig, folder, stem, dpi=120, tight=False)


def wrap(text):
    return "\n".join(textwrap.wrap(text, 80))


def numbered(cols, stem):
    k = 1
    out = []
    while "%s%d" % (stem, k) in cols:
        out.append("%s%d" % (stem, k))
        k += 1
    return out


def plot_eigenvalues(spec, c, ax_title):
    lam = numbered(c, "lambda_")
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for name in lam:
        v = c[name][np.isfinite(c[name])]
        ax[0].hist(np.log10(v), bins=60, histtype="step", label=r"$\lambda_{%s}$" % name.replace("lambda_", ""))
    ax[0].set_xlabel(r"$\log_{10}$ eigenvalue of $\Lambda$ (kg along translations, kg m$^2$ along rotations)")
    ax[0].set_ylabel("samples")
    ax[0].legend(fontsize=7)
    ax[0].set_title(wrap(ax_title), fontsize=9)
    if "cond_lambda" in c and "sigma_min_J" in c:
        ok = np.isfinite(c["cond_lambda"])
        ax[1].loglog(c["sigma_min_J"][ok], c["cond_lambda"][ok], ".", ms=1.5, alpha=0.5)
        ax[1].set_xlabel(r"$\sigma_{\min}(J)$")
        ax[1].set_ylabel(r"cond($\Lambda$)")
        ax[1].set_title("conditioning against the distance to singularity", fontsize=9)
    fig.tight_layout()
    return fig


def plot_ellipses(spec, c, title):
    axes = numbered(c, "axis_")
    d = len([a for a in c if a.startswith("axis_") and a.endswith("_mass")])
    x, y, z = c["x"], c["y"], c["z"]
    planar = d == 2
    plane = spec["study"].get("plot_plane", "x-y" if planar else "x-z")
    if planar and plane != "x-y":
        fail("plot_plane %s: a planar task's ellipses lie in the x-y plane" % plane)
    idx = {"x-y": [0, 1], "x-z": [0, 2], "y-z": [1, 2]}[plane]
    coords = (x, y, z)
    horiz, vert = coords[idx[0]], coords[idx[1]]
    n = len(x)
    span = max(np.ptp(horiz), np.ptp(vert))
    spacing = span / max(1.0, math.sqrt(n))
    # The ellipse of each sample: Q = sum_k d_k d_k^T / s_k^2 with s_k = sqrt(m_k); for 3-D the
    # cross-section of the ellipsoid u^T Q u = 1 by the chosen plane.
    semis = []
    for i in range(n):
        Q = np.zeros((3, 3))
        for k in range(1, d + 1):
            m = c["axis_%d_mass" % k][i]
            v = np.array([c["axis_%d_x" % k][i], c["axis_%d_y" % k][i], c["axis_%d_z" % k][i]])
            Q += np.outer(v, v) / (math.sqrt(m) ** 2 if np.isfinite(m) else np.inf)
        Q2 = Q[np.ix_(idx, idx)]
        w, V = np.linalg.eigh(Q2)
        w = np.maximum(w, 1e-300)
        semis.append((1 / np.sqrt(w), V))
    # One scale for the whole map, set by the 90th percentile of the largest semi-axis, so that
    # the few ellipses near a singularity do not shrink all the others; those are clipped to the
    # grid spacing (drawn dashed).
    reference = np.percentile([s[0].max() for s in semis], 90)
    scale = 0.45 * spacing / reference
    fig, ax = plt.subplots(figsize=(8, 7))
    for i in range(n):
        s, V = semis[i]
        clipped = scale * s.max() > 0.9 * spacing
        a = np.minimum(scale * s, 0.9 * spacing)
        angle = math.degrees(math.atan2(V[1, 0], V[0, 0]))
        ax.add_patch(Ellipse((horiz[i], vert[i]), 2 * a[0], 2 * a[1], angle=angle, fill=False, lw=0.8,
                             color="tab:red" if clipped else "tab:blue", ls="--" if clipped else "-"))
    colour = c.get("sigma_ratio_J", c.get("cond_lambda"))
    sc = ax.scatter(horiz, vert, c=np.log10(np.maximum(colour, 1e-16)), s=6, cmap="viridis", zorder=3)
    fig.colorbar(sc, ax=ax, label=r"$\log_{10}\,\sigma_{\min}/\sigma_{\max}$ of $J$" if "sigma_ratio_J" in c else r"$\log_{10}$ cond($\Lambda$)")
    ax.set_aspect("equal")
    ax.set_xlabel("%s (m)" % plane[0])
    ax.set_ylabel("%s (m)" % plane[2])
    ax.set_title(wrap(title) + "\nsemi-axes proportional to sqrt(effective mass); red dashed: clipped", fontsize=9)
    fig.tight_layout()
    return fig


def plot_anisotropy(spec, c, title):
    ok = np.isfinite(c["mass_anisotropy"])
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.loglog(c["sigma_ratio_J"][ok], c["mass_anisotropy"][ok], ".", ms=1.5, alpha=0.5, label="samples")
    # The anisotropy claim's law: the singular mass grows like sigma_min^-2 (a slope of -2 here),
    # drawn through the samples' median near sigma ratio 1e-2.
    near = ok & (np.abs(np.log10(np.maximum(c["sigma_ratio_J"], 1e-300)) + 2) < 0.25)
    if near.any():
        x = np.logspace(math.log10(c["sigma_ratio_J"][ok].min()), math.log10(c["sigma_ratio_J"][ok].max()), 20)
        ax.loglog(x, np.median(c["mass_anisotropy"][near]) * (x / 1e-2) ** -2.0, "k--", lw=1.0, label="slope $-2$")
        ax.legend(fontsize=8)
    ax.set_xlabel(r"$\sigma_{\min}/\sigma_{\max}$ of $J$ (distance to singularity)")
    ax.set_ylabel(r"effective-mass anisotropy $m_{\max}/m_{\min}$")
    ax.set_title(wrap(title), fontsize=9)
    fig.tight_layout()
    return fig


def plot_margins(spec, c, title):
    """Theorem 2, eq. 29 per k (k = 1: the largest eigenvalue of Lambda, as the analysis numbers
    them): one panel per k with the histogram of the relative margin 1 - lambda_k(Lambda_o) /
    lambda_k(Lambda_m(o)) on a log axis (eq. 29 holds where it is >= 0; a violation would be a
    negative margin, counted in the panel), and the worst margin per sample with the k it came from."""
    margins = numbered(c, "relative_margin_")
    m = len(margins)
    fig, ax = plt.subplots(1, m + 1, figsize=(4.2 * (m + 1), 4.3))
    for k, name in enumerate(margins, start=1):
        v = c[name][np.isfinite(c[name])]
        negative = int((v < 0).sum())
        pos = v[v > 0]
        lo = math.floor(math.log10(pos.min())) if len(pos) else -8
        bins = np.logspace(lo, 0, 50)
        ax[k - 1].hist(np.clip(pos, 10.0 ** lo, 1.0), bins=bins, color="C%d" % (k - 1))
        ax[k - 1].set_xscale("log")
        ax[k - 1].set_xlabel(r"$1 - \lambda_%d(\Lambda_o) / \lambda_%d(\Lambda_{m(o)})$" % (k, k))
        ax[k - 1].set_title("k = %d%s: %d of %d samples below 0 (violations)%s" %
                            (k, " (the largest)" if k == 1 else " (the smallest)" if k == m else "", negative, len(v),
                             "" if (v == 0).sum() == 0 else "; %d exactly 0" % int((v == 0).sum())), fontsize=8.5)
    ax[0].set_ylabel("samples")
    worst = c["worst_margin"]
    wk = c["worst_k"] if "worst_k" in c else np.zeros_like(worst)
    pos = worst[worst > 0]
    lo = math.floor(math.log10(pos.min())) if len(pos) else -8
    bins = np.logspace(lo, 0, 50)
    for k in range(1, m + 1):
        sel = (wk == k) & (worst > 0)
        ax[m].hist(np.clip(worst[sel], 10.0 ** lo, 1.0), bins=bins, histtype="step", lw=1.5, color="C%d" % (k - 1),
                   label="worst at k = %d (%d samples)" % (k, int((wk == k).sum())))
    ax[m].set_xscale("log")
    held = int(c["holds"].sum())
    ax[m].set_title("worst margin per sample; eq. 29 holds in %d of %d" % (held, len(c["holds"])), fontsize=8.5)
    ax[m].set_xlabel(r"$\min_k$ relative margin")
    ax[m].legend(fontsize=7)
    fig.suptitle(wrap(title) + r"; eq. 29: $\lambda_k(\Lambda_o) \leq \lambda_k(\Lambda_{m(o)})$, eigenvalues numbered from the largest",
                 fontsize=9.5)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig


def plot_mass_ratio(spec, c, title):
    scales = np.unique(c["param_mini_mass_scale"])
    lo, med, hi = [], [], []
    for s in scales:
        w = c["worst_margin"][c["param_mini_mass_scale"] == s]
        lo.append(w.min())
        med.append(np.median(w))
        hi.append(w.max())
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.semilogx(scales, med, "o-", label="median over configurations")
    ax.fill_between(scales, lo, hi, alpha=0.25, label="min .. max")
    ax.set_xlabel("mini mass scale (x the shipped mini's masses and inertias)")
    ax.set_ylabel("worst relative margin of eq. 29")
    ax.set_title(wrap(title), fontsize=9)
    ax.legend()
    fig.tight_layout()
    return fig


def plot_theorem1(spec, c, title):
    ok = c["singular"] == 0
    fig, ax = plt.subplots(figsize=(7, 5))
    for col, label in (("eq20_jbar", "Jbar (dynamically consistent)"), ("eq20_pseudo_inverse", "J+ (pseudo-inverse)"),
                       ("eq20_damped", "damped least squares")):
        ax.loglog(c["cond_lambda"][ok], np.maximum(c[col][ok], 1e-17), ".", ms=2, label=label)
    if "tolerance" in c and ok.any():  # the tolerance Jbar's residual is judged against ("passed")
        order = np.argsort(c["cond_lambda"][ok])
        ax.loglog(c["cond_lambda"][ok][order], c["tolerance"][ok][order], "r--", lw=1.0, label="tolerance (Jbar)")
    ax.set_xlabel(r"cond($\Lambda$)")
    ax.set_ylabel(r"eq. 20 residual $\|J A^{-1}(I - J^T J^{\sharp T})\| \,/\, \|J A^{-1}\|$")
    ax.set_title(wrap(title) + "\nTheorem 1 holds at %d of %d samples" % (int(c["passed"].sum()), int(ok.sum())), fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_theorem3(spec, c, title):
    ok = c["reached"] == 1
    widths = np.unique(c["param_grasp_width"]) if "param_grasp_width" in c else [None]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for w in widths:
        sel = ok if w is None else ok & (c["param_grasp_width"] == w)
        label = "all" if w is None else "grasp width x%g" % w
        worst = np.maximum(np.maximum(c["lambda_error"][sel], c["mu_error"][sel]), c["p_error"][sel])
        ax[0].loglog(c["cond_lambda_plus"][sel], np.maximum(worst, 1e-17), ".", ms=3, label=label)
    if "tolerance" in c and ok.any():  # the tolerance each sample was judged against
        order = np.argsort(c["cond_lambda_plus"][ok])
        ax[0].loglog(c["cond_lambda_plus"][ok][order], c["tolerance"][ok][order], "r--", lw=1.0, label="tolerance")
    ax[0].set_xlabel(r"cond($\Lambda_\oplus$)")
    ax[0].set_ylabel(r"largest relative difference ($\Lambda$, $\mu$, $p$)")
    ax[0].legend(fontsize=7)
    ax[0].set_title(wrap(title), fontsize=9)
    if widths[0] is not None:
        med = [np.median(c["cond_lambda_plus"][ok & (c["param_grasp_width"] == w)]) for w in widths]
        ax[1].plot(widths, med, "o-")
        ax[1].set_xlabel("grasp width (x the shipped grasp distance)")
        ax[1].set_ylabel(r"median cond($\Lambda_\oplus$)")
    held = int(c["holds"].sum())
    ax[1].set_title("Theorem 3 holds at %d of %d reached poses (%d unreachable)" % (held, int(ok.sum()), int((~ok).sum())),
                    fontsize=9)
    fig.tight_layout()
    return fig


def main():
    plt.switch_backend("Agg")  # no display; the notebooks import this module with their own backend
    if len(sys.argv) != 2:
        fail("usage: plot_study.py RUN_FOLDER")
    folder = sys.argv[1]
    if not os.path.isfile(os.path.join(folder, "samples.csv")):
        fail(folder + ": no samples.csv (not a finished study run)")
    spec, c = load(folder)
    study = spec["study"]
    kind = study.get("plot", "")
    draw = {"eigenvalues": plot_eigenvalues, "ellipses": plot_ellipses, "anisotropy": plot_anisotropy,
            "margins": plot_margins, "mass-ratio": plot_mass_ratio, "theorem1": plot_theorem1,
            "theorem3": plot_theorem3}.get(kind)
    if draw is None:
        fail("%s: unknown plot '%s'" % (folder, kind))
    save(draw(spec, c, study.get("description", study["name"])), folder, study["name"])


if __name__ == "__main__":
    main()
