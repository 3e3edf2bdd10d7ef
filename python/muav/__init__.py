"""muav: manipulating unmanned aerial vehicles, from Python.

A multirotor carrying a robot arm that touches a wall: multibody modelling, cascaded flight
control with impedance and force control, variable-step simulation of the paper's
scenarios, Lyapunov-exponent stability analysis, and Gymnasium environments for the
wall-contact task. Every computation runs in the Rust library; numpy arrays go in and out.

Main names:

* ``Model.paper()``, ``Model.load(path)``: the multibody model; ``model.dynamics(state, tau)``
  and ``model.jacobian(state, tau)``.
* ``Scenario.builtin(name)``, ``Scenario.load(path)``, ``Scenario.from_toml(text)``,
  ``scenario.to_toml()``, ``scenario["wall.stiffness"] = 500``.
* ``simulate(scenario, rate=...)`` -> ``Run`` (``run.t``, ``run.data``, ``run["theta"]``,
  ``run.summary``, ``run.to_pandas()``).
* ``lyapunov(target, ...)`` -> ``Spectrum``; ``linearize(target)``; ``sweep(scenario, x=..., y=...)``.
* ``DivergedError`` (with ``time`` and ``state``); bad input raises ``ValueError`` with the
  command line's message.
* ``gymnasium.make("muav/WallContact-v0", action_mode="setpoint" | "actuators")`` and
  ``muav.envs.WallContactVectorEnv(num_envs=N)`` (see ``muav.envs``).
"""

from ._muav import (
    DivergedError,
    Dynamics,
    Linearization,
    Model,
    Run,
    Scenario,
    Spectrum,
    SweepResult,
    __version__,
    builtin_names,
    linearize,
    lyapunov,
    optimize,
    simulate,
    sweep,
)

__all__ = [
    "DivergedError",
    "Dynamics",
    "Linearization",
    "Model",
    "Run",
    "Scenario",
    "Spectrum",
    "SweepResult",
    "__version__",
    "builtin_names",
    "envs",
    "linearize",
    "lyapunov",
    "optimize",
    "simulate",
    "sweep",
]


def _register() -> None:
    """Registers ``muav/WallContact-v0`` with Gymnasium (when it is installed)."""
    try:
        import gymnasium
    except ImportError:  # the library works without Gymnasium
        return
    if "muav/WallContact-v0" not in gymnasium.registry:
        gymnasium.register(
            id="muav/WallContact-v0",
            entry_point="muav.envs:WallContactEnv",
            vector_entry_point="muav.envs:WallContactVectorEnv",
            # the default time limit (10 s) in control periods (0.01 s); the environment
            # truncates at its own time_limit as well
            max_episode_steps=1000,
        )


_register()

try:  # the environments need Gymnasium
    from . import envs  # noqa: E402
except ImportError:  # pragma: no cover
    pass
