"""A scripted policy in the vector environment: 64 wall-contact tasks stepped in parallel in
Rust, each with its own wall distance, stiffness and desired force.

    python examples/python/vector_policy.py  [writes vector_policy.png]

The policy uses the built-in controllers (setpoint mode): the tip reference ramps to F_d/k_e
inside the wall, where the impedance law of paper eq. 25 settles at exactly F_d, and the
force reference is F_d. A learning agent would see only the observation; this script reads
the episode parameters from the info dict to show what the environment can do.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from muav.envs import WallContactVectorEnv

n = 64
env = WallContactVectorEnv(num_envs=n, action_mode="setpoint", infos=True)
obs, info = env.reset(seed=0)
tip_range, force_range = env.settings["tip_range"], env.settings["force_range"]
names = env.settings["observation_names"]
f_col, fd_col = names.index("contact_force"), names.index("force_desired")


def policy(info):
    target = info["wall_distance"] + info["force_desired"] / info["stiffness"]
    s = np.clip(info["t"] / 0.5, 0.0, 1.0)
    tip = target * s**3 * (10 - 15 * s + 6 * s * s)
    return np.stack([2 * tip / tip_range - 1, 2 * info["force_desired"] / force_range - 1], axis=1)


forces, total = [], np.zeros(n)
for k in range(990):  # up to the 10-s time limit
    obs, reward, terminated, truncated, info = env.step(policy(info))
    total += reward
    forces.append(obs[:, f_col] / obs[:, fd_col])
forces = np.array(forces)
err = np.abs(forces[-100:] - 1).max()
print(f"{n} environments, 9.9 s: worst force error over the last second {100 * err:.2f} % of F_d; "
      f"mean return {total.mean():.2f}")

t = 0.01 * np.arange(1, len(forces) + 1)
fig, ax = plt.subplots(figsize=(8, 4))
ax.plot(t, forces, lw=0.7, alpha=0.6)
ax.axhline(1.0, color="k", ls="--", lw=1)
ax.set_xlabel("t [s]")
ax.set_ylabel("f / F_d")
ax.set_title(f"scripted setpoint policy in {n} parallel environments")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig("vector_policy.png", dpi=100)
print("wrote vector_policy.png")
