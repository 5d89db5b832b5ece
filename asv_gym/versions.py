"""Entry points of the versioned env ids: ``ASVTracking-v<N>`` builds the env with the hull model of
version N (``asv_gym.physics.params.ENV_VERSION_PARAMS``) unless the caller passes ``params``.

``ASVTrackingEnv`` / ``ASVTrackingVectorEnv`` built directly keep the v1 physics (``KayakParams()``):
every published number, trained agent and the other benchmarks' baselines were measured on it, and a
class whose default changed under them would change those results silently. v2 and v3 are chosen by their
ids or by ``params=params_for_env_version(N)``.
"""

from __future__ import annotations

from typing import Any

ENV_VERSIONS = (1, 2, 3)
LATEST_ENV_VERSION = ENV_VERSIONS[-1]


def params_version(params: Any) -> int | None:
    """The env version whose hull-model switches ``params`` has (None: a mixture of its own)."""
    from dataclasses import fields

    from .physics.hull.database import SHIPPED_DATABASES
    from .physics.params import ENV_VERSION_PARAMS

    switches = {k for v in ENV_VERSION_PARAMS.values() for k in v}
    defaults = {f.name: f.default for f in fields(params) if f.name in switches}

    def same(k: str, want: object) -> bool:
        have = getattr(params, k)
        if k == "hydro_database" and have not in (None, *SHIPPED_DATABASES):
            return True  # the caller's own hull: any version's model may run on it
        return have == want or (k == "hydro_database" and {have, want} <= {None, "kayak_hydro"})

    for version, values in ENV_VERSION_PARAMS.items():
        if all(same(k, values.get(k, defaults[k])) for k in switches):
            return version
    return None


def versioned_kwargs(version: int, kwargs: dict[str, Any]) -> dict[str, Any]:
    """``kwargs`` with ``params`` of env version ``version`` when the caller gave none. Given
    ``params`` that are another version's hull model (e.g. a plain ``KayakParams(mass_kg=...)``,
    which is v1's, on the v2 id) are refused: the id would silently run the other dynamics."""
    from .physics.params import KayakParams, params_for_env_version

    params = kwargs.get("params")
    if params is None:
        return {**kwargs, "params": params_for_env_version(version)}
    other = params_version(params) if isinstance(params, KayakParams) else None
    if other is not None and other != version:
        raise ValueError(f"params hold the hull model of ASVTracking-v{other}, but the id is ASVTracking-v{version}; "
                         f"build them with asv_gym.physics.params.params_for_env_version({version}, ...) "
                         f"or make ASVTracking-v{other}")
    return kwargs


def make_env(version: int = LATEST_ENV_VERSION, **kwargs: Any) -> Any:
    """``gym.make("ASVTracking-v<version>")``'s entry point."""
    from .envs import ASVTrackingEnv

    return ASVTrackingEnv(**versioned_kwargs(version, kwargs))


def make_vector_env(num_envs: int = 1, version: int = LATEST_ENV_VERSION, **kwargs: Any) -> Any:
    """``gym.make_vec("ASVTracking-v<version>", num_envs=N)``'s entry point (the native vector env)."""
    from .envs import ASVTrackingVectorEnv

    return ASVTrackingVectorEnv(num_envs=num_envs, **versioned_kwargs(version, kwargs))


__all__ = ["ENV_VERSIONS", "LATEST_ENV_VERSION", "params_version", "versioned_kwargs", "make_env", "make_vector_env"]
