"""SB3 ``VecEnv`` adapter over the native ``ASVTrackingVectorEnv`` (one process, one kernel call per step).

SB3 does not accept a Gymnasium ``VectorEnv`` (``PPO(gym.make_vec(...))`` raises), so this adapter
maps the SAME_STEP vector API onto SB3's: ``reset() -> obs``, ``step -> (obs, rewards, dones, infos)``
with ``dones = terminated | truncated``, one info dict per sub-env carrying the *final* step's info
for finished sub-envs plus ``terminal_observation`` and ``TimeLimit.truncated``. Episode returns
and lengths come from ``VecMonitor`` on top; this adapter adds ``rms_tracking_error`` (m) of each
finished episode so the monitor / evaluation can log the benchmark's metric.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from asv_gym.envs.layout import SCALAR_INFO_KEYS
from asv_gym.envs.vector import ASVTrackingVectorEnv

# scalar per-step info copied into each sub-env's dict (cheap; arrays like position are left out)
INFO_KEYS = SCALAR_INFO_KEYS


class ASVSB3VecEnv(VecEnv):
    """``ASVTrackingVectorEnv(num_envs, autoreset_mode=SAME_STEP, **env_kwargs)`` as an SB3 ``VecEnv``.

    ``fixed_seed``: when given, *every* ``reset()`` reseeds sub-env i with ``fixed_seed + i``, so each
    periodic evaluation (EvalCallback resets once per evaluation) sees the same validation episodes.
    Otherwise seeds set with ``seed()`` are used once, on the next ``reset()`` (SB3 semantics).
    """

    def __init__(self, num_envs: int, fixed_seed: int | None = None, residual: dict[str, Any] | None = None,
                 **env_kwargs: Any) -> None:
        env_kwargs = dict(env_kwargs)
        env_kwargs.pop("autoreset_mode", None)
        self.venv = ASVTrackingVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        # residual learning (asv_gym.policy.residual): the agent's action is a correction of a classical law's
        from asv_gym.policy.residual import check_residual

        self.residual = residual = check_residual(residual)
        self._base = None
        if residual is not None:
            import baselines

            self._base = baselines.make(residual["base"], self.venv)
        self._last_obs: np.ndarray | None = None
        self._base_state: Any = None
        self._episode_start = np.ones(num_envs, dtype=bool)
        self.env_kwargs = env_kwargs
        self.fixed_seed = fixed_seed
        self._actions: np.ndarray | None = None
        self._sq_err = np.zeros(num_envs)
        self._n_err = np.zeros(num_envs, dtype=np.int64)

    # ------------------------------------------------------------------ core API
    def reset(self) -> VecEnvObs:
        if self.fixed_seed is not None:
            seeds: list[int | None] | None = [self.fixed_seed + i for i in range(self.num_envs)]
        elif any(s is not None for s in self._seeds):
            seeds = list(self._seeds)
        else:
            seeds = None
        opts = self._options[0] if self._options and self._options[0] else None
        obs, info = self.venv.reset(seed=seeds, options=opts)
        self.reset_infos = [{"sea": {k: v[i] for k, v in info["sea"].items() if not k.startswith("_")},
                             "trajectory": info["trajectory"][i]} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        self._sq_err[:] = 0.0
        self._n_err[:] = 0
        self._last_obs, self._base_state = obs, None
        self._episode_start[:] = True
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)
        if self._base is not None:
            from asv_gym.policy.residual import compose

            base, self._base_state = self._base.predict(self._last_obs, self._base_state, self._episode_start)
            self._actions = compose(base, self._actions, self.residual["scale"])

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None, "step_async() must be called before step_wait()"
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        self._last_obs = obs  # SAME_STEP autoreset: a finished sub-env's obs is its new episode's first
        self._episode_start = dones.copy()
        final_info = info.get("final_info") if dones.any() else None
        # a finished sub-env's step info lives in final_info (info already holds the new episode's reset)
        step_info = {k: (np.where(dones, final_info[k], info[k]) if final_info is not None else info[k])
                     for k in INFO_KEYS}
        err = step_info["tracking_error"]
        self._sq_err += err * err
        self._n_err += 1
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            d: dict[str, Any] = {k: step_info[k][i].item() for k in INFO_KEYS}
            if dones[i]:
                d["terminal_observation"] = info["final_obs"][i]
                d["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                d["rms_tracking_error"] = float(np.sqrt(self._sq_err[i] / max(self._n_err[i], 1)))
                self._sq_err[i] = 0.0
                self._n_err[i] = 0
            infos.append(d)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    # ------------------------------------------------------------------ attribute plumbing
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.venv.render()] + [None] * (self.num_envs - 1)
