"""A Lyapunov stability map: the maximal exponent of the closed loop over the arm motion's
amplitude and frequency (paper Figs. 3-6 generalised), computed in parallel in Rust.

    python examples/python/lyapunov_map.py  [writes lyapunov_map.png]
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import muav

# %% One spectrum: the hovering vehicle with the arm held (lyapunov-hold)
s = muav.lyapunov(muav.Scenario.builtin("lyapunov-hold"), t_end=10)
print("exponents:", np.round(s.exponents, 3))
print("sum", round(s.sum, 4), "= time-averaged trace", round(s.trace_average, 4))
print("the pitch's exponent:", s.to_dict()["exponent_of_state"].get("theta"))

# %% The map: amplitude (rad) x frequency (Hz) of a_d(t) = A sin(2 pi f t)
m = muav.sweep(muav.Scenario.builtin("lyapunov-sine"),
               x=("amplitude", 0.0, 3.0, 10), y=("frequency", 0.5, 30.0, 10), t_end=10)
fig, ax = plt.subplots(figsize=(7, 5.5))
mesh = ax.pcolormesh(m.x, m.y, m.values, shading="nearest", cmap="RdBu_r",
                     vmin=-np.nanmax(np.abs(m.values)), vmax=np.nanmax(np.abs(m.values)))
ax.contour(m.x, m.y, m.values, levels=[0.0], colors="k", linewidths=1)
lost = ~np.isnan(m.lost_control)
if lost.any():
    jj, ii = np.nonzero(lost)
    ax.plot(m.x[ii], m.y[jj], "kx", label="lost control")
    ax.legend(loc="upper right")
fig.colorbar(mesh, label="λ1 [1/s]")
ax.set_xlabel("amplitude [rad]")
ax.set_ylabel("frequency [Hz]")
ax.set_title("maximal Lyapunov exponent (lyapunov-sine)")
fig.tight_layout()
fig.savefig("lyapunov_map.png", dpi=100)
print("wrote lyapunov_map.png")
