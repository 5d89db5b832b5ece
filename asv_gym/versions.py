"""Entry points of the versioned env ids: ``ASVTracking-v<N>`` builds the env with the hull model of
version N (``asv_gym.physics.params.ENV_VERSION_PARAMS``) unless the caller passes ``params``.

``ASVTrackingEnv`` / ``ASVTrackingVectorEnv`` built directly keep the v1 physics (``KayakParams()``):
every published number, trained agent and the other benchmarks' baselines were measured on it, and a
class whose default changed under them would change those results silently. v2 is chosen by its id or by
``params=params_for_env_version(2)``.
"""

from __future__ import annotations

from typing import Any

ENV_VERSIONS = (1, 2)
LATEST_ENV_VERSION = ENV_VERSIONS[-1]


def versioned_kwargs(version: int, kwargs: dict[str, Any]) -> dict[str, Any]:
    """``kwargs`` with ``params`` of env version ``version`` when the caller gave none."""
    from .physics.params import params_for_env_version

    if kwargs.get("params") is None:
        kwargs = {**kwargs, "params": params_for_env_version(version)}
    return kwargs


def make_env(version: int = LATEST_ENV_VERSION, **kwargs: Any) -> Any:
    """``gym.make("ASVTracking-v<version>")``'s entry point."""
    from .envs import ASVTrackingEnv

    return ASVTrackingEnv(**versioned_kwargs(version, kwargs))


def make_vector_env(num_envs: int = 1, version: int = LATEST_ENV_VERSION, **kwargs: Any) -> Any:
    """``gym.make_vec("ASVTracking-v<version>", num_envs=N)``'s entry point (the native vector env)."""
    from .envs import ASVTrackingVectorEnv

    return ASVTrackingVectorEnv(num_envs=num_envs, **versioned_kwargs(version, kwargs))


__all__ = ["ENV_VERSIONS", "LATEST_ENV_VERSION", "versioned_kwargs", "make_env", "make_vector_env"]
