"""Gymnasium environments for the wall-contact task.

A vehicle hovers in front of a wall at its *station* (the scenario's position reference).
Each episode draws the wall's distance from the station, its stiffness and a desired normal
force ``F_d``; the task is to bring the arm's tip into contact and hold ``F_d`` with the
vehicle near its station. The physics, the controllers, the reward and the stepping are the
Rust library's (``muav::task``); this module gives them Gymnasium's interface, and
``muav.envs.sb3`` gives the vector environment Stable-Baselines3's.

* ``WallContactEnv`` (``gymnasium.make("muav/WallContact-v0", action_mode=...)``): one
  environment.
* ``WallContactVectorEnv(num_envs=N, action_mode=...)``: N environments stepped in parallel
  in Rust without the GIL, with Gymnasium's next-step or same-step autoreset.

Action modes (actions are in [-1, 1], clipped):

* ``"setpoint"`` (2 entries): the built-in flight, joint and impedance controllers run;
  ``a[0]`` sets the tip reference (world x from the station) to ``tip_range * (a[0] + 1) / 2``,
  ``a[1]`` the impedance filter's force reference (paper eq. 25) to
  ``force_range * (a[1] + 1) / 2``.
* ``"actuators"`` (rotors + joints): the plant alone; rotor i produces
  ``F_max * (a_i + 1) / 2`` (``F_max = k_T w_max^2``), joint j ``max_joint_torque * a_j``.

Observation (float32 by default, ``dtype="float64"`` for doubles; ``2 (6 + n) + 2``
entries, named by ``observation_names``): ``[phi, theta, psi, x_err, y_err, z_err, q_j...,
p, q, r, u, v, w, qdot_j..., contact_force, force_desired]``, clipped to finite bounds
(``observation_space``).

Reward per step (see ``docs/python.md``): ``-reward_scale * (dt * min(c, C) + penalty)``
with the cost rate ``c`` (per second) of the relative force error, a tolerance band around
``F_d``, the station error, the tilt and the effort, clipped at ``C = 10``/s, and a
termination penalty ``C * time_limit`` when the episode terminates: every step earns
between ``-C dt`` and 0, and ending early never pays. An episode terminates when the
vehicle leaves the flight envelope (tilt beyond the scenario's ``envelope.max_tilt``, or more
than ``max_position_error`` = 0.5 m from its station) or the integration fails, and is
truncated at ``time_limit`` (10 s; 1000 steps of the default control period of 0.01 s).

Parameter ranges (defaults for the scenario's wall at distance ``d`` with stiffness ``k``):
``wall_distance`` 0.7 d - 1.3 d, ``stiffness`` 0.5 k - 5 k, ``force`` 0.5 - 2 N; for the
paper's force-tracking scenario 0.063 - 0.117 m, 50 - 500 N/m. ``reset(options=...)``
overrides the drawn ``wall_distance``, ``stiffness`` and ``force_desired``.

Settings (keyword arguments of both classes): ``control_period``, ``time_limit``,
``wall_distance``, ``stiffness``, ``force`` (``(low, high)`` ranges), ``reward_weights`` (a
dict of any of ``force``, ``band``, ``band_width``, ``station``, ``attitude``, ``action``,
``max_cost_rate``, ``termination_penalty``), ``reward_scale``, ``max_position_error``,
``max_joint_torque``, ``tip_range``, ``force_range``, ``rtol``, ``atol``, and the realism
options of ``docs/python.md``. The model, gains and wall come from ``scenario`` (a
``muav.Scenario`` with a wall; default the built-in ``force-tracking``), so a user's vehicle
and arm work unchanged.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from .._muav import Scenario, WallContactBatchCore, WallContactCore

__all__ = ["WallContactEnv", "WallContactVectorEnv"]

_SETTINGS = (
    "control_period",
    "time_limit",
    "wall_distance",
    "stiffness",
    "force",
    "reward_weights",
    "reward_scale",
    "max_position_error",
    "max_joint_torque",
    "tip_range",
    "force_range",
    "rtol",
    "atol",
    "observation_noise",
    "observation_bias_walk",
    "observation_delay",
    "action_delay",
    "motor_time_constant",
    "randomize",
)

_OPTIONS = ("wall_distance", "stiffness", "force_desired")
_DTYPES = {"float32": np.float32, "float64": np.float64}


def _settings(kwargs: dict) -> dict:
    unknown = sorted(set(kwargs) - set(_SETTINGS))
    if unknown:
        raise TypeError(
            f"unknown setting(s) {unknown}; the settings are {list(_SETTINGS)}"
        )
    return {k: kwargs.get(k) for k in _SETTINGS}


def _options(options: Optional[dict], extra: tuple = ()) -> dict:
    options = dict(options or {})
    known = _OPTIONS + extra
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise ValueError(f"options: unknown key(s) {unknown}; known: {list(known)}")
    return options


def _dtype(dtype) -> str:
    name = np.dtype(dtype).name if dtype is not None else "float32"
    if name not in _DTYPES:
        raise ValueError(f"dtype: must be float32 or float64 (got {dtype!r})")
    return name


def _seed(seed) -> int:
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be a non-negative int or None (got {seed!r})")
    return int(seed)


def _spaces(describe: dict, dtype: str) -> tuple:
    low = np.asarray(describe["observation_low"], dtype=dtype)
    high = np.asarray(describe["observation_high"], dtype=dtype)
    n_act = len(describe["action_names"])
    obs = spaces.Box(low, high, dtype=_DTYPES[dtype])
    act = spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float32)
    return obs, act


class WallContactEnv(gymnasium.Env):
    """One wall-contact environment (see the module's documentation for the task).

    ``WallContactEnv(action_mode="setpoint", scenario=None, render_mode=None,
    dtype="float32", seed=None, **settings)``. ``seed`` seeds the stream of the episodes
    before the first seeded ``reset`` (None: fresh entropy). ``info`` holds the time ``t``,
    the measured ``contact_force``, and the episode's ``force_desired``, ``wall_distance``
    and ``stiffness`` (privileged: the agent's observation has F_d only).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        action_mode: str = "setpoint",
        scenario: Optional[Scenario] = None,
        render_mode: Optional[str] = None,
        dtype: Any = "float32",
        seed: Optional[int] = None,
        **settings: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: must be None or 'rgb_array' (got {render_mode!r})"
            )
        self._dtype = _dtype(dtype)
        self._core = WallContactCore(
            scenario, action_mode, _seed(seed), _settings(settings), self._dtype
        )
        self.settings = self._core.describe()
        self.observation_space, self.action_space = _spaces(self.settings, self._dtype)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata)
        self.metadata["render_fps"] = round(1.0 / self.settings["control_period"])

    @property
    def observation_names(self) -> list:
        """Names of the observation entries."""
        return list(self.settings["observation_names"])

    @property
    def action_names(self) -> list:
        """Names of the action entries."""
        return list(self.settings["action_names"])

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode; ``seed`` makes it (and the following ones) reproducible,
        ``options`` overrides ``wall_distance``, ``stiffness``, ``force_desired``."""
        super().reset(seed=seed)
        obs = self._core.reset(seed, **_options(options))
        return obs, self._core.info()

    def step(self, action):
        """Holds ``action`` for one control period."""
        obs, reward, terminated, truncated = self._core.step(
            np.asarray(action, dtype=np.float64)
        )
        return obs, reward, terminated, truncated, self._core.info()

    def render(self):
        """A side view (``height x width x 3`` uint8) in ``render_mode="rgb_array"``."""
        if self.render_mode == "rgb_array":
            return self._core.render()
        return None

    def state(self) -> np.ndarray:
        """The full simulation state (closed loop in setpoint mode, plant otherwise)."""
        return self._core.state()


class WallContactVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` wall-contact environments stepped in parallel in Rust.

    ``WallContactVectorEnv(num_envs=1, action_mode="setpoint", scenario=None,
    render_mode=None, copy=True, infos=False, autoreset_mode="next-step", dtype="float32",
    seed=None, **settings)``. Environment i of ``reset(seed=s)`` follows the episode of
    ``WallContactEnv().reset(seed=s + i)``; ``seed`` seeds the streams before the first
    seeded reset (environment i: ``seed + i``). Autoreset:

    * ``"next-step"``: the step after an episode ended returns the first observation of the
      next episode with reward 0 and both flags False;
    * ``"same-step"``: the ending step returns its reward and flags with the next episode's
      first observation, and the final observation in ``info["final_obs"]`` (an object
      array, None where no episode ended) with the mask ``info["_final_obs"]``.

    ``reset(options={"reset_mask": mask})`` resets only the environments where the boolean
    ``mask`` is True. With ``copy=False`` the returned arrays are the preallocated buffers
    themselves (overwritten by the next call). ``info`` holds arrays ``t``,
    ``contact_force``, ``force_desired``, ``wall_distance``, ``stiffness`` when
    ``infos=True`` (default False, for speed).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        num_envs: int = 1,
        action_mode: str = "setpoint",
        scenario: Optional[Scenario] = None,
        render_mode: Optional[str] = None,
        copy: bool = True,
        infos: bool = False,
        autoreset_mode: Any = "next-step",
        dtype: Any = "float32",
        seed: Optional[int] = None,
        **settings: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: must be None or 'rgb_array' (got {render_mode!r})"
            )
        mode = getattr(autoreset_mode, "value", autoreset_mode)
        mode = {"NextStep": "next-step", "SameStep": "same-step"}.get(mode, mode)
        self._dtype = _dtype(dtype)
        self._core = WallContactBatchCore(
            int(num_envs),
            scenario,
            action_mode,
            _seed(seed),
            _settings(settings),
            str(mode),
            self._dtype,
        )
        self.settings = self._core.describe()
        self.num_envs = int(num_envs)
        self.single_observation_space, self.single_action_space = _spaces(
            self.settings, self._dtype
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata)
        self.metadata["render_fps"] = round(1.0 / self.settings["control_period"])
        self.autoreset_mode = self.settings["autoreset_mode"]
        gym_modes = getattr(gymnasium.vector, "AutoresetMode", None)
        if gym_modes is not None:
            self.metadata["autoreset_mode"] = (
                gym_modes.NEXT_STEP
                if self.autoreset_mode == "next-step"
                else gym_modes.SAME_STEP
            )
        self._copy = copy
        self._infos = infos
        self._n_act = len(self.settings["action_names"])

    def _out(self, a):
        return np.array(a) if self._copy else a

    def _info(self) -> dict:
        if not self._infos:
            return {}
        p = self._core.parameters()
        names = ("t", "contact_force", "force_desired", "wall_distance", "stiffness")
        return {n: p[:, k].copy() for k, n in enumerate(names)}

    def reset(self, *, seed=None, options: Optional[dict] = None):
        """Resets every environment (or those of ``options["reset_mask"]``); ``seed`` (an
        int) seeds environment i with ``seed + i``."""
        if seed is not None and not isinstance(seed, (int, np.integer)):
            seeds = list(seed)
            if seeds != list(range(seeds[0], seeds[0] + self.num_envs)):
                raise ValueError("seed: give an int s (environment i gets s + i)")
            seed = seeds[0]
        options = _options(options, ("reset_mask",))
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(
                    f"reset_mask: needs a boolean array of shape ({self.num_envs},) "
                    f"(got {mask.dtype} {mask.shape})"
                )
            mask = np.ascontiguousarray(mask)
        self._core.reset(seed, mask, **options)
        return self._out(self._core.observations), self._info()

    def step(self, actions):
        """Steps every environment by its row of ``actions``."""
        a = np.asarray(actions)
        if a.dtype != np.float32:
            a = a.astype(np.float64, copy=False)
        a = np.ascontiguousarray(a).reshape(self.num_envs, self._n_act)
        self._core.step(a)
        c = self._core
        info = self._info()
        if self.autoreset_mode == "same-step":
            ended = c.was_reset
            if ended.any():
                final = np.full(self.num_envs, None, dtype=object)
                for i in np.flatnonzero(ended):
                    final[i] = c.final_observations[i].copy()
                info["final_obs"] = final
                info["_final_obs"] = ended.copy()
        return (
            self._out(c.observations),
            self._out(c.rewards),
            self._out(c.terminated),
            self._out(c.truncated),
            info,
        )

    def render(self):
        """Side views of every environment (a tuple of ``height x width x 3`` arrays) in
        ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array":
            return None
        return tuple(self._core.render(i) for i in range(self.num_envs))
