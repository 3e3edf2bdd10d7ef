"""Stable-Baselines3's ``VecEnv`` over the parallel wall-contact environments.

``WallContactSB3VecEnv(num_envs=8, action_mode="setpoint", seed=None, **settings)`` wraps a
``WallContactVectorEnv`` in same-step autoreset, which is SB3's convention: the step that ends
an episode returns its reward and ``done``, the next episode's first observation, and the
final observation in ``infos[i]["terminal_observation"]`` (``infos[i]["TimeLimit.truncated"]``
tells a time limit from a termination). No step of the batch is a reset step, so every
transition SB3 stores is a real one. Needs ``stable-baselines3`` (``pip install
"muav[rl]"``)::

    from stable_baselines3 import PPO
    from muav.envs.sb3 import WallContactSB3VecEnv
    model = PPO("MlpPolicy", WallContactSB3VecEnv(num_envs=64)).learn(100_000)
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as e:  # pragma: no cover - depends on the installation
    raise ImportError(
        "muav.envs.sb3 needs stable-baselines3: pip install stable-baselines3 "
        "(or the package's 'rl' extra)"
    ) from e

from . import WallContactVectorEnv

__all__ = ["WallContactSB3VecEnv", "sb3_step"]


def sb3_step(venv: WallContactVectorEnv, actions) -> tuple:
    """One step of a same-step ``WallContactVectorEnv`` in SB3's form: ``(observations,
    rewards (float32), dones, infos)``."""
    obs, rew, term, trunc, info = venv.step(actions)
    dones = term | trunc
    infos: list = [{} for _ in range(venv.num_envs)]
    if dones.any():
        final = info["final_obs"]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = final[i]
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
    return obs, rew.astype(np.float32), dones, infos


class WallContactSB3VecEnv(VecEnv):
    """``num_envs`` wall-contact environments as an SB3 ``VecEnv`` (see the module)."""

    def __init__(
        self,
        num_envs: int = 8,
        action_mode: str = "setpoint",
        seed: Optional[int] = None,
        **settings: Any,
    ) -> None:
        settings.pop("autoreset_mode", None)
        self.venv = WallContactVectorEnv(
            num_envs=num_envs,
            action_mode=action_mode,
            autoreset_mode="same-step",
            seed=seed,
            **settings,
        )
        self._actions = None
        super().__init__(
            int(num_envs),
            self.venv.single_observation_space,
            self.venv.single_action_space,
        )

    def reset(self):
        """Resets every environment (with the seeds of ``seed()``, if any)."""
        seed = self._seeds[0]
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        return sb3_step(self.venv, self._actions)

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> list:
        return [getattr(self.venv, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list:
        raise NotImplementedError("the environments live in Rust: no per-env methods")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list:
        return [False] * len(list(self._get_indices(indices)))

    def get_images(self):
        return list(self.venv.render() or [None] * self.num_envs)
