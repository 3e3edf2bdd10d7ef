"""The paper's force-tracking scenario (paper section 5.2) from Python, plotted with matplotlib.

    python examples/python/force_tracking.py  [writes force_tracking.png]

The vehicle hovers at (1, 1, 1), the tip reference ramps to 0.1 m ahead, the wall stands
0.09 m ahead with k_e = 100 N/m, and the impedance filter tracks F_d = 1 N. The contact force
settles at F_d; the vehicle leans (tan(theta) = f / (m g)) to hold the wall's push.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import muav

# %% Run the scenario (nothing is written to disk unless asked: run.save(dir))
sc = muav.Scenario.builtin("force-tracking")
run = muav.simulate(sc, rate=200)
s = run.summary
print(f"contact at {s['contact_onset_s']:.3f} s, final force {s['contact_force_final']:.4f} N, "
      f"final pitch {s['pitch_final']:.4f} rad (expected {s['pitch_expected']:.4f})")

# %% Any column by name
fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
ax[0].plot(run.t, run["contact_force"], label="contact force f")
ax[0].axhline(sc["controller.force_reference"], color="k", ls="--", lw=1, label="F_d")
ax[0].set_ylabel("force [N]")
ax[1].plot(run.t, run["theta"], label="pitch θ")
ax[1].plot(run.t, run["a"], label="joint a")
ax[1].set_ylabel("angle [rad]")
ax[2].plot(run.t, run["tip_x_ref"], label="tip reference x_r")
ax[2].plot(run.t, run["tip_x_des"], label="desired tip x_d")
ax[2].plot(run.t, run["tip_x"], label="tip x")
ax[2].set_ylabel("tip x [m]")
ax[2].set_xlabel("t [s]")
for a in ax:
    a.legend(loc="best")
    a.grid(alpha=0.3)
fig.suptitle("force-tracking (paper 5.2)")
fig.tight_layout()
fig.savefig("force_tracking.png", dpi=100)
print("wrote force_tracking.png")

# %% A variation: a stiffer wall, set by its scenario-file key
sc["wall.stiffness"] = 500
stiff = muav.simulate(sc, rate=200)
print(f"k_e = 500 N/m: final force {stiff.summary['contact_force_final']:.4f} N "
      f"(the paper's law settles at {stiff.summary['contact_force_expected']:.4f} N)")
