"""``asv_gym.planning.copy_vehicle``: a copied vehicle has the same future as its source, bit for
bit, with every disturbance and sensor on, inside one core and into a second core; and no
per-vehicle array escapes the copy rule (an independent walk of the core finds them all)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from asv_gym import ASVTrackingVectorEnv
from asv_gym.envs.core import TrackingCore
from asv_gym.planning import copy_vehicle, vehicle_arrays

N = 7  # as long as the navigation filter's state: its constant tables (nav.p0, nav.q) must be left alone

FULL = {"sea_state": 3, "sensors": "paper", "current_m_s": (0.1, 0.3), "wind_m_s": "sea",
        "actuator_faults": {"steering_offset_rad": (-0.1, 0.1), "deadband_rad": (0.0, 0.02), "thrust_loss": 0.2},
        "observation_memory": "integral", "episode_s": 30.0, "autoreset_mode": AutoresetMode.DISABLED}


def _env(wave_model: str, action_mode: str = "rudder") -> ASVTrackingVectorEnv:
    env = ASVTrackingVectorEnv(N, wave_model=wave_model, action_mode=action_mode, **FULL)
    env.reset(seed=11)
    return env


def all_vehicle_values(root) -> list[tuple[str, object]]:
    """Every array with first axis N and every list of length N reachable from ``root`` through
    any object's attributes, dicts, lists and tuples: written without the planning module's walk,
    so a per-vehicle array the copy rule misses shows up here."""
    found, seen, stack = [], set(), [("core", root)]
    while stack:
        name, v = stack.pop()
        if id(v) in seen or isinstance(v, (str, bytes, int, float, type)) or v is None:
            continue
        seen.add(id(v))
        if isinstance(v, np.ndarray):
            if v.ndim and v.shape[0] == N:
                found.append((name, v))
            continue
        if isinstance(v, list) and len(v) == N:
            found.append((name, v))
        if isinstance(v, dict):
            stack.extend((f"{name}[{k!r}]", x) for k, x in v.items())
        elif isinstance(v, (list, tuple)):
            stack.extend((f"{name}[{j}]", x) for j, x in enumerate(v))
        elif hasattr(v, "__dict__") and not type(v).__module__.startswith(("numba", "numpy")):
            stack.extend((f"{name}.{k}", x) for k, x in vars(v).items())
    return found


def _rows_equal(v, i: int, j: int) -> bool:
    a, b = v[i], v[j]
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    return a is b or a == b


def assert_all_rows_equal(core, src: int, dst) -> None:
    mine = {id(v) for v in vehicle_arrays(core).values()}
    for name, v in all_vehicle_values(core):
        if id(v) not in mine:
            continue  # a constant table of length N (checked in the test)
        for j in dst:
            assert _rows_equal(v, src, j), f"{name} row {j} differs from row {src}"


def _info_equal(a, b, i: int, j: int) -> None:
    for k, v in a.items():
        if isinstance(v, dict):
            _info_equal(v, b[k], i, j)
        elif not k.startswith("_"):
            x = np.asarray(v)
            assert np.array_equal(x[i], np.asarray(b[k])[j]), (k, x[i], np.asarray(b[k])[j])


@pytest.mark.parametrize("wave_model", ["spectral", "filter"])
def test_copies_have_the_source_future_bit_for_bit(wave_model):
    env = _env(wave_model)
    core = env.core
    rng = np.random.default_rng(0)
    for _ in range(20):  # the vehicles' histories differ before the copy
        env.step(rng.uniform(-1, 1, (N, 1)))
    before = {name: np.copy(v) if isinstance(v, np.ndarray) else list(v) for name, v in all_vehicle_values(core)}
    dst = np.arange(1, N)
    copy_vehicle(core, 0, dst)
    assert not np.array_equal(before["core.sim.state"][1:], core.sim.state[1:])
    # no per-vehicle array of the core escapes the rule: what the copy leaves out has the same
    # length in a core of N + 1 vehicles (a constant table), and is left as it was
    mine = {id(v) for v in vehicle_arrays(core).values()}
    bigger = dict(all_vehicle_values(TrackingCore(N + 1, env.config)))
    missed = [name for name, v in all_vehicle_values(core) if id(v) not in mine]
    assert {"core.nav.p0", "core.nav.q"} <= set(missed)
    for name in missed:
        assert name in bigger and len(bigger[name]) == N, f"per-vehicle value not copied: {name}"
        assert np.array_equal(before[name], dict(all_vehicle_values(core))[name]), name
    assert_all_rows_equal(core, 0, dst)
    for _ in range(100):
        a = np.repeat(rng.uniform(-1, 1, (1, 1)), N, axis=0)
        obs, r, term, trunc, info = env.step(a)
        assert not term.any() and not trunc.any()
        for j in dst:
            assert np.array_equal(obs[0], obs[j]) and r[0] == r[j]
            _info_equal(info, info, 0, j)
    assert_all_rows_equal(core, 0, dst)
    assert info["estimated_position"][0].tolist() != info["position"][0, :2].tolist()  # sensors were on


def test_copy_into_a_second_core_of_the_same_config():
    env = _env("spectral", "rudder_thrust")
    rng = np.random.default_rng(1)
    for _ in range(15):
        env.step(rng.uniform(-1, 1, (N, 2)))
    planner = TrackingCore(3, env.config)  # never reset nor stepped: no measurements yet
    copy_vehicle(env.core, 4, np.arange(3), planner)
    for _ in range(50):
        a = rng.uniform(-1, 1, (1, 2))
        obs, r, *_ = env.step(np.repeat(a, N, axis=0))
        planner.set_actions(np.repeat(a, 3, axis=0))
        planner.advance()
        for j in range(3):
            assert np.array_equal(planner.obs[j], obs[4]) and planner.reward[j] == r[4]
        _info_equal(env.core.batch_info(), planner.batch_info(), 4, 2)
    mine = vehicle_arrays(env.core)
    theirs = vehicle_arrays(planner)
    assert set(mine) == set(theirs)
    for path, v in mine.items():
        assert _rows_equal_across(v, theirs[path]), path


def _rows_equal_across(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return np.array_equal(a[4], b[1], equal_nan=a.dtype.kind == "f")
    x, y = a[4], b[1]
    return np.array_equal(x, y) if isinstance(x, np.ndarray) else (x is y or x == y)


def test_bad_indices_and_mismatched_cores_raise():
    env = _env("spectral")
    with pytest.raises(ValueError, match=r"src = 7 must be a vehicle index in \[0, 6\]"):
        copy_vehicle(env.core, 7, 1)
    with pytest.raises(ValueError, match=r"dst = \[1, 9\] must be vehicle indices in \[0, 6\]"):
        copy_vehicle(env.core, 0, [1, 9])
    import dataclasses

    bare = TrackingCore(2, dataclasses.replace(env.config, sensors=None))
    with pytest.raises(ValueError, match="dst_core lacks per-vehicle values"):
        copy_vehicle(env.core, 0, [0, 1], bare)
    copy_vehicle(env.core, 0, [0, 1], bare, strict=False)
    assert np.array_equal(bare.sim.buf[1], env.core.sim.buf[0])
