#!/usr/bin/python3
"""Runs one of the issue-#5 studies with `opspace simulate`, then writes a summary CSV, plots
(PNG) and a manifest into notebooks-data/<study>/<run-id>/ (or --out).

  track-circle   scenario (a): PUMA tracking a circle (eq. 15); position and orientation
                 errors against time, and the ideal unit-mass transient for reference
  null-space     scenario (c): the Panda's posture task through Jbar, J+ and DLS; the task
                 error each one causes
  model-error    scenario (d): tracking error against the mass-estimate error, -30 % .. +30 %
  press-slide    scenario (b): the Panda pressing a table (force step 10 -> 20 N) while it
                 slides, with and without dynamic decoupling; force against time
  singular-sweep issue #6: the effective mass along the singular direction and the inertia
                 orthogonal to it, swept through the PUMA's wrist and elbow singularities and
                 the Panda's elbow singularity (wrist-point task)
  macro-mini     issue #7: Theorem 2 margin sweeps of the shipped macro/mini systems
                 (`opspace theorem2 --samples N`, default 100000 per system; histograms of the
                 relative margins per eigenvalue), and the dextrous-coordination scenarios run
                 with and without coordination (mini excursion, time at the limits, saturation
                 events, tracking error, effective inertia along the path)
  multi-arm      issue #8: the augmented-object controller on the real closed chains
                 (dual_planar_carry with the minimum-effort and the equal split,
                 three_planar_carry, also with a 30 % heavy estimate with and without the
                 tension integral, panda_pair_carry): tracking error against the unit-mass
                 response of eq. 39, transmitted-tension error, weld (constraint) error,
                 actuator effort
  singular-crossing issue #6: the crossing scenarios (PUMA wrist line, PUMA elbow stretch,
                 Panda elbow stretch) under the paper's method and the three usual fixes
                 (naive inverse, damped least squares, truncation): peak torque, peak torque
                 rate, error orthogonal to the singular direction, completion

Uses Debian's python3-matplotlib (Agg backend, no display). The simulations' own run folders
(trajectory.csv + manifest.json) are kept under runs/ inside the study folder.

  /usr/bin/python3 studies/plots/run_study.py null-space [--opspace build/studies/opspace]
      [--out DIR] [--duration S]
"""

import argparse
import csv
import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIOS = os.path.join(os.path.dirname(HERE), "scenarios")


def fail(message):
    sys.stderr.write("run_study: error: " + message + "\n")
    sys.exit(2)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(path + ": no rows")
    return rows


def norm3(row, keys):
    return math.sqrt(sum(float(row[k]) ** 2 for k in keys))


POS = ["ctrl_e_x", "ctrl_e_y", "ctrl_e_z"]
ROT = ["ctrl_e_rx", "ctrl_e_ry", "ctrl_e_rz"]


