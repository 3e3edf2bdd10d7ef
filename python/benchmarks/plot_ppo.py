"""The figure of the learning benchmark: PPO's evaluation curves of both modes (from the
``eval.csv`` of ``train_ppo.py``) beside the reference policy on the same seeds, and the
Markdown table of the final figures.

    python python/benchmarks/plot_ppo.py runs/act runs/set --out docs/images/ppo.png

The first directory is the actuator-mode run, the second the setpoint-mode run.
"""

import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load(run):
    with open(os.path.join(run, "eval.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) for r in rows] for k in rows[0]}
    with open(os.path.join(run, "reference.json")) as f:
        ref = json.load(f)
    final = None
    path = os.path.join(run, "final.json")
    if os.path.exists(path):
        with open(path) as f:
            final = json.load(f)
    return cols, ref, final


def panel(ax, steps, y, ref, label, ref_label, limit=None, percent=False):
    k = 100.0 if percent else 1.0
    ax.plot(steps, [k * v for v in y], "o-", ms=3, label="PPO")
    ax.axhline(k * ref, color="k", ls="--", lw=1, label=ref_label)
    if limit is not None:
        ax.axhline(k * limit, color="tab:red", ls=":", lw=1, label="criterion")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def table(act, st):
    """The Markdown table of the final evaluations (20 episodes each) and the references."""
    (ca, ra, fa), (cs, rs, fs) = act, st
    last_a = {k: v[-1] for k, v in ca.items()}
    last_s = {k: v[-1] for k, v in cs.items()}
    lines = [
        "| mode | policy | steps | reach the time limit | station error (m) | "
        "force error, last 2 s (mean / worst) | return (mean) |",
        "|---|---|---|---|---|---|---|",
    ]

    def row(mode, name, steps, e):
        lines.append(
            f"| {mode} | {name} | {steps} | {round(20 * e['time_limit_share'])}/20 | "
            f"{e['station_error_m']:.3f} | {100 * e['force_error_ss']:.1f} % / "
            f"{100 * e['force_error_ss_worst']:.1f} % | {e['return_mean']:.1f} |"
        )

    row("actuators", "PPO", f"{int(last_a['timesteps']):,}", last_a)
    row("actuators", "constant hover command", "—", ra)
    row("setpoint", "PPO", f"{int(last_s['timesteps']):,}", last_s)
    row("setpoint", "scripted (privileged)", "—", rs)
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("actuators")
    p.add_argument("setpoint")
    p.add_argument("--out", default="ppo.png")
    a = p.parse_args()
    act, st = load(a.actuators), load(a.setpoint)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    (ca, ra, _), (cs, rs, _) = act, st
    ma, ms = [s / 1e6 for s in ca["timesteps"]], [s / 1e6 for s in cs["timesteps"]]
    panel(axes[0, 0], ma, ca["time_limit_share"], ra["time_limit_share"],
          "episodes reaching the time limit [%]", "hover command", 0.9, percent=True)
    axes[0, 0].set_title("actuator mode")
    panel(axes[1, 0], ma, ca["station_error_m"], ra["station_error_m"],
          "mean station error [m]", "hover command", 0.1)
    axes[1, 0].set_yscale("log")
    panel(axes[0, 1], ms, cs["return_mean"], rs["return_mean"], "mean return", "scripted")
    axes[0, 1].set_title("setpoint mode")
    panel(axes[1, 1], ms, cs["force_error_ss"], rs["force_error_ss"],
          "force error, last 2 s [% of F_d]", "scripted", 0.02, percent=True)
    axes[1, 1].set_yscale("log")
    for ax in axes[1]:
        ax.set_xlabel("PPO steps [millions]")
    fig.suptitle("SB3 PPO, default hyperparameters, 8 environments; 20 evaluation episodes")
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(f"wrote {a.out}")
    print(table(act, st))


if __name__ == "__main__":
    main()
