"""Bad inputs raise the documented error with a message naming the bad value; out-of-range
actions are clipped."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv, RewardWeights

SEA_VALID = re.escape("'paper', 'paper_consistent'")


# ---------------------------------------------------------------- actions
@pytest.mark.parametrize("bad", [np.array([np.nan], np.float32), np.array([np.inf]), [-np.inf], (float("nan"),)])
def test_non_finite_action_raises_value_error(bad):
    env = ASVTrackingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"contains NaN or inf"):
        env.step(bad)
    # the env is still usable and the bad step changed nothing
    twin = ASVTrackingEnv()
    twin.reset(seed=0)
    assert np.array_equal(env.step(np.zeros(1, np.float32))[0], twin.step(np.zeros(1, np.float32))[0])


def test_non_finite_thrust_raises_value_error():
    env = ASVTrackingEnv(action_mode="rudder_thrust")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=re.escape("[0.5, nan]")):
        env.step(np.array([0.5, np.nan], np.float32))


@pytest.mark.parametrize(("mode", "bad", "shape"), [
    ("rudder", np.zeros(2, np.float32), "(2,)"),
    ("rudder", 0.3, "()"),
    ("rudder", np.zeros((1, 1)), "(1, 1)"),
    ("rudder_thrust", [0.1], "(1,)"),
    ("rudder_thrust", np.zeros(3), "(3,)"),
])
def test_wrong_action_shape_raises_value_error_naming_both_shapes(mode, bad, shape):
    env = ASVTrackingEnv(action_mode=mode)
    env.reset(seed=0)
    expected = "(1,)" if mode == "rudder" else "(2,)"
    with pytest.raises(ValueError, match=re.escape(f"shape {shape} does not match the action space shape {expected}")):
        env.step(bad)


@pytest.mark.parametrize(("mode", "big", "clipped"), [
    ("rudder", [5.0], [1.0]),
    ("rudder", [-7.5], [-1.0]),
    ("rudder_thrust", [3.0, -9.0], [1.0, -1.0]),
    ("rudder_thrust", [-2.0, 4.0], [-1.0, 1.0]),
])
def test_out_of_range_actions_are_clipped(mode, big, clipped):
    envs = [ASVTrackingEnv(action_mode=mode, sea_state=3) for _ in range(3)]
    for e in envs:
        e.reset(seed=12)
    for _ in range(15):
        o_big, r_big, _, _, i_big = envs[0].step(np.array(big, np.float32))
        o_clip, r_clip, _, _, i_clip = envs[1].step(np.array(clipped, np.float32))
        o_half = envs[2].step(np.array(clipped, np.float32) * 0.5)[0]
        assert np.array_equal(o_big, o_clip) and r_big == r_clip
        assert np.array_equal(i_big["position"], i_clip["position"])
    assert not np.array_equal(o_big, o_half)  # the action does matter


def test_list_tuple_and_float64_actions_act_like_float32_arrays():
    envs = [ASVTrackingEnv(action_mode="rudder_thrust") for _ in range(4)]
    for e in envs:
        e.reset(seed=1)
    for a in (0.25, -0.5, 0.75):
        obs = [envs[0].step(np.array([a, a], np.float32))[0], envs[1].step([a, a])[0],
               envs[2].step((a, a))[0], envs[3].step(np.array([a, a], np.float64))[0]]
        for o in obs[1:]:
            assert np.array_equal(o, obs[0])


def test_step_before_reset_raises_runtime_error():
    with pytest.raises(RuntimeError, match=r"reset\(\)"):
        ASVTrackingEnv().step(np.zeros(1, np.float32))
    with pytest.raises(RuntimeError, match=r"reset\(\)"):
        ASVTrackingVectorEnv(2).step(np.zeros((2, 1), np.float32))


# ---------------------------------------------------------------- constructor
@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"sea_state": 7}, "unknown sea state 7; valid: WMO codes 0-6 or " + SEA_VALID),
    ({"sea_state": "storm"}, "unknown sea state 'storm'; valid: WMO codes 0-6 or " + SEA_VALID),
    ({"sea_state": -1}, "unknown sea state -1"),
    ({"sea_state": 3.5}, r"unknown sea state 3\.5; valid: WMO codes 0-6 \(integral floats too\) or 'paper', "
                         r"'paper_consistent'$"),
    ({"sea_state": True}, "unknown sea state True"),
    ({"sea_state": [3, "storm"]}, "unknown sea state 'storm'"),
    ({"sea_state": []}, "sea_state: empty list"),
    ({"trajectory": "spiral"}, "unknown trajectory 'spiral'; valid: line, circle, lawnmower, figure8, random, hover"),
    ({"trajectory": []}, "trajectory: empty list"),
    ({"action_mode": "throttle"}, "unknown action_mode 'throttle'; valid: rudder, rudder_thrust"),
    ({"control_dt": 0.0}, r"control_dt = 0.0 must be in"),
    ({"control_dt": -0.1}, r"control_dt = -0.1 must be in"),
    ({"control_dt": math.nan}, r"control_dt = nan must be in"),
    ({"control_dt": 2.0}, r"control_dt = 2.0 must be in"),
    ({"control_dt": 0.125}, r"control_dt = 0.125 s must be a positive whole multiple of physics_dt = 0.05"),
    ({"physics_dt": 0.07}, r"physics_dt = 0.07 s must be in \(0, 0.05\]"),
    ({"physics_dt": 0.0}, r"physics_dt = 0.0 s must be in"),
    ({"episode_s": 0.5}, r"episode_s = 0.5 must be in"),
    ({"episode_s": math.inf}, r"episode_s = inf must be in"),
    ({"cruise_thrust": 1.5}, r"cruise_thrust = 1.5 must be in"),
    ({"max_distance_m": 0.5}, r"max_distance_m = 0.5 must be in"),
    ({"n_preview": -1}, r"n_preview = -1 must be an integer"),
    ({"n_preview": 2.5}, r"n_preview = 2.5 must be an integer"),
    ({"n_preview": 21}, r"n_preview = 21 must be an integer"),
    ({"preview_dt_s": 0.0}, r"preview_dt_s = 0.0 must be in"),
    ({"wave_direction_rad": math.nan}, r"wave_direction_rad = nan must be finite"),
    ({"render_mode": "humans"}, r"unknown render_mode 'humans'"),
])
@pytest.mark.parametrize("cls", [ASVTrackingEnv, ASVTrackingVectorEnv])
def test_bad_constructor_argument_raises_value_error_naming_it(cls, kwargs, pattern):
    with pytest.raises(ValueError, match="^" + pattern):  # the message starts with the bad argument
        cls(**kwargs)


def test_wrong_types_for_params_and_reward_raise_type_error():
    with pytest.raises(TypeError, match="params must be a KayakParams, got str"):
        ASVTrackingEnv(params="x")
    with pytest.raises(TypeError, match="reward must be a RewardWeights, got dict"):
        ASVTrackingEnv(reward={"scale_m": 1.0})
    ASVTrackingEnv(reward=RewardWeights(scale_m=1.0))  # the right type is fine


def test_numpy_integer_sea_state_is_accepted():
    _, info = ASVTrackingEnv(sea_state=np.int64(4)).reset(seed=0)
    assert info["sea"]["code"] == 4


# ---------------------------------------------------------------- reset options
@pytest.mark.parametrize(("options", "pattern"), [
    ({"bogus": 1}, r"unknown reset option\(s\) \['bogus'\]"),
    ({"sea_state": "storm"}, "unknown sea state 'storm'"),
    ({"sea_state": 7}, "unknown sea state 7"),
    ({"trajectory": "spiral"}, "unknown trajectory 'spiral'; valid: line"),
    ({"scenario": "bogus"}, "unknown scenario 'bogus'; valid: paper"),
    ({"initial_state": {"roll": 0.1}}, r"unknown initial_state key\(s\) \['roll'\]; valid: along_track_m"),
    ({"initial_state": {"cross_track_m": math.nan}}, r"initial_state\['cross_track_m'\] = nan must be finite"),
    ({"initial_state": {"cross_track_m": 60.0}}, "must be within max_distance_m = 50.0"),
])
@pytest.mark.parametrize("vector", [False, True])
def test_bad_reset_option_raises_value_error_naming_it(vector, options, pattern):
    env = ASVTrackingVectorEnv(2) if vector else ASVTrackingEnv()
    with pytest.raises(ValueError, match=pattern):
        env.reset(seed=0, options=options)


# ---------------------------------------------------------------- wave model and database
@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"wave_model": "jonswap"}, r"unknown wave_model 'jonswap'; valid: 'filter', 'spectral'"),
    ({"n_wave_components": 0}, r"n_wave_components = 0 must be an integer in \[1, 512\]"),
    ({"n_wave_components": 2.5}, r"n_wave_components = 2.5"),
    ({"n_wave_components": True}, r"n_wave_components = True"),
    ({"wave_spreading_s": 0.5}, r"wave_spreading_s = 0.5 must be a number >= 1"),
    ({"wave_spreading_s": math.nan}, r"wave_spreading_s = nan"),
])
@pytest.mark.parametrize("cls", [ASVTrackingEnv, ASVTrackingVectorEnv])
def test_bad_wave_arguments_raise_value_error_naming_them(cls, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        cls(**kwargs)


def test_a_users_database_file_is_used_and_a_missing_one_is_named(tmp_path):
    """KayakParams(hydro_database=FILE) loads the user's own database (here a copy of the
    shipped one: the same episode bit for bit); a missing file is a ValueError naming it."""
    import shutil

    from asv_gym import KayakParams
    from asv_gym.physics.hull.database import DEFAULT_DATABASE_PATH

    own = tmp_path / "my_hull.npz"
    shutil.copy(DEFAULT_DATABASE_PATH, own)
    runs = []
    for p in (None, KayakParams(hydro_database=str(own))):
        env = ASVTrackingEnv(sea_state=4, params=p)
        env.reset(seed=3)
        runs.append([env.step(np.array([0.2], np.float32))[0] for _ in range(20)])
    assert np.array_equal(np.array(runs[0]), np.array(runs[1]))
    with pytest.raises(ValueError, match="nope.npz"):
        KayakParams(hydro_database=str(tmp_path / "nope.npz"))
# ---------------------------------------------------------------- hardening: constructor types and values
# Each test below failed before the fix (the values were accepted, or raised a Python-internals
# message); a few cases that already held (reward={}, a short seed list, sea_state=3.5) sit beside them.
@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"control_dt": True}, r"control_dt = True must be a real number, not bool"),
    ({"episode_s": True}, r"episode_s = True must be a real number, not bool"),
    ({"episode_s": "120"}, r"episode_s = '120' must be a real number, not str"),
    ({"cruise_thrust": np.bool_(True)}, r"cruise_thrust = np.True_ must be a real number"),
    ({"n_preview": True}, r"n_preview = True must be an integer in \[0, 20\], not bool"),
    ({"n_preview": "5"}, r"n_preview = '5' must be an integer"),
    ({"physics_dt": "0.05"}, r"physics_dt = '0.05' must be a real number, not str"),
    ({"wave_direction_rad": True}, r"wave_direction_rad = True must be a real number"),
    ({"wave_direction_rad": "north"}, r"wave_direction_rad = 'north' must be a real number"),
    ({"params": {}}, r"params must be a KayakParams, got dict"),
    ({"reward": {}}, r"reward must be a RewardWeights, got dict"),
    ({"sea_state": None}, r"sea_state None must be a WMO code 0-6 or a preset name, not NoneType"),
    ({"trajectory": 3}, r"trajectory 3 must be a name \(str\), not int"),
])
@pytest.mark.parametrize("cls", [ASVTrackingEnv, ASVTrackingVectorEnv])
def test_wrong_types_raise_type_error_naming_the_argument(cls, kwargs, pattern):
    with pytest.raises(TypeError, match=pattern):
        cls(**kwargs)


@pytest.mark.parametrize("cls", [ASVTrackingEnv, ASVTrackingVectorEnv])
def test_physics_dt_message_shows_the_value_given(cls):
    # before: "physics_dt = 0.1 s must be in (0, 0.05]", the value after clamping to control_dt
    with pytest.raises(ValueError, match=re.escape("physics_dt = 0.2 s must be in (0, 0.05]")):
        cls(physics_dt=0.2)
    with pytest.raises(ValueError, match=re.escape("physics_dt = nan s must be in (0, 0.05]")):
        cls(physics_dt=math.nan)


@pytest.mark.parametrize("same", [3, "3", 3.0, np.int64(3), np.float32(3.0)])
def test_one_rule_for_sea_state_values(same):
    """An int code, its string and an integral float are one sea (before: 3.0 was rejected)."""
    ref = ASVTrackingEnv(sea_state=3)
    env = ASVTrackingEnv(sea_state=same)
    assert env.config.sea_state == (3,) and type(env.config.sea_state[0]) is int
    o1, i1 = ref.reset(seed=5)
    o2, i2 = env.reset(seed=5)
    assert np.array_equal(o1, o2) and i1["sea"] == i2["sea"]
    _, i3 = ref.reset(seed=5, options={"sea_state": same})
    assert i3["sea"] == i1["sea"]
    assert ASVTrackingEnv(sea_state=["paper", 2.0]).config.sea_state == ("paper", 2)


@pytest.mark.parametrize(("options", "exc", "pattern"), [
    ({"wave_direction_rad": math.nan}, ValueError, r'^options\["wave_direction_rad"\] = nan must be finite or None'),
    ({"wave_direction_rad": math.inf}, ValueError, r'^options\["wave_direction_rad"\] = inf must be finite or None'),
    ({"wave_direction_rad": "east"}, TypeError, r"must be a real number, not str"),
    ({"initial_state": {"speed_m_s": 1e6}}, ValueError,
     re.escape("initial_state['speed_m_s'] = 1000000.0 must be in [0, 5] m/s")),
    ({"initial_state": {"speed_m_s": -50}}, ValueError,
     re.escape("initial_state['speed_m_s'] = -50 must be in [0, 5]")),
    ({"initial_state": {"heading_error_rad": 1e300}}, ValueError,
     re.escape("initial_state['heading_error_rad'] = 1e+300 must be in [-3.14159, 3.14159] rad")),
    ({"initial_state": {"along_track_m": -50.0}}, ValueError,
     re.escape("initial_state['along_track_m'] = -50.0 must be in (-50, 50) m")),
    ({"initial_state": {"cross_track_m": True}}, TypeError, r"initial_state\['cross_track_m'\] = True must be a real"),
    ({"initial_state": {"cross_track_m": "1"}}, TypeError, r"must be a real number, not str"),
    ({"initial_state": [1.0]}, TypeError, r"initial_state must be a dict"),
    ({"sea_state": 3.5}, ValueError, r"unknown sea state 3.5"),
    ({"sea_state": None}, TypeError, r"sea_state None must be"),
])
@pytest.mark.parametrize("vector", [False, True])
def test_bad_reset_options_are_rejected_like_the_constructor(vector, options, exc, pattern):
    env = ASVTrackingVectorEnv(2) if vector else ASVTrackingEnv()
    with pytest.raises(exc, match=pattern):
        env.reset(seed=0, options=options)


def test_a_valid_wave_direction_and_initial_speed_in_reset_are_used():
    env = ASVTrackingEnv(sea_state=3)
    obs, info = env.reset(seed=0, options={"wave_direction_rad": 1.0, "initial_state": {"speed_m_s": 0.0}})
    # at rest in the water: the speed over ground is the wave's orbital velocity at the hull
    un, ue = env.core.sim.wave[0, 4], env.core.sim.wave[0, 5]  # W_UN, W_UE
    assert info["sea"]["direction_rad"] == 1.0 and info["speed"] == pytest.approx(math.hypot(un, ue), rel=0.05)


@pytest.mark.parametrize("action", [np.array([True]), [True], np.array(["0.1"]), np.array([None])])
@pytest.mark.parametrize("vector", [False, True])
def test_bool_and_non_numeric_actions_raise_type_error(vector, action):
    env = ASVTrackingVectorEnv(1) if vector else ASVTrackingEnv()
    env.reset(seed=0)
    a = np.asarray(action).reshape(1, 1) if vector else action
    with pytest.raises(TypeError, match="must hold real numbers in \\[-1, 1\\]"):
        env.step(a)
    env.step(np.zeros((1, 1) if vector else 1, np.int64))  # integer actions are numbers: fine


@pytest.mark.parametrize(("seed", "exc", "pattern"), [
    (1.5, TypeError, r"seed = 1.5 must be None, a non-negative int or a list of 2 ints / None, not float"),
    (True, TypeError, r"seed = True must be None"),
    ("7", TypeError, r"seed = '7' must be None"),
    ([0, 1.5], TypeError, r"seed 1.5 must be a non-negative int or None, not float"),
    ([0, -1], ValueError, r"seed -1 must be a non-negative int"),
    ([0], ValueError, r"got 1 seeds for 2 envs"),
])
def test_vector_env_bad_seed_gets_a_clear_message(seed, exc, pattern):
    env = ASVTrackingVectorEnv(2)
    with pytest.raises(exc, match=pattern):
        env.reset(seed=seed)


def test_vector_env_counts_reject_bools():
    with pytest.raises(TypeError, match="num_envs = True must be an integer >= 1, not bool"):
        ASVTrackingVectorEnv(True)
    with pytest.raises(TypeError, match="max_episode_steps = 2.0 must be an integer"):
        ASVTrackingVectorEnv(2, max_episode_steps=2.0)


@pytest.mark.parametrize(("name", "lo", "hi"), [
    ("control_dt", 1e-3, 1.0), ("episode_s", 1.0, 3600.0), ("cruise_thrust", 0.05, 1.0),
    ("max_distance_m", 1.0, 1e3), ("preview_dt_s", 0.1, 30.0)])
def test_numeric_arguments_accept_their_closed_range_and_name_it_outside(name, lo, hi):
    from asv_gym.envs.config import make_config

    for v in (lo, hi):
        assert getattr(make_config(**{name: v}), name) == v
    for v in (lo * 0.99, hi * 1.01):
        with pytest.raises(ValueError, match=rf"^{name} = {re.escape(repr(v))} must be in "
                                             rf"\[{re.escape(repr(lo))}, {re.escape(repr(hi))}\]$"):
            make_config(**{name: v})


def test_wave_component_count_accepts_1_to_512():
    from asv_gym.envs.config import make_config

    for n in (1, 512):
        assert make_config(n_wave_components=n).n_wave_components == n
    for n in (0, 513):
        with pytest.raises(ValueError, match=rf"^n_wave_components = {n} must be an integer in \[1, 512\]$"):
            make_config(n_wave_components=n)