class Study:
    def __init__(self, args, name):
        self.args = args
        self.name = name
        stamp = datetime.datetime.utcnow().strftime("%Y-%m-%dT%H-%M-%SZ")
        self.final = args.out or os.path.join("notebooks-data", name, stamp)
        if os.path.exists(self.final):
            fail("--out: '%s' already exists" % self.final)
        self.staging = self.final + ".partial"
        shutil.rmtree(self.staging, ignore_errors=True)
        os.makedirs(os.path.join(self.staging, "runs"))
        self.runs = []

    def simulate(self, scenario, label, extra, allow_incomplete=False):
        """The run's trajectory rows; with allow_incomplete, a run that the simulation ended
        early (exit 1: an integrator or controller failure, manifest complete = false) is kept
        and reported instead of failing the study."""
        out = os.path.join(self.staging, "runs", label)
        cmd = [self.args.opspace, "simulate", os.path.join(SCENARIOS, scenario), "--out", out, "--quiet"] + extra
        if self.args.duration:
            cmd += ["--duration", str(self.args.duration)]
        sys.stderr.write("run_study: %s\n" % " ".join(cmd))
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0 and not (allow_incomplete and done.returncode == 1):
            shutil.rmtree(self.staging, ignore_errors=True)
            fail("%s failed (exit %d): %s" % (" ".join(cmd), done.returncode, done.stderr.strip()))
        self.runs.append({"label": label, "command": cmd, "exit": done.returncode})
        return read_csv(os.path.join(out, "trajectory.csv"))

    def run_manifest(self, label):
        with open(os.path.join(self.staging, "runs", label, "manifest.json")) as f:
            return json.load(f)

    def finish(self, summary_header, summary_rows, figures):
        with open(os.path.join(self.staging, "summary.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(summary_header)
            for r in summary_rows:
                w.writerow(r)
        manifest = {
            "study": self.name,
            "created_utc": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
            "runs": self.runs,
            "outputs": ["summary.csv"] + figures,
            "duration_override": self.args.duration,
        }
        with open(os.path.join(self.staging, "manifest.json"), "w") as f:
            json.dump(manifest, f, indent=2)
        os.rename(self.staging, self.final)
        print("wrote %s (summary.csv, %s, manifest.json, runs/)" % (self.final, ", ".join(figures)))


def track_circle(args):
    st = Study(args, "track_circle")
    rows = st.simulate("puma_track_circle.toml", "jbar", [])
    t = [float(r["t"]) for r in rows]
    ep = [norm3(r, POS) for r in rows]
    er = [norm3(r, ROT) for r in rows]
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax[0].semilogy(t[1:], ep[1:])
    ax[0].set_ylabel("|position error| (m)")
    ax[1].semilogy(t[1:], er[1:])
    ax[1].set_ylabel("|orientation error| (rad)")
    ax[1].set_xlabel("t (s)")
    ax[0].set_title("PUMA 560 tracking a 5 cm circle (operational-space control, 1 kHz)")
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "tracking_error.png"), dpi=120)
    half = len(rows) // 2
    summary = [["max", max(ep[1:]), max(er[1:])], ["second_half_max", max(ep[half:]), max(er[half:])]]
    st.finish(["statistic", "position_error_m", "orientation_error_rad"], summary, ["tracking_error.png"])


def null_space(args):
    st = Study(args, "null_space")
    fig, ax = plt.subplots(figsize=(7, 4))
    summary = []
    for ns in ["dynamically-consistent", "pseudo-inverse", "damped-least-squares"]:
        rows = st.simulate("panda_posture_null_space.toml", ns, ["--null-space", ns])
        t = [float(r["t"]) for r in rows]
        ep = [max(norm3(r, POS), 1e-16) for r in rows]
        ax.semilogy(t, ep, label=ns)
        summary.append([ns, max(ep), max(float(r["ctrl_null_space_torque"]) for r in rows)])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|end-effector position error| (m)")
    ax.set_title("Posture task in the null space: Jbar vs J+ vs DLS (Panda)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "null_space_leak.png"), dpi=120)
    st.finish(["null_space", "max_position_error_m", "max_null_space_torque_Nm"], summary, ["null_space_leak.png"])


def model_error(args):
    st = Study(args, "model_error")
    summary = []
    for pct in [-30, -20, -10, 0, 10, 20, 30]:
        scale = 1.0 + pct / 100.0
        rows = st.simulate("puma_track_circle.toml", "mass_%+d" % pct, ["--estimate-mass-scale", repr(scale)])
        half = len(rows) // 2
        late = [norm3(r, POS) for r in rows[half:]]
        rms = math.sqrt(sum(x * x for x in late) / len(late))
        summary.append([pct, scale, rms, max(late)])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy([s[0] for s in summary], [max(s[2], 1e-16) for s in summary], "o-")
    ax.set_xlabel("mass and inertia estimate error (%)")
    ax.set_ylabel("RMS position error, second half (m)")
    ax.set_title("Tracking error against model error (PUMA 560, circle)")
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "model_error.png"), dpi=120)
    st.finish(["mass_error_percent", "mass_scale", "rms_position_error_m", "max_position_error_m"], summary,
              ["model_error.png"])


