"""Golden check of the env's outputs, bit for bit: ``python tests/asv_gym/envs/golden_outputs.py record|check FILE``.

Steps several configurations (single env through ``gym.make`` and the vector env in both autoreset
modes) with seeded random actions (some out of range, so clipping is exercised) and hashes every
observation, reward, termination, truncation and every info key's type, dtype, shape and bytes.
``record`` writes the digests to FILE, ``check`` compares against it. Not a pytest test: the digests
are of one machine's floating point.
"""

from __future__ import annotations

import hashlib
import json
import sys
import warnings
from typing import Any

import gymnasium as gym
import numpy as np

import asv_gym  # noqa: F401

warnings.filterwarnings("ignore", category=DeprecationWarning)

CONFIGS: dict[str, dict[str, Any]] = {
    "default": {},
    "filter": {"wave_model": "filter"},
    "paper_sensors": {"sensors": "paper"},
    "rtk_sensors": {"sensors": "rtk"},
    "current_wind": {"current_m_s": (0.1, 0.4), "wind_m_s": "sea"},
    "faults": {"actuator_faults": {"steering_offset_rad": (-0.1, 0.1), "deadband_rad": 0.02,
                                   "thrust_loss": (0.0, 0.5)}},
    "integral": {"observation_memory": "integral"},
    "rudder_thrust": {"action_mode": "rudder_thrust"},
    "paper_platform_filter": {"conditions": "paper_platform", "wave_model": "filter", "sea_state": 4},
    "terminating": {"max_distance_m": 6.0, "sea_state": 5},
}


def _feed(h: Any, v: Any) -> None:
    if isinstance(v, dict):
        h.update(b"{")
        for k, x in v.items():
            h.update(repr(k).encode())
            _feed(h, x)
        h.update(b"}")
    elif isinstance(v, np.ndarray):
        h.update(f"nd{v.dtype}{v.shape}".encode())
        if v.dtype == object:
            for x in v.ravel():
                _feed(h, x)
        else:
            h.update(np.ascontiguousarray(v).tobytes())
    elif isinstance(v, float):
        h.update(f"float{v.hex()}".encode())
    elif isinstance(v, (np.floating, np.integer, np.bool_)):
        h.update(f"{type(v).__name__}{v!r}".encode())
        h.update(np.asarray(v).tobytes())
    else:
        h.update(f"{type(v).__name__}{v!r}".encode())


def single(name: str, kw: dict[str, Any], steps: int) -> str:
    env = gym.make("asv_gym:ASVTracking-v1", episode_s=15.0, **kw)
    h = hashlib.sha256()
    rng = np.random.default_rng(1)
    out = env.reset(seed=7)
    _feed(h, out)
    for k in range(steps):
        a = rng.uniform(-1.3, 1.3, env.action_space.shape).astype(np.float32)
        if k % 7 == 3:
            a = a.astype(np.float64)
        out = env.step(a)
        _feed(h, out)
        if out[2] or out[3]:
            _feed(h, env.reset())
    env.close()
    return h.hexdigest()


def vector(name: str, kw: dict[str, Any], steps: int, mode: str, n: int) -> str:
    env = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=n, vectorization_mode="vector_entry_point",
                       episode_s=15.0, autoreset_mode=mode, **kw)
    h = hashlib.sha256()
    rng = np.random.default_rng(2)
    _feed(h, env.reset(seed=11))
    for _ in range(steps):
        a = rng.uniform(-1.3, 1.3, env.action_space.shape).astype(np.float32)
        _feed(h, env.step(a))
    env.close()
    return h.hexdigest()


def run() -> dict[str, str]:
    res = {}
    for name, kw in CONFIGS.items():
        res[f"single/{name}"] = single(name, kw, 400)
        for mode in ("NextStep", "SameStep"):
            for n in (1, 5):
                res[f"vector{n}/{mode}/{name}"] = vector(name, kw, 200, mode, n)
    return res


if __name__ == "__main__":
    cmd, path = sys.argv[1], sys.argv[2]
    got = run()
    if cmd == "record":
        with open(path, "w") as f:
            json.dump(got, f, indent=1)
        print(f"recorded {len(got)} digests")
    else:
        with open(path) as f:
            want = json.load(f)
        bad = [k for k in want if want[k] != got.get(k)]
        print(f"{len(want) - len(bad)}/{len(want)} digests equal" + (f"; differ: {bad}" if bad else ""))
        sys.exit(1 if bad else 0)
