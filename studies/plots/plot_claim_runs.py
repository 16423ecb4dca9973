#!/usr/bin/python3
"""Draws the figures of the paper's control claims (issue #19; `opspace paper` calls it).

  /usr/bin/python3 studies/plots/plot_claim_runs.py <paper folder>/scenarios

Reads the runs the claims wrote (trajectory.csv and manifest.json in tracking/, singularity/,
dextrous/, dextrous_uncoordinated/, augmented/, force/, force_still/, force_undecoupled/,
force_still_undecoupled/, two_rate_*/) and writes one figure per claim into that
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
  force        the normal force of the sweep with and without decoupling and of the still press;
               |f_z - f_z(still)| with the 0.05 N bound and the 0.5 N the comparison must reach;
               |tau_j| / effort_j of the sweep
  two_rate     the position error against time at every parameter rate (1e-3 m bound at
               100 Hz); the excess worst error against the parameter period, log-log, with a
               slope-1 line; |tau_j| / effort_j at 100 Hz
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
from figure_files import save_figure  # noqa: E402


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
    save_figure(fig, folder, name, dpi=110)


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


def force(folder):
    sweep, m = load(os.path.join(folder, "force"))
    still, _ = load(os.path.join(folder, "force_still"))
    none, _ = load(os.path.join(folder, "force_undecoupled"))
    still_none, _ = load(os.path.join(folder, "force_still_undecoupled"))
    k = min(len(sweep["t"]), len(still["t"]), len(none["t"]), len(still_none["t"]))
    t = sweep["t"][:k]
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8.5), sharex=True)
    axes[0].plot(t, still["fz"][:k], lw=2.2, color="0.75", label="standing still (radius 0), with decoupling")
    axes[0].plot(t, sweep["fz"][:k], lw=1.0, label="sweeping, with decoupling")
    axes[0].plot(t, none["fz"][:k], lw=1.0, label="sweeping, without decoupling")
    axes[0].set_ylabel(r"normal force $f_z$ (N)")
    axes[0].set_title("Claim 15 (eq. 16): the Panda presses the table while it sweeps an 8 cm circle in 0.8 s", fontsize=10)
    axes[0].legend(fontsize=8)
    axes[1].semilogy(t, positive(sweep["fz"][:k] - still["fz"][:k]), lw=1.0, label="with decoupling")
    axes[1].semilogy(t, positive(none["fz"][:k] - still_none["fz"][:k]), lw=1.0, label="without decoupling (against its own still press)")
    bound_line(axes[1], t, t[0], 0.05, "bound 0.05 N (with decoupling)")
    axes[1].plot([t[0], t[-1]], [0.5, 0.5], color="tab:orange", ls=":", lw=1.0, label="0.5 N: the comparison must reach it")
    axes[1].set_ylabel(r"$|f_z - f_z^{still}|$ (N)")
    axes[1].set_ylim(bottom=1e-6)
    axes[1].legend(fontsize=8)
    effort_panel(axes[2], sweep, m, "drive torques of the sweep with decoupling")
    save(fig, folder, "force")


def two_rate(folder):
    runs = []
    for name in sorted(os.listdir(folder)):
        if name.startswith("two_rate_") and os.path.isfile(os.path.join(folder, name, "trajectory.csv")):
            run, m = load(os.path.join(folder, name))
            rate = m["controller"]["parameter_rate_hz"]
            runs.append((rate if rate > 0 else math.inf, run, m))
    runs.sort(key=lambda r: -r[0])
    if not runs or runs[0][0] != math.inf:
        fail(folder + ": no single-rate two-rate run")

    def err(run):
        return np.sqrt(run["ctrl_e_x"] ** 2 + run["ctrl_e_y"] ** 2 + run["ctrl_e_z"] ** 2)

    fig, axes = plt.subplots(3, 1, figsize=(7.5, 9.0))
    for rate, run, _ in runs:
        axes[0].semilogy(run["t"], positive(err(run)), lw=1.0, label="single rate" if rate == math.inf else "%g Hz" % rate)
    bound_line(axes[0], runs[0][1]["t"], 1.0, 1e-3, "bound 1e-3 m at 100 Hz (from t = 1 s)")
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("position error (m)")
    axes[0].set_ylim(bottom=1e-7)
    axes[0].set_title("Claim 16 (Fig. 4): the Panda's circle, servo 1 kHz, parameters at lower rates", fontsize=10)
    axes[0].legend(fontsize=7, ncol=3)
    worst0 = err(runs[0][1])[runs[0][1]["t"] >= 1.0].max()
    periods, excess = [], []
    for rate, run, _ in runs[1:]:
        if rate >= 1000:
            continue
        periods.append(1e3 / rate)
        excess.append(err(run)[run["t"] >= 1.0].max() - worst0)
    periods, excess = np.array(periods), np.array(excess)
    axes[1].loglog(periods, positive(excess), "o-", label=r"$\max|e(T_p)| - \max|e_{single}|$ after the ramp")
    if len(periods):
        ref = excess[np.argmin(np.abs(periods - 10.0))] * periods / 10.0
        axes[1].loglog(periods, ref, "k:", lw=1.0, label="slope 1 (first order in $T_p$)")
    axes[1].set_xticks(periods)
    axes[1].set_xticklabels(["%g" % p for p in periods])
    axes[1].minorticks_off()
    axes[1].set_xlabel(r"parameter period $T_p$ (ms)")
    axes[1].set_ylabel("excess error (m)")
    axes[1].legend(fontsize=8)
    at100 = [r for r in runs if r[0] == 100.0]
    rate, run, m = at100[0] if at100 else runs[-1]
    effort_panel(axes[2], run, m, "drive torques at %g Hz" % rate)
    fig.tight_layout()
    save(fig, folder, "two_rate")


def main():
    if len(sys.argv) != 2:
        fail("usage: plot_claim_runs.py <paper folder>/scenarios")
    folder = sys.argv[1]
    if not os.path.isdir(folder):
        fail(folder + ": not a folder")
    for name, draw, needs in (("tracking", tracking, ["tracking"]), ("singularity", singularity, ["singularity"]),
                              ("dextrous", dextrous, ["dextrous", "dextrous_uncoordinated"]),
                              ("augmented", augmented, ["augmented"]),
                              ("force", force, ["force", "force_still", "force_undecoupled", "force_still_undecoupled"]),
                              ("two_rate", two_rate, ["two_rate_single"])):
        if all(os.path.isfile(os.path.join(folder, r, "trajectory.csv")) for r in needs):
            draw(folder)
        else:
            sys.stderr.write("plot_claim_runs: no run for " + name + "; skipped\n")


if __name__ == "__main__":
    main()
