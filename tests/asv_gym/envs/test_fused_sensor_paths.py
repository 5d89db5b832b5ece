"""Sensor mode's compiled paths (``fused_sensors.single_sensor_step``, ``kernel.env_sensor_step`` and its
parallel kernels ``_truth_step_parallel`` / ``_sensor_pass_parallel``) give the bits of the public path: the
step kernel, ``SensorSuite.measure``, ``NavigationFilter.update``, ``estimated_state`` and the observe kernel on
a shadow buffer, one after the other."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from fused_helpers import same_bits as _same
from gymnasium.vector import AutoresetMode

from asv_gym.envs import ASVTrackingEnv, ASVTrackingVectorEnv, kernel
from asv_gym.envs.core import MEASURED_INFO_KEYS, TrackingCore
from asv_gym.physics.simulator import C_STATE
from asv_gym.sensors import estimated_state

CONFIGS = [{"sensors": "paper"}, {"sensors": "paper", "wave_model": "filter"},
           {"sensors": "rtk", "observation_memory": "integral"},
           {"conditions": "paper_platform", "action_mode": "rudder_thrust"},
           {"sensors": "paper", "wave_model": "filter", "max_distance_m": 5.0, "sea_state": 5}]


def _public_advance(core: TrackingCore) -> None:
    """``core.advance`` as the separate public kernels and Python calls compute it (the pre-fusion path)."""
    core._step_kernel(*core._step_args)
    m = core.suite.measure(core.sim.state, core.t)
    e = core.nav.update(m)
    shadow = core.sim.buf.copy()
    shadow[:, C_STATE:C_STATE + 12] = estimated_state(e)
    kernel._observe_serial(shadow, core.sim.status, np.zeros(core.n, np.bool_), core.obs, core.ref, core.consts)
    for k in MEASURED_INFO_KEYS:
        core.sensor_values[k][:] = m[k]
    core.sensor_values["estimated_position"][:] = e["position"]
    core.sensor_values["estimated_heading"][:] = e["heading"]
    core._measurements, core._estimate, core._sensors_pending = m, e, False
    if core._integral:
        core._integrate_cross_track()


def _public(env):
    """``env`` stepping through ``_public_advance`` (the envs' general paths around it)."""
    env.core.advance = lambda: _public_advance(env.core)
    env._fused = False  # the single env: core.advance, not the fused call (the vector env has none with sensors)
    return env


@pytest.mark.parametrize("kw", CONFIGS)
def test_single_env_fused_sensor_step_is_the_public_path(kw):
    fast, slow = ASVTrackingEnv(episode_s=10.0, **kw), _public(ASVTrackingEnv(episode_s=10.0, **kw))
    assert fast._fused and fast.core.c_step is not None  # the C entry point of single_sensor_step
    _same(fast.reset(seed=3), slow.reset(seed=3))
    rng = np.random.default_rng(0)
    for k in range(300):
        a = rng.uniform(-1.5, 1.5, fast.action_space.shape).astype(np.float32)
        out = fast.step(a)
        _same(out, slow.step(a))
        if k % 37 == 0:  # the lazily built dicts are the public path's
            _same(fast.core.measurements, slow.core.measurements)
            _same(fast.core.estimate, slow.core.estimate)
        if out[2] or out[3]:
            _same(fast.reset(), slow.reset())


def test_single_env_sensor_step_without_the_c_entry_and_through_core_advance():
    """The dispatcher-called ``single_sensor_step`` and the general path (``core.advance``: the serial
    ``env_sensor_step``) give the C entry point's bits."""
    envs = [ASVTrackingEnv(sensors="paper", episode_s=5.0) for _ in range(3)]
    envs[1].core.c_step = None
    envs[2]._fused = False
    outs = [e.reset(seed=8) for e in envs]
    rng = np.random.default_rng(2)
    for _ in range(120):
        a = rng.uniform(-1, 1, (1,)).astype(np.float32)
        outs = [e.step(a) for e in envs]
        for o in outs[1:]:
            _same(outs[0], o)
        if outs[0][2] or outs[0][3]:
            outs = [e.reset() for e in envs]


def test_measurements_read_after_a_reset_are_the_last_step_s():
    env = ASVTrackingEnv(sensors="paper")
    env.reset(seed=1)
    for _ in range(12):
        env.step(np.array([0.1], np.float32))
    twin = copy.deepcopy(env)
    env.reset(seed=2)  # the reset rewrites the suite's and the filter's buffers
    _same(env.core.measurements, twin.core.measurements)
    _same(env.core.estimate, twin.core.estimate)


def test_sensor_env_after_pickle_and_deepcopy():
    env = ASVTrackingEnv(sensors="paper")
    env.reset(seed=1)
    a = np.full(1, 0.3, np.float32)
    for _ in range(5):
        env.step(a)
    for other in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert other.core.c_step is not None and other.core.c_table != env.core.c_table
        ref = _public(copy.deepcopy(env))
        for _ in range(20):
            _same(other.step(a), ref.step(a))
        # the sensor infos are views of the (rebound) block the kernels write
        assert other.core.sensor_values["gps_position"].base is other.core._sensor_block


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("n", [3, 256])  # the serial env_sensor_step; the parallel kernels
def test_vector_env_sensor_step_is_the_public_path(n, mode):
    kw = {"conditions": "paper_platform", "episode_s": 1.5, "autoreset_mode": mode}
    fast, slow = ASVTrackingVectorEnv(n, **kw), _public(ASVTrackingVectorEnv(n, **kw))
    if n >= 256 and fast.core.sim.parallel and fast.core._step_kernel is kernel._env_step_parallel:
        assert fast.core._sensor_kernel is kernel._sensor_pass_parallel
    _same(fast.reset(seed=4), slow.reset(seed=4))
    rng = np.random.default_rng(1)
    for _ in range(40):
        a = rng.uniform(-1.5, 1.5, fast.action_space.shape).astype(np.float32)
        _same(fast.step(a), slow.step(a))
    _same(fast.core.measurements, slow.core.measurements)
    _same(fast.core.estimate, slow.core.estimate)