def press_slide(args):
    st = Study(args, "press_slide")
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    summary = []
    for d in ["full", "none"]:
        rows = st.simulate("panda_press_slide.toml", "decoupling_" + d, ["--decoupling", d])
        t = [float(r["t"]) for r in rows]
        fz = [float(r["fz"]) for r in rows]
        et = [math.hypot(float(r["ctrl_e_x"]), float(r["ctrl_e_y"])) for r in rows]
        ax[0].plot(t, fz, label="decoupling " + d)
        ax[1].semilogy(t, [max(e, 1e-12) for e in et], label="decoupling " + d)
        for lo, hi, target in [(1.0, 1.5, 10.0), (2.5, 3.0, 20.0)]:
            w = [f for tt, f in zip(t, fz) if lo <= tt <= hi]
            if w:
                summary.append([d, lo, hi, target, sum(w) / len(w), max(w) - min(w)])
    ax[0].set_ylabel("contact force f_z (N)")
    ax[0].legend()
    ax[1].set_ylabel("|tangential position error| (m)")
    ax[1].set_xlabel("t (s)")
    ax[0].set_title("Force step while sliding (Panda, eqs. 11-16)")
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "press_slide.png"), dpi=120)
    st.finish(["decoupling", "t_from", "t_to", "target_N", "mean_force_N", "ripple_peak_to_peak_N"], summary,
              ["press_slide.png"])


def singular_sweep(args):
    st = Study(args, "singular_sweep")
    q = "0.3,-0.6,0.9,0.4,0.7,-0.2"
    elbow = math.atan2(-0.4331, 0.0203) + math.pi
    panda_elbow = math.atan2(-0.0825 * 0.7, 0.316 * 0.384 - 0.0825 ** 2)
    panda = ["panda", "--tip", "panda_link5", "--task", "position", "--q", "0,-0.785,0,-1.5,0,1.571,0.785"]
    puma = ["puma560", "--tip", "link6", "--q", q]
    sweeps = [("PUMA wrist", "puma_wrist", puma, "joint5", -0.3, 0.3), ("PUMA elbow", "puma_elbow", puma, "joint3", elbow - 0.3, elbow + 0.3),
              ("Panda elbow (wrist point)", "panda_elbow", panda, "panda_joint4", panda_elbow - 0.3, panda_elbow + 0.3)]
    fig, ax = plt.subplots(2, 3, figsize=(14, 6), sharex="col")
    summary = []
    for col, (title, name, robot, joint, lo, hi) in enumerate(sweeps):
        out = os.path.join(st.staging, "runs", name)
        cmd = [args.opspace, "singularities"] + robot + ["--sweep-joint", joint,
               "--from", repr(lo), "--to", repr(hi), "--steps", "241", "--out", out]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            shutil.rmtree(st.staging, ignore_errors=True)
            fail("%s failed: %s" % (" ".join(cmd), done.stderr.strip()))
        st.runs.append({"label": name, "command": cmd})
        rows = read_csv(os.path.join(out, "singularity_sweep.csv"))
        x = [float(r["q_sweep"]) for r in rows]
        m = [float(r["m_singular"]) if r["m_singular"] else float("inf") for r in rows]
        ax[0][col].semilogy(x, [min(v, 1e15) for v in m])
        ax[0][col].set_title("%s singularity\nswept: %s" % (title, joint))
        ax[0][col].set_ylabel("effective mass along u")
        perp = [k for k in rows[0].keys() if k.startswith("lambda_perp_")]
        for k in perp:
            ax[1][col].semilogy(x, [float(r[k]) for r in rows], label=k)
        ax[1][col].set_ylabel("eigenvalues of the orthogonal inertia")
        ax[1][col].set_xlabel("%s (rad)" % joint)
        finite = [v for v in m if v != float("inf")]
        summary.append([name, joint, max(finite), min(m), len(m) - len(finite)])
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "singular_inertia.png"), dpi=120)
    st.finish(["singularity", "joint", "max_finite_effective_mass", "min_effective_mass", "points_exactly_singular"],
              summary, ["singular_inertia.png"])


