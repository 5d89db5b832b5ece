"""``gym.make("asv_gym:ASVTracking-v1")`` and ``gym.make_vec`` from a fresh interpreter that has
not imported asv_gym."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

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
    assert env.spec.id == "ASVTracking-v1" and env.spec.max_episode_steps == 1200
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
    assert spec.max_episode_steps == asv_gym.MAX_EPISODE_STEPS == 1200
