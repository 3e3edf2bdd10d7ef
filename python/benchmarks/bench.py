"""Speed of the Python package: single-environment step(), the vector environment, and
muav.simulate against the command-line program, as ranges over rounds.

Each round times every figure once (each the best of three runs). Writes
python/benchmarks/results/python_figures.json (--out), the figures of docs/performance.md's
Python section: the machine, its load average before and after, and each figure's range over
the rounds with the rounds' values.

    python python/benchmarks/bench.py [--cli target/release/muav] [--envs 256] [--rounds 5]
"""

import argparse
import json
import os
import pathlib
import subprocess
import tempfile
import time

import numpy as np

import muav
from muav.envs import WallContactEnv, WallContactVectorEnv

from cli_figures import significant, write_rounds


def best_of(repeats, f):
    """The fastest of `repeats` wall-clock timings of f() (s)."""
    return timed(repeats, f)[0]


def timed(repeats, f):
    """The fastest of `repeats` runs of f(): (wall-clock s, CPU s of the whole process, all
    threads). On a machine shared with other work the CPU time tells what the code costs."""
    out = []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        out.append((time.perf_counter() - t0, time.process_time() - c0))
    return min(out)


def single_env(steps, mode):
    env = WallContactEnv(action_mode=mode)
    env.reset(seed=0)
    a = np.zeros(env.action_space.shape, dtype=np.float32)
    if mode == "setpoint":
        a[:] = [-0.2, -0.5]  # tip reference 0.094 m, force reference 1 N: contact, held
    else:
        a[:4] = -0.555  # near hover thrust

    def run():
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()

    wall, cpu = timed(3, run)
    return steps / wall, steps / cpu


def vector_env(n, steps, mode):
    env = WallContactVectorEnv(num_envs=n, action_mode=mode)
    env.reset(seed=0)
    a = np.tile(np.array([-0.2, -0.5] if mode == "setpoint" else [-0.555] * 4 + [0.0],
                         dtype=np.float32), (n, 1))

    def run():
        for _ in range(steps):
            env.step(a)

    wall, cpu = timed(3, run)
    return n * steps / wall, n * steps / cpu


REALISM = dict(
    observation_noise={"attitude": 0.005, "position": 0.005, "gyro": 0.02, "velocity": 0.02,
                       "joint": 0.005, "joint_rate": 0.02, "force": 0.05},
    observation_bias_walk={"attitude": 0.002, "gyro": 0.01, "force": 0.02},
    observation_delay=1,
    action_delay=1,
    motor_time_constant=0.03,
    randomize={"vehicle_mass": (0.9, 1.1), "vehicle_inertia": (0.9, 1.1), "arm_mass": (0.8, 1.2),
               "k_t": (0.95, 1.05), "k_q": (0.9, 1.1), "motor_time_constant": (0.7, 1.3)},
)


def vector_env_realism(n, steps):
    """Actuator mode with every realism option on, random actions (precomputed, uniform in
    [-1, 1]), so that episodes end and reset as in early training."""
    env = WallContactVectorEnv(num_envs=n, action_mode="actuators", copy=False, **REALISM)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)

    def run():
        for a in actions:
            env.step(a)

    wall, cpu = timed(3, run)
    return n * steps / wall, n * steps / cpu


def simulate_vs_cli(cli):
    sc = muav.Scenario.builtin("force-tracking")
    py = best_of(5, lambda: muav.simulate(sc))
    inner = min(muav.simulate(sc).summary["wall_time_s"] for _ in range(5))
    with tempfile.TemporaryDirectory() as d:
        args = [cli, "simulate", "--scenario", "force-tracking", "--no-plots", "--no-report", "--out", d]
        c = best_of(5, lambda: subprocess.run(args, check=True, capture_output=True))
        cli_inner = []
        for _ in range(5):
            subprocess.run(args, check=True, capture_output=True)
            with open(os.path.join(d, "summary.json")) as f:
                cli_inner.append(json.load(f)["wall_time_s"])
    return py, c, inner, min(cli_inner)


def one_round(a):
    """Every figure once: a dict of this round's values."""
    fig = {}
    figures = [
        ("single_setpoint", lambda: single_env(a.steps, "setpoint")),
        ("single_actuators", lambda: single_env(a.steps, "actuators")),
        ("vector_setpoint", lambda: vector_env(a.envs, 200, "setpoint")),
        ("vector_actuators", lambda: vector_env(a.envs, 200, "actuators")),
        ("vector_realism", lambda: vector_env_realism(a.envs, 200)),
        ("vector_realism_64", lambda: vector_env_realism(64, 200)),
    ]
    for key, f in figures:
        wall, cpu = f()
        fig[key + "_steps_per_s"] = wall
        fig[key + "_steps_per_cpu_s"] = cpu
        # the CPU time of one step, in µs: what the code costs per step
        fig[key + "_cpu_us_per_step"] = 1e6 / cpu
    py, cli, inner, cli_inner = simulate_vs_cli(a.cli)
    fig["simulate_force_tracking_ms"] = py * 1e3
    fig["cli_force_tracking_ms"] = cli * 1e3
    fig["simulate_wall_time_ms"] = inner * 1e3
    fig["cli_wall_time_ms"] = cli_inner * 1e3
    fig["simulate_over_cli"] = py / cli
    return fig


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = pathlib.Path(__file__).resolve().parent
    p.add_argument("--cli", default=str(here.parents[1] / "target" / "release" / "muav"))
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--out", default=str(here / "results" / "python_figures.json"))
    a = p.parse_args()
    load_before = os.getloadavg()[0]
    print(f"load average {load_before:.1f} on {os.cpu_count()} CPUs")
    rounds = []
    for k in range(a.rounds):
        rounds.append(one_round(a))
        print(f"round {k + 1}/{a.rounds}:",
              json.dumps({n: significant(x) for n, x in rounds[-1].items()}), flush=True)
    write_rounds(rounds, a.out, load_before)


if __name__ == "__main__":
    main()