def singular_crossing(args):
    st = Study(args, "singular_crossing")
    scenarios = [("puma_wrist_line", "PUMA: line through the wrist singularity"),
                 ("puma_elbow_stretch", "PUMA: elbow stretched to the boundary and back"),
                 ("panda_elbow_stretch", "Panda: wrist point through the elbow singularity")]
    strategies = ["consistent", "naive", "dls", "truncation"]
    fig, ax = plt.subplots(3, len(scenarios), figsize=(15, 9), sharex="col")
    header = ["scenario", "strategy", "completed", "t_end_s", "peak_torque_Nm", "peak_torque_rate_Nm_per_s",
              "peak_transition_step_Nm", "peak_error_orthogonal", "min_abs_s", "final_s", "neighbourhood_events",
              "failure"]
    summary = []
    for col, (scenario, title) in enumerate(scenarios):
        for strategy in strategies:
            label = "%s_%s" % (scenario, strategy)
            rows = st.simulate(scenario + ".toml", label, ["--strategy", strategy], allow_incomplete=True)
            m = st.run_manifest(label)
            servo_rate = m["controller"]["servo_rate_hz"]
            t = [float(r["t"]) for r in rows]
            tau_cols = [k for k in rows[0].keys() if k.startswith("tau_")]
            tau = [max(abs(float(r[k])) for k in tau_cols) for r in rows]
            s_vals = [float(r["ctrl_s"]) for r in rows]
            perp = [float(r["ctrl_e_perpendicular"]) for r in rows]
            ax[0][col].semilogy(t, [max(v, 1e-3) for v in tau], label=strategy)
            ax[1][col].plot(t, s_vals, label=strategy)
            ax[2][col].semilogy(t, [max(v, 1e-9) for v in perp], label=strategy)
            sm = m["summary"]
            summary.append([scenario, strategy, m["complete"], m["t_end"], sm["peak_torque"],
                            sm["peak_torque_step"] * servo_rate, sm["peak_transition_step"],
                            sm["peak_perpendicular_error"], min(abs(v) for v in s_vals), s_vals[-1],
                            len(m["neighbourhood_events"]), m["failure"] or ""])
        eta = m["controller"]["eta"]
        ax[1][col].axhspan(-eta, eta, color="0.9")
        ax[0][col].set_title(title, fontsize=10)
        ax[0][col].set_ylabel("max |joint torque| (N m)")
        ax[1][col].set_ylabel("s (grey: D_s, |s| <= eta)")
        ax[2][col].set_ylabel("error orthogonal to u")
        ax[2][col].set_xlabel("t (s)")
        ax[0][col].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "singular_crossing.png"), dpi=120)
    st.finish(header, summary, ["singular_crossing.png"])


