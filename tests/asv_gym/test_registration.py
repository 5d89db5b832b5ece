"""``gym.make("asv_gym:ASVTracking-v1")`` and ``gym.make_vec`` from a fresh interpreter that has
not imported asv_gym."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import sys
    import gymnasium as gym
    import numpy as np
    assert "asv_gym" not in sys.modules
    assert "ASVTracking-v1" not in gym.registry
    env = gym.make("asv_gym:ASVTracking-v1", trajectory="circle")
    assert "asv_gym" in sys.modules and "ASVTracking-v1" in gym.registry
    assert type(env.unwrapped).__name__ == "ASVTrackingEnv"
    assert env.spec.id == "ASVTracking-v1" and env.spec.max_episode_steps is None
    obs, info = env.reset(seed=0)
    assert info["trajectory"] == "circle" and env.observation_space.contains(obs)
    obs, r, te, tr, info = env.step(np.zeros(1, np.float32))
    assert env.observation_space.contains(obs) and not (te or tr)
    venv = gym.make_vec("ASVTracking-v1", num_envs=3, vectorization_mode="vector_entry_point")
    assert type(venv).__name__ == "ASVTrackingVectorEnv" and venv.num_envs == 3
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 25)
    print("OK")
""")


def test_make_works_in_a_fresh_interpreter_without_importing_asv_gym():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-c", SCRIPT], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "OK"


def test_import_registers_both_entry_points():
    import gymnasium as gym

    import asv_gym

    spec = gym.spec(asv_gym.ENV_ID)
    assert spec.entry_point == "asv_gym.envs.tracking:ASVTrackingEnv"
    assert spec.vector_entry_point == "asv_gym.envs.vector:ASVTrackingVectorEnv"
    assert spec.max_episode_steps is None  # the env truncates itself (episode_s)


def test_v1_and_v2_ids_build_their_versions_hull_model():
    """``ASVTracking-v1``: today's KayakParams() (the classes' default, bit for bit); ``ASVTracking-v2``:
    the v2 preset, scalar and vector; a caller's ``params`` of v2's hull model win."""
    import gymnasium as gym

    import asv_gym
    from asv_gym.physics.params import KayakParams, params_for_env_version

    assert gym.spec(asv_gym.ENV_ID_V2).max_episode_steps is None
    assert gym.make("ASVTracking-v1").unwrapped.config.params == KayakParams()
    assert asv_gym.ASVTrackingEnv().config.params == KayakParams()
    v2 = params_for_env_version(2)
    assert v2 != KayakParams() and v2.radiation_model == "memory" and v2.coriolis_rotation == "yaw"
    assert gym.make("ASVTracking-v2").unwrapped.config.params == v2
    assert gym.make_vec("ASVTracking-v2", num_envs=2).unwrapped.config.params == v2
    own = params_for_env_version(2, max_thrust_n=120.0)
    assert gym.make("ASVTracking-v2", params=own).unwrapped.config.params == own
    v3 = params_for_env_version(3)
    assert v3.water_velocity_at == "waterline_mean" and v2.water_velocity_at == "cg"
    assert gym.make(asv_gym.ENV_ID_V3).unwrapped.config.params == v3
    assert gym.make_vec("ASVTracking-v3", num_envs=2).unwrapped.config.params == v3
    with pytest.raises(ValueError, match="hull model of ASVTracking-v2"):
        gym.make("ASVTracking-v3", params=own)  # v2's hull on the v3 id


@pytest.mark.parametrize("kwargs, steps", [({"episode_s": 240.0}, 2400), ({"control_dt": 0.05}, 2400),
                                           ({}, 1200), ({"episode_s": 12.0, "control_dt": 0.05}, 240)])
def test_make_and_make_vec_keep_the_envs_own_episode_length(kwargs, steps):
    """Hardening (failed before: the spec's max_episode_steps=1200 cut episode_s=240 and
    control_dt=0.05 at 1200 steps through gym.make's TimeLimit and make_vec's max_episode_steps)."""
    import gymnasium as gym

    import asv_gym  # noqa: F401

    env = gym.make("ASVTracking-v1", sea_state=0, **kwargs)  # calm: zero steering stays on the line
    env.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                 "heading_error_rad": 0.0}})
    a = np.zeros(1, np.float32)
    n, done = 0, False
    while not done:
        _, _, te, tr, _ = env.step(a)
        n += 1
        assert not te
        done = tr
    assert n == steps
    venv = gym.make_vec("ASVTracking-v1", num_envs=2, vectorization_mode="vector_entry_point", sea_state=0,
                        **kwargs)
    venv.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                  "heading_error_rad": 0.0}})
    trunc = [venv.step(np.zeros((2, 1), np.float32))[3].all() for _ in range(steps)]
    assert trunc.index(True) == steps - 1
