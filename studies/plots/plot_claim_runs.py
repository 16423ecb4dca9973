#!/usr/bin/python3
"""Draws the figures of the paper's control claims (issue #19; `opspace paper` calls it).

  /usr/bin/python3 studies/plots/plot_claim_runs.py <paper folder>/scenarios

Reads the runs the claims wrote (trajectory.csv and manifest.json in tracking/, singularity/,
dextrous/, dextrous_uncoordinated/, augmented/) and writes one figure per claim into that
folder, each as <claim>.png and <claim>.svg (a temporary name, then a rename):

  tracking     the position error against time, log scale, with the 1e-4 m bound from t = 2 s;
               |tau_j| / effort_j of every joint against time, with the limit at 1
  singularity  the error orthogonal to the singular direction (1e-3 m bound), the torque step
               per tick (1 N m bound) and the elbow factor s (its sign change), against time;
               |tau_j| / effort_j
  dextrous     the task error with and without coordination, with the bound
               2 e_without(t) + 1e-4 m the claim applies; the mini's deviation from its target
               (1 = a joint limit away); |tau_j| / effort_j with coordination
  augmented    the object's tracking error (1e-4 bound from t = 1 s), the tension error
               (0.01 N bound from t = 0.5 s) and the welds' position error (1e-8 bound);
               |tau_j| / effort_j
A run that is missing is skipped with a note on stderr. Uses Debian's python3-matplotlib (Agg).
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(message):
    sys.stderr.write("plot_claim_runs: error: " + message + "\n")
    sys.exit(2)


def load(folder):
    path = os.path.join(folder, "trajectory.csv")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        fail(path + ": no samples")
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    with open(os.path.join(folder, "manifest.json")) as f:
        manifest = json.load(f)
    return {h: data[:, i] for i, h in enumerate(header)}, manifest


def save(fig, folder, name):
    for ext in ("png", "svg"):
        final = os.path.join(folder, name + "." + ext)
        tmp = os.path.join(folder, "." + name + ".tmp." + ext)
        fig.savefig(tmp, dpi=110 if ext == "png" else None, bbox_inches="tight")
        os.replace(tmp, final)
    plt.close(fig)


def positive(v, floor=1e-16):
    return np.maximum(np.abs(v), floor)


def effort_panel(ax, run, manifest, title):
    """|tau_j| / effort_j of every joint with a finite effort, and the limit at 1."""
    efforts = manifest.get("limits", {}).get("efforts", {})
    t = run["t"]
    drawn = 0
    for joint, effort in efforts.items():
        col = "tau_" + joint
        if col in run and effort > 0:
            ax.plot(t, np.abs(run[col]) / effort, lw=0.8, label=joint)
            drawn += 1
    ax.axhline(1.0, color="k", ls="--", lw=1.0, label="effort limit")
    lim = manifest.get("limits", {})
    ax.set_title(title + ": %d ticks clamped, %d past a limit" % (lim.get("saturated_ticks", 0), lim.get("past_limit_ticks", 0)),
                 fontsize=9)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$|\tau_j| / \tau_{j,\max}$")
    if drawn <= 9:
        ax.legend(fontsize=6, ncol=3, loc="upper right")


def bound_line(ax, t, t0, value, label):
    ax.plot([t0, t[-1]], [value, value], "r--", lw=1.0, label=label)


def tracking(folder):
    run, m = load(os.path.join(folder, "tracking"))
    t = run["t"]
    e = np.sqrt(run["ctrl_e_x"] ** 2 + run["ctrl_e_y"] ** 2 + run["ctrl_e_z"] ** 2)
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True)
    axes[0].semilogy(t, positive(e), lw=1.0, label=r"$|x_d - x|$")
    bound_line(axes[0], t, 2.0, 1e-4, "bound 1e-4 m (judged from t = 2 s)")
    axes[0].set_ylabel("position error (m)")
    axes[0].set_title("Claim 10 (eq. 15): the PUMA 560 tracks a 6-D circle", fontsize=10)
    axes[0].legend(fontsize=8)
    effort_panel(axes[1], run, m, "drive torques")
    save(fig, folder, "tracking")


def singularity(folder):
    run, m = load(os.path.join(folder, "singularity"))
    t = run["t"]
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9.0), sharex=True)
    axes[0].semilogy(t, positive(run["ctrl_e_perpendicular"]), lw=1.0, label="error orthogonal to the singular direction")
    bound_line(axes[0], t, t[0], 1e-3, "bound 1e-3 m")
    axes[0].set_ylabel("error (m)")
    axes[0].set_title("Claim 11 (section 5.3): the PUMA 560 crosses its elbow singularity", fontsize=10)
    axes[0].legend(fontsize=8)
    axes[1].plot(t, run["ctrl_peak_torque_step"], lw=1.0, label="largest torque step per tick so far")
    bound_line(axes[1], t, t[0], 1.0, "bound 1 N m")
    axes[1].set_ylabel(r"$\max |\Delta\tau|$ (N m)")
    axes[1].legend(fontsize=8)
    axes[2].plot(t, run["ctrl_s"], lw=1.0, label="elbow factor s")
    axes[2].axhline(0.0, color="k", lw=0.6)
    axes[2].set_ylabel("s")
    axes[2].legend(fontsize=8)
    effort_panel(axes[3], run, m, "drive torques")
    save(fig, folder, "singularity")


def dextrous(folder):
    w, mw = load(os.path.join(folder, "dextrous"))
    n, _ = load(os.path.join(folder, "dextrous_uncoordinated"))
    k = min(len(w["t"]), len(n["t"]))
    t = w["t"][:k]
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8.0), sharex=True)
    axes[0].semilogy(t, positive(w["ctrl_e_norm"][:k]), lw=1.0, label="with coordination")
    axes[0].semilogy(t, positive(n["ctrl_e_norm"][:k]), lw=1.0, label="without")
    axes[0].semilogy(t, 2.0 * np.abs(n["ctrl_e_norm"][:k]) + 1e-4, "r--", lw=1.0, label=r"bound $2 e_{without}(t) + 10^{-4}$ m")
    axes[0].set_ylabel("task error (m)")
    axes[0].set_title("Claim 12 (eqs. 30-32): dextrous coordination of the planar 3R-on-3R system", fontsize=10)
    axes[0].legend(fontsize=8)
    axes[1].plot(t, w["ctrl_mini_deviation"][:k], lw=1.0, label="with coordination")
    axes[1].plot(t, n["ctrl_mini_deviation"][:k], lw=1.0, label="without")
    axes[1].axhline(1.0, color="k", ls=":", lw=0.8)
    axes[1].set_ylabel(r"$\max_i |q_i - q_i^*|$ / half-range")
    axes[1].legend(fontsize=8)
    effort_panel(axes[2], w, mw, "drive torques with coordination")
    save(fig, folder, "dextrous")


def augmented(folder):
    run, m = load(os.path.join(folder, "augmented"))
    t = run["t"]
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9.0), sharex=True)
    axes[0].semilogy(t, positive(run["ctrl_e_norm"]), lw=1.0, label="object tracking error |e|")
    bound_line(axes[0], t, 1.0, 1e-4, "bound 1e-4 (from t = 1 s)")
    axes[0].set_ylabel("|e| (m, rad)")
    axes[0].set_title("Claim 13 (eq. 38): two planar arms carry the object on the closed chain", fontsize=10)
    axes[0].legend(fontsize=8)
    d = np.abs(run["ctrl_tension_measured"] - run["ctrl_tension_command"])
    axes[1].semilogy(t, positive(d), lw=1.0, label="|measured - commanded tension|")
    bound_line(axes[1], t, 0.5, 0.01, "bound 0.01 N (from t = 0.5 s)")
    axes[1].set_ylabel("tension error (N)")
    axes[1].legend(fontsize=8)
    axes[2].semilogy(t, positive(run["position_constraint_error"]), lw=1.0, label="weld position error")
    bound_line(axes[2], t, t[0], 1e-8, "bound 1e-8")
    axes[2].set_ylabel("constraint error")
    axes[2].legend(fontsize=8)
    effort_panel(axes[3], run, m, "drive torques")
    save(fig, folder, "augmented")


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_claim_runs.py <paper folder>/scenarios")
    folder = sys.argv[1]
    if not os.path.isdir(folder):
        fail(folder + ": not a folder")
    for name, draw, needs in (("tracking", tracking, ["tracking"]), ("singularity", singularity, ["singularity"]),
                              ("dextrous", dextrous, ["dextrous", "dextrous_uncoordinated"]),
                              ("augmented", augmented, ["augmented"])):
        if all(os.path.isfile(os.path.join(folder, r, "trajectory.csv")) for r in needs):
            draw(folder)
        else:
            sys.stderr.write("plot_claim_runs: no run for " + name + "; skipped\n")


if __name__ == "__main__":
    main()