def macro_mini(args):
    st = Study(args, "macro_mini")
    # (1) Theorem 2 sweeps.
    out = os.path.join(st.staging, "runs", "theorem2")
    cmd = [args.opspace, "theorem2", "--samples", str(args.samples), "--quiet", "--out", out]
    sys.stderr.write("run_study: %s\n" % " ".join(cmd))
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        shutil.rmtree(st.staging, ignore_errors=True)
        fail("%s failed (exit %d): %s" % (" ".join(cmd), done.returncode, done.stderr.strip()))
    st.runs.append({"label": "theorem2", "command": cmd, "exit": 0})
    sweep = read_csv(os.path.join(out, "summary.csv"))
    fig, ax = plt.subplots(1, len(sweep), figsize=(4 * len(sweep), 3.6))
    for col, row in enumerate(sweep):
        name = row["system"]
        rows = read_csv(os.path.join(out, "theorem2_%s.csv" % name))
        ks = [k for k in rows[0].keys() if k.startswith("relative_margin_")]
        bins = [10 ** (e / 4.0) for e in range(-64, 1)]
        for k in ks:
            vals = [max(float(r[k]), 1e-16) for r in rows]
            ax[col].hist(vals, bins=bins, histtype="step", label="k = " + k.rsplit("_", 1)[1])
        ax[col].set_xscale("log")
        ax[col].set_title("%s (%s samples)" % (name, row["samples"]), fontsize=9)
        ax[col].set_xlabel("1 - lambda_k(combined) / lambda_k(mini)")
        ax[col].legend(fontsize=7)
    ax[0].set_ylabel("configurations")
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "theorem2_margins.png"), dpi=120)
    # (2) Coordination, with and without.
    scenarios = [("planar_macro_mini_circle", "planar 3R on 3R, 0.6 m circle"),
                 ("puma_mini_wrist_circle", "PUMA + spatial 3R mini, 0.2 m circle")]
    fig2, ax2 = plt.subplots(3, len(scenarios), figsize=(12, 9), sharex="col")
    header = ["scenario", "coordination", "completed", "mini_excursion_max", "mini_excursion_end",
              "time_at_limits_s", "saturation_events", "tracking_error_max_after_1s", "m_eff_combined_mean",
              "m_eff_mini_mean"]
    shutil.copy(os.path.join(out, "summary.csv"), os.path.join(st.staging, "theorem2_summary.csv"))
    summary = []
    for col, (scenario, title) in enumerate(scenarios):
        for label, extra in (("with", []), ("without", ["--k-dextrous", "0", "--k-limit", "0"])):
            rows = st.simulate(scenario + ".toml", "%s_%s" % (scenario, label), extra)
            m = st.run_manifest("%s_%s" % (scenario, label))
            t = [float(r["t"]) for r in rows]
            dev = [float(r["ctrl_mini_deviation"]) for r in rows]
            err = [float(r["ctrl_e_norm"]) for r in rows]
            mc = [float(r["ctrl_m_eff_combined"]) for r in rows]
            mm = [float(r["ctrl_m_eff_mini"]) for r in rows]
            dt = t[1] - t[0] if len(t) > 1 else 0.0
            at_limit = sum(dt for d in dev if d >= 1.0)
            events = sum(1 for a, b in zip(dev, dev[1:]) if a < 1.0 <= b)
            late = [e for tt, e in zip(t, err) if tt >= min(1.0, t[-1] / 2)]
            summary.append([scenario, label, m["complete"], max(dev), dev[-1], at_limit, events, max(late),
                            sum(mc) / len(mc), sum(mm) / len(mm)])
            ax2[0][col].plot(t, dev, label=label + " coordination")
            ax2[1][col].semilogy(t[1:], [max(e, 1e-12) for e in err[1:]], label=label)
            ax2[2][col].plot(t, mc, label="combined (" + label + ")")
            if label == "with":
                ax2[2][col].plot(t, mm, "--", label="mini alone")
        ax2[0][col].axhline(1.0, color="0.5", lw=0.8)
        ax2[0][col].set_title(title, fontsize=10)
        ax2[0][col].set_ylabel("mini deviation / half-range (1 = at a limit)")
        ax2[1][col].set_ylabel("|task error|")
        ax2[2][col].set_ylabel("effective mass along v_d")
        ax2[2][col].set_xlabel("t (s)")
        for a in ax2[:, col]:
            a.legend(fontsize=7)
    fig2.tight_layout()
    fig2.savefig(os.path.join(st.staging, "dextrous_coordination.png"), dpi=120)
    st.finish(header, summary, ["theorem2_summary.csv", "theorem2_margins.png", "dextrous_coordination.png"])


