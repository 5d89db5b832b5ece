"""Sensor infos: the same keys at every reset and step, a reset saying its own episode's values
(no sample yet, the filter's initial estimate), identical in the single and vector envs through
autoresets (before: a reset after an episode carried the old episode's GPS fix and estimate, the
first reset none of these keys, and NEXT_STEP's values differed from the single env's)."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv

SENSOR_KEYS = {"gps_position", "compass_heading", "gyro_rate", "estimated_position", "estimated_heading"}
KW = {"sensors": "paper", "sea_state": 3, "episode_s": 1.0, "current_m_s": 0.2}


def test_every_reset_and_step_has_the_sensor_keys_and_a_reset_says_its_own_episode() -> None:
    env = ASVTrackingEnv(**KW)
    _, first = env.reset(seed=3)
    assert SENSOR_KEYS <= set(first)
    last = None
    for _ in range(10):
        _, _, term, trunc, last = env.step(np.array([0.2], np.float32))
        assert SENSOR_KEYS <= set(last) and np.isfinite(last["gps_position"]).all()
    assert trunc or term
    _, again = env.reset(seed=4)
    assert set(again) == set(first)
    for k in ("gps_position", "compass_heading", "gyro_rate"):
        assert np.isnan(again[k]).all(), k  # no sample of the new episode yet (not the old episode's)
    np.testing.assert_array_equal(again["estimated_position"], again["position"][:2])  # the known start pose
    assert again["estimated_heading"] == again["euler"][2]
    assert not np.array_equal(again["estimated_position"], last["estimated_position"])


def _keys_equal(a: dict, b: dict, i: int) -> None:
    for k in SENSOR_KEYS:
        np.testing.assert_array_equal(np.asarray(a[k])[i], np.asarray(b[k]), err_msg=k)


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_sub_env_i_has_the_single_env_s_plus_i_sensor_infos_through_autoresets(mode: str) -> None:
    n, seed, steps = 3, 20, 25  # 10 steps an episode: two autoresets
    venv = ASVTrackingVectorEnv(num_envs=n, autoreset_mode=mode, **KW)
    singles = [ASVTrackingEnv(**KW) for _ in range(n)]
    _, vinfo = venv.reset(seed=seed)
    sinfo = [e.reset(seed=seed + i)[1] for i, e in enumerate(singles)]
    for i in range(n):
        _keys_equal(vinfo, sinfo[i], i)
    pending = [False] * n
    rng = np.random.default_rng(0)
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        _, _, term, trunc, vinfo = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:  # NEXT_STEP: this step is sub-env i's reset
                sinfo[i] = e.reset()[1]
                pending[i] = False
            else:
                _, _, te, tr, sinfo[i] = e.step(a[i])
                if te or tr:
                    if mode == "SameStep":
                        for k in SENSOR_KEYS:
                            np.testing.assert_array_equal(vinfo["final_info"][k][i], sinfo[i][k], err_msg=k)
                        sinfo[i] = e.reset()[1]
                    else:
                        pending[i] = True
            _keys_equal(vinfo, sinfo[i], i)


def test_sensor_step_equals_the_public_suite_and_filter_path() -> None:
    """The fused sensor step kernel (``kernel.env_sensor_step``) gives what the
    step kernel -> ``SensorSuite.measure`` -> ``NavigationFilter.update`` -> ``estimated_state`` -> the
    observe kernel give, and the env's measurement, estimate and sensor-info values are theirs."""
    import copy

    from asv_gym.envs import kernel
    from asv_gym.envs.core import C_STATE
    from asv_gym.sensors import estimated_state

    env = ASVTrackingEnv(sensors="paper", sea_state=4)
    env.reset(seed=3)
    for _ in range(30):
        env.step(np.array([0.3], dtype=np.float32))
    core = env.core
    twin = copy.deepcopy(core)
    assert core._sensor_args is not None  # N = 1 takes the fused kernel
    core.advance()
    buf = twin.sim.buf
    twin._step_kernel(*twin._step_args)
    m = twin.suite.measure(twin.sim.state, twin.t)
    e = twin.nav.update(m)
    for k in m:
        np.testing.assert_array_equal(core.measurements[k], m[k], err_msg=k)
    for k in e:
        np.testing.assert_array_equal(core.estimate[k], e[k], err_msg=k)
    sh = buf.copy()
    sh[:, C_STATE:C_STATE + 12] = estimated_state(e)
    obs = np.zeros_like(twin.obs)
    kernel._observe_serial(sh, twin.sim.status, np.zeros(1, dtype=np.bool_), obs, twin.ref, twin.consts)
    np.testing.assert_array_equal(core.obs, obs)
    np.testing.assert_array_equal(core.sensor_values["estimated_heading"], e["heading"])
    np.testing.assert_array_equal(core.sensor_values["gps_position"], m["gps_position"])
