"""The learning benchmark: Stable-Baselines3 PPO, default hyperparameters, on 8 wall-contact
environments (the shipped ``muav.envs.sb3`` adapter), with the learning curve and a periodic
evaluation written to CSV files beside a reference policy on the same evaluation seeds.

    python python/benchmarks/train_ppo.py --mode actuators --steps 2000000 --out runs/act
    python python/benchmarks/train_ppo.py --mode setpoint  --steps 2000000 --out runs/set

Writes into ``--out``: ``train.csv`` (the training episodes: timesteps, return, length,
whether they terminated), ``eval.csv`` (every ``--eval-every`` steps: 20 deterministic
episodes on the seeds ``--eval-seed`` + i), ``reference.json`` (the same evaluation for the
reference policy), ``final.json`` (the last evaluation, the wall-clock time and the
end-to-end steps/s), and ``model.zip``. The evaluation measures what the task asks for:

* the share of episodes that reach the time limit (not terminated by the envelope);
* the mean station error |p - p_s| over each episode's steps (m), averaged over episodes;
* the steady-state force error, mean |f - F_d| / F_d over each episode's last 2 s (an episode
  that terminates before counts as 100 %), averaged over episodes and its worst episode.

The reference policy is the constant hover command in actuator mode and the scripted policy
of ``docs/python.md`` in setpoint mode (which reads the privileged wall distance and
stiffness). Needs ``pip install "./python[rl]"`` (stable-baselines3, PyTorch). PyTorch runs
on one thread (``--threads``), the environments in Rust.
"""

import argparse
import csv
import json
import os
import time

import numpy as np

from muav.envs import WallContactVectorEnv

EVAL_EPISODES = 20
STEADY_STATE_S = 2.0


def scripted_setpoint(settings):
    """The scripted setpoint policy: a quintic tip ramp in 0.5 s to F_d/k_e inside the wall,
    the force reference at F_d (reads the privileged info)."""
    tip_range, force_range = settings["tip_range"], settings["force_range"]

    def policy(obs, info):
        target = info["wall_distance"] + info["force_desired"] / info["stiffness"]
        s = np.clip(info["t"] / 0.5, 0.0, 1.0)
        tip = target * s**3 * (10 - 15 * s + 6 * s * s)
        return np.stack([2 * tip / tip_range - 1, 2 * info["force_desired"] / force_range - 1], axis=1)

    return policy


def hover_command(settings):
    """The constant hover command of actuator mode (the neutral action)."""
    a0 = np.asarray(settings["neutral_action"], dtype=np.float32)
    return lambda obs, info: np.tile(a0, (obs.shape[0], 1))