def multi_arm(args):
    st = Study(args, "multi_arm")
    # (scenario, label, CLI overrides); the wrong-model pair shows the internal-force regulation.
    runs = [("dual_planar_carry", "minimum-effort", []),
            ("dual_planar_carry", "equal", ["--split", "equal"]),
            ("three_planar_carry", "minimum-effort", []),
            ("three_planar_carry", "30% heavy estimate, feed-forward squeeze",
             ["--estimate-mass-scale", "1.3", "--tension-ki", "0"]),
            ("three_planar_carry", "30% heavy estimate, tension integral",
             ["--estimate-mass-scale", "1.3", "--tension-ki", "50"]),
            ("panda_pair_carry", "minimum-effort", [])]
    fig, ax = plt.subplots(4, 1, figsize=(8, 11), sharex=True)
    header = ["scenario", "case", "completed", "max_error_after_1s", "final_error", "max_eq39_deviation",
              "max_tension_error_after_0.5s", "max_weld_error", "mean_effort"]
    summary = []
    for k, (scenario, case, extra) in enumerate(runs):
        with open(os.path.join(SCENARIOS, scenario + ".toml")) as f:
            text = f.read()
        label = "%s_%d" % (scenario, k)
        rows = st.simulate(scenario + ".toml", label, extra)
        m = st.run_manifest(label)
        t = [float(r["t"]) for r in rows]
        err = [float(r["ctrl_e_norm"]) for r in rows]
        weld = [float(r["position_constraint_error"]) for r in rows]
        effort = [float(r["ctrl_effort"]) for r in rows]
        squeeze = float(re.search(r"squeeze = ([0-9.eE+-]+)", text).group(1))
        tension_err = [abs(float(r["ctrl_tension_measured"]) - squeeze) for r in rows]
        # eq. 39 with kp = w^2, kv = 2w and a circle that starts at rest with speed v0:
        # e(t) = v0 t exp(-w t) (critically damped, e(0) = 0, de/dt(0) = v0).
        kp = float(re.search(r"kp = ([0-9.eE+-]+)", text).group(1))
        radius = float(re.search(r"radius = ([0-9.eE+-]+)", text).group(1))
        period = float(re.search(r"period = ([0-9.eE+-]+)", text).group(1))
        amp = re.search(r"amplitude = ([0-9.eE+-]+)", text)
        amplitude = float(amp.group(1)) if amp else 0.0
        w = math.sqrt(kp)
        v0 = 2 * math.pi * math.hypot(radius, amplitude) / period  # |[v; w]| of the start (m, rad)
        ideal = [v0 * tt * math.exp(-w * tt) for tt in t]
        late = [e for tt, e in zip(t, err) if tt >= min(1.0, t[-1] / 2)]
        late_tension = [e for tt, e in zip(t, tension_err) if tt >= min(0.5, t[-1] / 2)]
        name = "%s (%s)" % (scenario, case)
        ax[0].semilogy(t[1:], [max(e, 1e-12) for e in err[1:]], label=name)
        ax[1].semilogy(t[1:], [max(e, 1e-9) for e in tension_err[1:]], label=name)
        ax[2].semilogy(t[1:], [max(e, 1e-16) for e in weld[1:]], label=name)
        ax[3].plot(t, effort, label=name)
        summary.append([scenario, case, m["complete"], max(late), err[-1],
                        max(abs(e - i) for e, i in zip(err, ideal)), max(late_tension), max(weld),
                        sum(effort) / len(effort)])
    ax[0].semilogy([tt for tt in t[1:]], [max(v0 * tt * math.exp(-w * tt), 1e-12) for tt in t[1:]], "k--",
                   label="eq. 39 unit mass (last scenario's v0)")
    ax[0].set_ylabel("|task error|")
    ax[1].set_ylabel("|transmitted tension - squeeze| (N)")
    ax[2].set_ylabel("weld position error")
    ax[3].set_ylabel("sum |Gamma_i|^2")
    ax[3].set_xlabel("t (s)")
    for a in ax:
        a.legend(fontsize=6)
    ax[0].set_title("augmented-object control on the real closed chains (eq. 38)")
    fig.tight_layout()
    fig.savefig(os.path.join(st.staging, "multi_arm.png"), dpi=120)
    st.finish(header, summary, ["multi_arm.png"])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", choices=["track-circle", "null-space", "model-error", "press-slide", "singular-sweep",
                                     "singular-crossing", "macro-mini", "multi-arm"])
    p.add_argument("--opspace", default=os.path.join("build", "studies", "opspace"))
    p.add_argument("--out", default="")
    p.add_argument("--duration", type=float, default=0.0)
    p.add_argument("--samples", type=int, default=100000, help="macro-mini: Theorem 2 samples per system")
    args = p.parse_args()
    if not os.access(args.opspace, os.X_OK):
        fail("--opspace: '%s' is not an executable (build first)" % args.opspace)
    if args.duration < 0 or (args.duration != args.duration):
        fail("--duration must be positive")
    if args.samples < 1:
        fail("--samples must be positive")
    {"track-circle": track_circle, "null-space": null_space, "model-error": model_error,
     "press-slide": press_slide, "singular-sweep": singular_sweep, "singular-crossing": singular_crossing,
     "macro-mini": macro_mini, "multi-arm": multi_arm}[args.study](args)


if __name__ == "__main__":
    main()
