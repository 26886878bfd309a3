"""The batched env as a stable-baselines3 VecEnv: MaskablePPO (or any SB3 algorithm) steps it unchanged.

SB3 resets a finished copy in the same step and wants the last observation in that copy's info
(`terminal_observation`, with `TimeLimit.truncated` for the budget's end), so the adapter runs the
batched env in Gymnasium's SAME_STEP mode and writes those infos for the copies that ended only,
with the episode's return and length (`episode`, as SB3's Monitor gives them) and `success`.
`action_masks` is what sb3-contrib's MaskablePPO asks for through `env_method`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn

from langbench.env.vector import LanguageRearrangementVectorEnv
from langbench.errors import LangbenchError


class SB3VectorEnv(VecEnv):
    """A SAME_STEP `LanguageRearrangementVectorEnv` behind stable-baselines3's VecEnv interface."""

    def __init__(self, env: LanguageRearrangementVectorEnv) -> None:
        if env.autoreset_mode is not AutoresetMode.SAME_STEP:
            raise LangbenchError("stable-baselines3 resets a copy in the step it ends: build the batched env with autoreset_mode=SAME_STEP")
        self.env = env  # before VecEnv's __init__, which reads render_mode through get_attr
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._returns = np.zeros(env.num_envs)
        self._lengths = np.zeros(env.num_envs, np.int64)
        self._actions = np.zeros(env.num_envs, np.int64)

    def reset(self) -> dict[str, np.ndarray]:
        seed = self._seeds[0]  # VecEnv.seed(s) asks copy i for s + i, as the batched env seeds them
        observations, _ = self.env.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        self._returns[:], self._lengths[:] = 0.0, 0
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).astype(np.int64, copy=False)

    def step_wait(self) -> VecEnvStepReturn:
        observations, rewards, terminated, truncated, infos = self.env.step(self._actions)
        self._returns += rewards
        self._lengths += 1
        dones = terminated | truncated
        out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final = infos["final_obs"]
            for row, i in enumerate(infos["final_rows"]):
                out[i] = {"terminal_observation": {key: value[row] for key, value in final.items()},
                          "TimeLimit.truncated": bool(truncated[i] and not terminated[i]), "success": bool(infos["success"][i]),
                          "episode": {"r": float(self._returns[i]), "l": int(self._lengths[i])}}
            self._returns[dones], self._lengths[dones] = 0.0, 0
        return observations, rewards.astype(np.float32), dones, out

    def action_masks(self) -> np.ndarray:
        return self.env.action_masks()

    def observations(self) -> dict[str, np.ndarray]:
        """The copies' current observations (what the last reset or step returned)."""
        return self.env.observations()

    def get_state(self) -> dict[str, Any]:
        return {"env": self.env.get_state(), "returns": self._returns.copy(), "lengths": self._lengths.copy()}

    def set_state(self, saved: dict[str, Any]) -> None:
        self.env.set_state(saved["env"])
        self._returns[:], self._lengths[:] = saved["returns"], saved["lengths"]

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.env, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise LangbenchError(f"the batched env's copies share their attributes: {attr_name} cannot be set per copy")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any) -> list[Any]:
        rows = list(self._get_indices(indices))
        if method_name == "action_masks":
            masks = self.env.action_masks()
            return [masks[i] for i in rows]
        raise LangbenchError(f"the batched env has no per-copy method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs
