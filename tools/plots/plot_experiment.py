#!/usr/bin/python3
"""Plots of one experiment directory written by softjoint_experiment (build/experiments/NAME).

usage: /usr/bin/python3 tools/plots/plot_experiment.py DIR [DIR...]
Reads DIR/summary.json and the CSV logs, writes PNGs beside them. matplotlib with the Agg backend (no display).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) for r in rows] for k in rows[0].keys()} if rows else {}
    return cols


def angle_pressure_figure(log, title, out_png, t_from=0.0):
    """Angle (goal, truth, estimate) above, pressures (measured and desired, P_S) below."""
    t = log["t_s"]
    keep = [i for i, x in enumerate(t) if x >= t_from]
    pick = lambda k: [log[k][i] for i in keep]  # noqa: E731
    tt = pick("t_s")
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(10, 6))
    a1.plot(tt, pick("theta_goal_deg"), "k--", lw=1, label="goal")
    a1.plot(tt, pick("theta_deg"), "b", lw=1.2, label="theta (plant)")
    a1.plot(tt, pick("theta_est_deg"), "c", lw=0.8, alpha=0.7, label="theta (filter)")
    a1.set_ylabel("angle [deg]")
    a1.legend(loc="best", fontsize=8)
    a1.grid(alpha=0.3)
    a1.set_title(title)
    a2.plot(tt, pick("p0_kPa"), "r", lw=1, label="P0")
    a2.plot(tt, pick("p1_kPa"), "g", lw=1, label="P1")
    a2.plot(tt, pick("pd0_kPa"), "r:", lw=0.8, label="P_D0")
    a2.plot(tt, pick("pd1_kPa"), "g:", lw=0.8, label="P_D1")
    a2.plot(tt, pick("stiffness_pressure_kPa"), "k-.", lw=0.8, label="P_S")
    a2.set_ylabel("pressure [kPa]")
    a2.set_xlabel("t [s]")
    a2.legend(loc="best", fontsize=8, ncol=5)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def plot_table1(d, summary):
    for name in ("mpc4", "mpc2", "mpc4_paper_model"):
        path = os.path.join(d, f"table1_{name}.csv")
        if os.path.exists(path):
            s = summary.get(name, {})
            steps = s.get("steps")
            title = (f"Table I sequence, {name}: rise {s.get('rise_s')} s ({s.get('rise_reached')}/{steps} reached), "
                     f"settling {s.get('settling_s')} s ({s.get('settling_reached')}/{steps}), "
                     f"overshoot {s.get('overshoot_pct')} %")
            angle_pressure_figure(read_csv(path), title, os.path.join(d, f"table1_{name}.png"))
    # Bar chart beside the paper's numbers.
    metrics = [("rise_s", "90% rise [s]"), ("settling_s", "5% settling [s]"), ("overshoot_pct", "overshoot [%]")]
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    rows = [("paper mpc4", summary["paper"]["mpc4"]), ("paper mpc2", summary["paper"]["mpc2"])]
    rows += [(f"ours {n}", summary[n]) for n in ("mpc4", "mpc2", "mpc4_paper_model")
             if summary.get(n, {}).get("available")]
    reached_key = {"rise_s": "rise_reached", "settling_s": "settling_reached"}
    for ax, (key, label) in zip(axes, metrics):
        # A missing mean is drawn as a hatched "n/a" gap, never as a zero bar (a perfect score).
        names, vals, sds = [], [], []
        for r in rows:
            counts = ""
            if key in reached_key and reached_key[key] in r[1]:
                counts = f" ({r[1][reached_key[key]]}/{r[1].get('steps')})"
            names.append(r[0] + counts)
            vals.append(r[1].get(key))
            sds.append(r[1].get(key + "_sd") or 0.0)
        colors = ["0.6", "0.8", "b", "g", "c"][: len(rows)]
        for i, v in enumerate(vals):
            if v is None:
                ax.text(i, 0, "n/a", ha="center", va="bottom", fontsize=8)
            else:
                ax.bar(i, v, yerr=sds[i], color=colors[i])
        ax.set_xticks(range(len(rows)))
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        ax.set_title(label)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "table1_comparison.png"), dpi=110)
    plt.close(fig)


def plot_single(d, name, summary, key):
    path = os.path.join(d, f"{name}.csv")
    if os.path.exists(path):
        angle_pressure_figure(read_csv(path), f"{name}: {key} = {summary.get(key)}", os.path.join(d, f"{name}.png"))


def plot_stiffness(d, summary):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cmd = summary["stiffness_commanded_Nm_per_rad"]
    meas = [m if m is not None else float("nan") for m in summary["stiffness_measured_Nm_per_rad"]]
    ax.plot(cmd, cmd, "k--", lw=0.8, label="commanded")
    ax.plot(cmd, meas, "o-", label=f"measured ({summary.get('stiffness_measured_count')}/{len(cmd)} measured, "
                                   f"max error {summary.get('stiffness_error_max_pct')} %)")
    ax.set_xlabel("commanded stiffness [N m/rad]")
    ax.set_ylabel("K = d tau / d theta [N m/rad]")
    ax.set_title("Commanded against measured stiffness (pressures held, one hysteresis branch)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "stiffness.png"), dpi=110)
    plt.close(fig)


def plot_tracking(d, summary):
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    f = summary["frequency_Hz"]
    a1.plot(f, summary["rms_error_deg"], "o-")
    a1.set_ylabel("RMS error [deg]")
    a1.grid(alpha=0.3)
    a1.set_title("Sine tracking, +-20 deg")
    a2.plot(f, summary["phase_lag_deg"], "o-")
    a2.set_ylabel("phase lag [deg]")
    a2.set_xlabel("frequency [Hz]")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tracking.png"), dpi=110)
    plt.close(fig)
    for fn in sorted(os.listdir(d)):
        if fn.startswith("tracking_") and fn.endswith(".csv"):
            angle_pressure_figure(read_csv(os.path.join(d, fn)), fn[:-4], os.path.join(d, fn[:-4] + ".png"))


def plot_montecarlo(d, summary):
    errs = summary["max_error_after_settle_deg"]
    lat = summary["latency_ms"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.scatter(lat, errs)
    ax.axhline(2.0, color="r", ls="--", label="target 2 deg")
    ax.set_xlabel("sensor-to-controller latency [ms]")
    ax.set_ylabel("max error after reaching [deg]")
    ax.set_title(f"Monte Carlo: {summary['passed']} of {summary['runs']} pass (seed {summary['seed']})")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "montecarlo.png"), dpi=110)
    plt.close(fig)


def main(dirs):
    for d in dirs:
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        name = summary["experiment"]
        if name == "table1":
            plot_table1(d, summary)
        elif name == "fig6":
            plot_single(d, "fig6", summary, "max_error_deg")
        elif name in ("fig7", "fig8"):
            plot_single(d, name, summary, "max_error_after_settle_deg")
        elif name == "stiffness":
            plot_stiffness(d, summary)
        elif name == "disturbance":
            plot_single(d, "disturbance", summary, "step")
        elif name == "tracking":
            plot_tracking(d, summary)
        elif name == "montecarlo":
            plot_montecarlo(d, summary)
        print(f"plots written to {d}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1:]))