def evaluate(mode, policy, seed, episodes=EVAL_EPISODES):
    """Runs `episodes` episodes (environment i seeded with seed + i) to their end with
    policy(obs, info) -> actions; returns the task's figures as a dict."""
    env = WallContactVectorEnv(num_envs=episodes, action_mode=mode, infos=True)
    names = env.settings["observation_names"]
    pos = [names.index(n) for n in ("x_err", "y_err", "z_err")]
    dt = env.settings["control_period"]
    n_max = env.settings["max_steps"]
    tail = int(round(STEADY_STATE_S / dt))
    obs, info = env.reset(seed=seed)
    alive = np.ones(episodes, dtype=bool)
    ret = np.zeros(episodes)
    length = np.zeros(episodes, dtype=int)
    terminated = np.zeros(episodes, dtype=bool)
    station = np.zeros(episodes)
    force_err = np.zeros((n_max, episodes))
    for k in range(n_max):
        obs, rew, term, trunc, info = env.step(policy(obs, info))
        ret[alive] += rew[alive]
        length[alive] += 1
        station[alive] += np.linalg.norm(obs[alive][:, pos], axis=1)
        force_err[k] = np.abs(info["contact_force"] - info["force_desired"]) / info["force_desired"]
        terminated |= alive & term
        alive &= ~(term | trunc)
        if not alive.any():
            break
    ss = np.where(length == n_max, force_err[n_max - tail:].mean(axis=0), 1.0)
    return {
        "return_mean": float(ret.mean()),
        "return_min": float(ret.min()),
        "length_mean": float(length.mean()),
        "time_limit_share": float(np.mean(~terminated)),
        "station_error_m": float(np.mean(station / np.maximum(length, 1))),
        "force_error_ss": float(ss.mean()),
        "force_error_ss_worst": float(ss.max()),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--mode", choices=("actuators", "setpoint"), required=True)
    p.add_argument("--steps", type=int, default=2_000_000)
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--seed", type=int, default=0, help="training seed (PPO and environments)")
    p.add_argument("--eval-seed", type=int, default=10_000, help="first evaluation seed")
    p.add_argument("--eval-every", type=int, default=100_000)
    p.add_argument("--threads", type=int, default=1, help="PyTorch threads")
    p.add_argument("--out", required=True)
    a = p.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor

    from muav.envs.sb3 import WallContactSB3VecEnv

    torch.set_num_threads(a.threads)
    os.makedirs(a.out, exist_ok=True)
    venv = VecMonitor(WallContactSB3VecEnv(num_envs=a.envs, action_mode=a.mode, seed=a.seed))
    model = PPO("MlpPolicy", venv, seed=a.seed, verbose=0)

    def learned(obs, info):
        return model.predict(obs, deterministic=True)[0]

    ref_policy = hover_command if a.mode == "actuators" else scripted_setpoint
    ref = evaluate(a.mode, ref_policy(venv.venv.venv.settings), a.eval_seed)
    with open(os.path.join(a.out, "reference.json"), "w") as f:
        json.dump(ref, f, indent=1)
    print("reference:", json.dumps(ref), flush=True)

    train_f = open(os.path.join(a.out, "train.csv"), "w", newline="")
    train_w = csv.writer(train_f)
    train_w.writerow(["timesteps", "return", "length", "terminated"])
    eval_f = open(os.path.join(a.out, "eval.csv"), "w", newline="")
    eval_w = None
    t0 = time.perf_counter()
    eval_time = [0.0]

    def run_eval(steps):
        nonlocal eval_w
        e0 = time.perf_counter()
        ev = evaluate(a.mode, learned, a.eval_seed)
        eval_time[0] += time.perf_counter() - e0
        row = {"timesteps": steps, "wall_s": round(time.perf_counter() - t0, 1), **ev}
        if eval_w is None:
            eval_w = csv.DictWriter(eval_f, fieldnames=list(row))
            eval_w.writeheader()
        eval_w.writerow(row)
        eval_f.flush()
        train_f.flush()
        print(json.dumps(row), flush=True)
        return ev

    class Record(BaseCallback):
        """Writes every finished training episode and evaluates every eval_every steps."""

        def __init__(self):
            super().__init__()
            self.next_eval = a.eval_every

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done and "episode" in info:
                    ep = info["episode"]
                    train_w.writerow([self.num_timesteps, round(ep["r"], 4), ep["l"],
                                      int(not info.get("TimeLimit.truncated", False))])
            if self.num_timesteps >= self.next_eval:
                self.next_eval += a.eval_every
                run_eval(self.num_timesteps)
            return True

    run_eval(0)
    model.learn(a.steps, callback=Record())
    wall = time.perf_counter() - t0
    final = run_eval(model.num_timesteps)
    model.save(os.path.join(a.out, "model.zip"))
    summary = {
        "mode": a.mode,
        "timesteps": model.num_timesteps,
        "envs": a.envs,
        "seed": a.seed,
        "wall_s": wall,
        "train_steps_per_s": model.num_timesteps / (wall - eval_time[0]),
        "final": final,
        "reference": ref,
    }
    with open(os.path.join(a.out, "final.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
