"""The single env ``ASVTrackingEnv`` against its docstring: checkers, pickling, seeding, infos,
starting state, the paper scenario, sea-state draws and episode end."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from asv_env_helpers import DR_KWARGS, STEP_INFO_KEYS, assert_step_info_equal, random_actions, single_rollout
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import asv_gym
from asv_gym import ASVTrackingEnv
from asv_gym.physics.sea.layout import W_UN

ACTION_MODES = ("rudder", "rudder_thrust")
# WMO / Douglas significant wave height ranges (m) the docs promise for codes 0-6
WMO_HS_RANGES = {0: (0.0, 0.0), 1: (0.0, 0.1), 2: (0.1, 0.5), 3: (0.5, 1.25), 4: (1.25, 2.5), 5: (2.5, 4.0),
                 6: (4.0, 6.0)}


# ---------------------------------------------------------------- checkers
@pytest.mark.parametrize("trajectory", asv_gym.TRAJECTORY_NAMES)
@pytest.mark.parametrize("action_mode", ACTION_MODES)
def test_gymnasium_and_sb3_env_checkers_pass_without_warnings(action_mode, trajectory):
    env = gym.make("asv_gym:ASVTracking-v1", action_mode=action_mode, trajectory=trajectory, episode_s=5.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped)  # has a spec, so the rgb_array render mode is checked too
        sb3_check_env(env.unwrapped, warn=True)
        sb3_check_env(env, warn=True)
    messages = [str(w.message) for w in caught]
    assert not messages, messages
    assert env.action_space.shape == ((1,) if action_mode == "rudder" else (2,))
    assert env.observation_space.shape == (15 + 2 * 5,)
    assert np.isfinite(env.observation_space.low).all() and np.isfinite(env.observation_space.high).all()


def test_step_flags_are_python_bools_including_the_truncation_step():
    # gymnasium's check_step_determinism asserts `truncated is False`; a numpy bool fails it
    env = ASVTrackingEnv(episode_s=1.0)
    env.reset(seed=0)
    for k in range(1, 11):
        _, reward, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        assert type(terminated) is bool and type(truncated) is bool and type(reward) is float
        assert truncated is (k == 10)


# ---------------------------------------------------------------- pickling
@pytest.mark.parametrize("action_mode", ACTION_MODES)
def test_pickled_env_steps_identically_to_the_original(action_mode):
    kw = {**DR_KWARGS, "action_mode": action_mode}
    env = ASVTrackingEnv(**kw)
    env.reset(seed=11)
    shape = env.action_space.shape
    for a in random_actions(7, shape, seed=1):
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    assert clone is not env
    # continue both through an episode end and an unseeded reset: same actions, same results
    actions = random_actions(45, shape, seed=2)
    runs = []
    for e in (env, clone):
        run, done = [], False
        for a in actions:
            if done:
                obs, info = e.reset()
                run.append((obs, 0.0, False, False, info))
                done = False
                continue
            obs, r, te, tr, info = e.step(a)
            run.append((obs, r, te, tr, info))
            done = te or tr
        runs.append(run)
    n_resets = 0
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(*runs, strict=True):
        assert np.array_equal(o1, o2) and r1 == r2 and te1 == te2 and tr1 == tr2
        assert_step_info_equal(i1, i2)
        n_resets += "sea" in i1
    assert n_resets >= 1
    # the actions reach the unpickled env (its action buffers are not stale copies)
    c2 = pickle.loads(pickle.dumps(env))
    o_left = c2.step(np.full(shape, -1.0, np.float32))[0]
    o_right = env.step(np.full(shape, 1.0, np.float32))[0]
    assert not np.array_equal(o_left, o_right)
    # and a seeded reset of the clone reproduces the original's
    assert np.array_equal(clone.reset(seed=5)[0], env.reset(seed=5)[0])


def test_made_env_with_wrappers_pickles():
    env = gym.make("asv_gym:ASVTracking-v1", episode_s=5.0)
    env.reset(seed=3)
    clone = pickle.loads(pickle.dumps(env))
    a = np.array([0.4], np.float32)
    for _ in range(5):
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        assert np.array_equal(o1, o2) and r1 == r2


# ---------------------------------------------------------------- observation space
@pytest.mark.parametrize("sea_state", asv_gym.SEA_STATE_NAMES)
def test_observations_stay_in_the_declared_space_under_random_actions(sea_state):
    kw = {"sea_state": sea_state, "trajectory": list(asv_gym.TRAJECTORY_NAMES), "episode_s": 5.0,
          "action_mode": "rudder_thrust"}
    venv = asv_gym.ASVTrackingVectorEnv(16, **kw)
    obs, _ = venv.reset(seed=100)
    space = venv.single_observation_space
    elev = []
    for a in random_actions(120, (16, 2), seed=3, scale=1.5):
        obs, _, _, _, info = venv.step(a)
        assert obs.dtype == np.float32
        assert all(space.contains(o) for o in obs), obs[[not space.contains(o) for o in obs]]
        elev.append(info["wave_elevation"])
    env = ASVTrackingEnv(**kw)
    obs, _ = env.reset(seed=7)
    assert env.observation_space.contains(obs)
    for a in random_actions(80, (2,), seed=4, scale=1.5):
        obs, _, te, tr, _ = env.step(a)
        assert env.observation_space.contains(obs), obs
        if te or tr:
            obs, _ = env.reset()
            assert env.observation_space.contains(obs)
    # the rollouts did see the sea: waves everywhere but in flat calm
    calm = asv_gym.get_sea_state(sea_state).code == 0
    assert (np.abs(elev).max() == 0.0) if calm else (np.abs(elev).max() > 0.0)


# ---------------------------------------------------------------- seeding
def test_same_seed_gives_identical_rollouts_and_different_seeds_differ():
    actions = random_actions(150, (2,), seed=9)
    a = single_rollout(ASVTrackingEnv(**DR_KWARGS), 42, actions)
    b = single_rollout(ASVTrackingEnv(**DR_KWARGS), 42, actions)
    c = single_rollout(ASVTrackingEnv(**DR_KWARGS), 43, actions)
    assert np.array_equal(np.array(a["obs"]), np.array(b["obs"]))
    assert np.array_equal(np.array(a["reward"]), np.array(b["reward"]))
    assert a["terminated"] == b["terminated"] and a["truncated"] == b["truncated"]
    for ia, ib in zip(a["info"], b["info"], strict=True):
        assert_step_info_equal(ia, ib)
        assert ia.get("sea") == ib.get("sea") and ia.get("trajectory") == ib.get("trajectory")
    assert sum(a["truncated"]) + sum(a["terminated"]) >= 5  # several episodes
    assert not np.array_equal(a["obs"][0], c["obs"][0])
    assert a["info"][0]["sea"] != c["info"][0]["sea"]
    assert not np.array_equal(np.array(a["obs"]), np.array(c["obs"]))


def test_seeded_reset_reproduces_and_unseeded_reset_continues_the_stream():
    env = ASVTrackingEnv(sea_state=[2, 3, 4], trajectory=["line", "random"])
    o1, i1 = env.reset(seed=5)
    o2, i2 = env.reset()
    o3, i3 = env.reset(seed=5)
    assert np.array_equal(o1, o3) and i1["sea"] == i3["sea"]
    assert not np.array_equal(o1, o2) and i1["sea"] != i2["sea"]


# ---------------------------------------------------------------- infos
def test_step_info_has_every_key_and_agrees_with_the_observation():
    env = ASVTrackingEnv(sea_state=3, trajectory="circle", action_mode="rudder_thrust", episode_s=20.0)
    obs, info = env.reset(seed=2)
    assert {"sea", "trajectory", *STEP_INFO_KEYS} <= set(info)
    dt = env.config.control_dt
    prev = info["position"].copy()
    for k, a in enumerate(random_actions(150, (2,), seed=5), start=1):
        obs, r, te, tr, info = env.step(a)
        assert set(STEP_INFO_KEYS) <= set(info)
        assert info["position"].shape == (3,) and info["euler"].shape == (3,)
        assert info["reference_position"].shape == (2,)
        along, cross = info["along_track_error"], info["cross_track_error"]
        assert obs[0] == np.float32(along) and obs[1] == np.float32(cross)
        assert obs[2] == np.float32(info["heading_error"])
        assert abs(info["heading_error"]) <= math.pi
        assert info["tracking_error"] == pytest.approx(math.hypot(along, cross), rel=1e-12, abs=1e-12)
        assert info["tracking_error"] == pytest.approx(
            float(np.hypot(*(info["position"][:2] - info["reference_position"]))), rel=1e-12, abs=1e-12)
        assert obs[9] == np.float32(info["euler"][0]) and obs[10] == np.float32(info["euler"][1])
        assert obs[11] == np.float32(info["rudder_angle"]) and obs[12] == np.float32(info["thrust_fraction"])
        assert abs(info["rudder_angle"]) <= env.config.params.max_steering_angle_rad + 1e-12
        assert info["time"] == pytest.approx(k * dt) and info["status"] == 0
        # speed over ground ~ distance covered per control step
        moved = float(np.hypot(*(info["position"][:2] - prev[:2]))) / dt
        assert info["speed"] == pytest.approx(moved, rel=0.05)
        prev = info["position"].copy()
        assert not (te or tr)


def test_clock_timing_moves_the_reference_point_at_the_reference_speed():
    env = ASVTrackingEnv(sea_state=0, trajectory="line", reference_timing="clock")
    _, info = env.reset(seed=0)
    u = env.reference_speed_m_s
    for _ in range(30):
        info = env.step(np.zeros(1, np.float32))[4]
    assert info["reference_position"] == pytest.approx([u * info["time"], 0.0], abs=1e-9)
    assert info["time"] == pytest.approx(3.0)


def test_reference_timing_defaults_by_action_mode_and_rejects_unknown_values():
    assert ASVTrackingEnv(action_mode="rudder").config.reference_timing == "hull"
    assert ASVTrackingEnv(action_mode="rudder_thrust").config.reference_timing == "clock"
    with pytest.raises(ValueError, match="'sometimes'.*hull, clock"):
        ASVTrackingEnv(reference_timing="sometimes")


@pytest.mark.parametrize("trajectory", ["line", "circle", "figure8"])
def test_hull_timing_puts_the_reference_point_at_the_hulls_projection_on_the_path(trajectory):
    """Hull timing: along-track error ~0 (the point is the hull's projection), the point never
    moves backwards, and the tracking error is the distance to the path."""
    env = ASVTrackingEnv(sea_state=3, trajectory=trajectory, reference_timing="hull")
    _, info = env.reset(seed=3, options={"initial_state": {"along_track_m": 1.5, "cross_track_m": 3.0}})
    arc = [env.core.arc[0]]
    obs = env.core.obs[0].copy()
    for _ in range(300):
        # a crude PD steering law keeps the hull near the path (positive angle turns to port)
        o = asv_gym.decode_observation(obs)
        a = np.clip(0.2 * o["cross_track_error"] + 1.5 * o["heading_error"] + 2.0 * o["r"], -1, 1)
        obs, _, te, tr, info = env.step(np.array([a], np.float32))
        arc.append(env.core.arc[0])
        assert abs(info["along_track_error"]) < 0.01 * max(1.0, info["tracking_error"]) + 1e-3
        assert info["tracking_error"] == pytest.approx(abs(info["cross_track_error"]), abs=0.02)
        assert not te
    assert np.all(np.diff(arc) >= 0) and arc[-1] > 10.0  # it moved on along the path
    # the point is the closest point of the path (dense search over the table)
    table = env.core.ref[0]
    d = np.hypot(table[:, 0] - info["position"][0], table[:, 1] - info["position"][1])
    assert info["tracking_error"] == pytest.approx(d.min(), abs=0.05)


def test_terminated_when_the_tracking_error_exceeds_max_distance():
    env = ASVTrackingEnv(sea_state=0, max_distance_m=6.0, episode_s=60.0)
    _, info = env.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 5.0,
                                                           "heading_error_rad": math.pi / 2}})
    assert info["tracking_error"] == pytest.approx(5.0)
    errors = []
    for _ in range(100):
        obs, r, te, tr, info = env.step(np.zeros(1, np.float32))
        errors.append(info["tracking_error"])
        assert (info["tracking_error"] > 6.0) == te
        if te:
            break
    assert te and not tr and math.isfinite(r) and info["status"] == 0
    assert len(errors) > 1 and max(errors[:-1]) <= 6.0 < errors[-1]
    assert env.observation_space.contains(obs)


def test_truncated_exactly_at_episode_s():
    # default 120 s = 1200 steps, truncated by the env itself; calm water, so holding the rudder at
    # zero keeps the hull on the line
    env = gym.make("asv_gym:ASVTracking-v1", sea_state=0)
    assert env.spec.max_episode_steps is None
    env.reset(seed=1, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                 "heading_error_rad": 0.0}})
    flags = [env.step(np.zeros(1, np.float32))[2:4] for _ in range(1200)]
    assert not any(te for te, _ in flags)
    assert [k for k, (_, tr) in enumerate(flags, start=1) if tr] == [1200]
    short = ASVTrackingEnv(episode_s=2.5, control_dt=0.05)
    short.reset(seed=0)
    trunc = [short.step(np.zeros(1, np.float32))[3] for _ in range(50)]
    assert trunc.index(True) == 49 and sum(trunc) == 1


# ---------------------------------------------------------------- starting state
def test_paper_scenario_starts_where_the_paper_says():
    # calm water: exactly zeta(0) = [0, 0, pi/18], chi_1(0) = [0, 10, 0]
    calm = ASVTrackingEnv(trajectory="circle", sea_state=0)
    _, info = calm.reset(seed=0, options={"scenario": "paper"})
    assert info["position"] == pytest.approx([0.0, 10.0, 0.0], abs=1e-12)
    assert info["euler"] == pytest.approx([0.0, 0.0, math.pi / 18], abs=1e-12)
    # in the paper's sea the hull floats on the initial wave (heave, roll, pitch about the
    # wave equilibrium), the horizontal start and the yaw are the paper's
    env = ASVTrackingEnv(trajectory="circle", sea_state="paper")
    obs, info = env.reset(seed=0, options={"scenario": "paper"})
    assert info["trajectory"] == "line"
    assert info["position"][:2] == pytest.approx([0.0, 10.0], abs=1e-12)
    assert info["euler"][2] == pytest.approx(math.pi / 18, abs=1e-12)
    assert np.abs(info["euler"][:2]).max() < 0.5 and abs(info["position"][2]) < 1.0
    assert info["cross_track_error"] == pytest.approx(10.0) and info["along_track_error"] == pytest.approx(0.0)
    assert info["heading_error"] == pytest.approx(math.pi / 18) and info["tracking_error"] == pytest.approx(10.0)
    d = asv_gym.decode_observation(obs)
    assert d["along_track_error"] == 0.0 and d["cross_track_error"] == 10.0
    assert d["heading_error"] == np.float32(math.pi / 18)
    assert d["reference_curvature"] == 0.0
    # the hull starts at the reference speed through the water, riding the wave's orbital velocity
    from asv_gym.physics import rotation_matrix

    v_water = env.core.sim.wave[0, W_UN:W_UN + 3]  # NED
    u_water = (rotation_matrix(*info["euler"]).T @ v_water)[0]  # body surge component, eq. 2 transposed
    assert d["u"] == pytest.approx(env.reference_speed_m_s + u_water, rel=1e-6)
    assert info["sea"]["hs_m"] == pytest.approx(0.8) and info["sea"]["tp_s"] == pytest.approx(2.0)
    # same start for every seed
    _, info2 = env.reset(seed=99, options={"scenario": "paper"})
    assert np.array_equal(info2["position"][:2], info["position"][:2]) and info2["euler"][2] == info["euler"][2]


def test_cruise_speed_is_the_documented_1_68_m_s():
    env = ASVTrackingEnv()
    assert env.reference_speed_m_s == pytest.approx(1.68, abs=0.01)
    obs, info = env.reset(seed=0)
    assert obs[13] == np.float32(env.reference_speed_m_s)
    hover = ASVTrackingEnv(trajectory="hover")
    assert hover.reset(seed=0)[0][13] == np.float32(1.0)


def test_random_initial_offsets_lie_in_the_documented_ranges():
    # clock timing: with hull timing a start ahead of the path's origin is absorbed (the
    # reference point starts at the hull's projection)
    env = ASVTrackingEnv(sea_state=0, reference_timing="clock")
    rows = []
    for seed in range(150):
        _, info = env.reset(seed=seed)
        rows.append((info["along_track_error"], info["cross_track_error"], info["heading_error"], info["speed"]))
    a = np.array(rows)
    for col, bound in ((0, 2.0), (1, 5.0), (2, math.pi / 6)):
        assert np.abs(a[:, col]).max() <= bound + 1e-9
        assert a[:, col].min() < -0.8 * bound and a[:, col].max() > 0.8 * bound  # spread over the range
    assert a[:, 3] == pytest.approx(env.reference_speed_m_s)


def test_initial_state_option_sets_the_start():
    env = ASVTrackingEnv(sea_state=0, trajectory="circle", reference_timing="clock")
    init = {"along_track_m": 1.5, "cross_track_m": -3.0, "heading_error_rad": -0.25, "speed_m_s": 0.5}
    obs, info = env.reset(seed=1, options={"initial_state": init})
    assert info["along_track_error"] == pytest.approx(1.5) and info["cross_track_error"] == pytest.approx(-3.0)
    assert info["heading_error"] == pytest.approx(-0.25) and info["speed"] == pytest.approx(0.5)
    # the reference starts at the origin heading north: starboard = +y (east)
    assert info["position"][:2] == pytest.approx([1.5, -3.0])


# ---------------------------------------------------------------- sea states
@pytest.mark.parametrize("code", sorted(WMO_HS_RANGES))
def test_reset_info_sea_hs_lies_in_the_wmo_range(code):
    env = ASVTrackingEnv(sea_state=code)
    hs = []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        sea = info["sea"]
        assert {"code", "hs_m", "tp_s", "direction_rad"} <= set(sea)
        lo, hi = WMO_HS_RANGES[code]
        assert sea["code"] == code and lo <= sea["hs_m"] <= hi
        assert -math.pi <= sea["direction_rad"] <= math.pi
        # fully developed Pierson-Moskowitz peak period Tp = 5.03 sqrt(Hs); 0 in flat calm
        assert sea["tp_s"] == pytest.approx(5.03 * math.sqrt(sea["hs_m"]), rel=2e-3)
        hs.append(sea["hs_m"])
    if code > 0:
        assert len(set(hs)) == len(hs)  # drawn, not fixed


def test_paper_sea_presets_and_wave_direction():
    env = ASVTrackingEnv(sea_state="paper_consistent", wave_direction_rad=0.7)
    sea = env.reset(seed=0)[1]["sea"]
    assert sea["hs_m"] == pytest.approx(0.43) and sea["code"] == 2 and sea["direction_rad"] == 0.7
    sea = env.reset(seed=0, options={"sea_state": "paper", "wave_direction_rad": -1.0})[1]["sea"]
    assert sea["hs_m"] == pytest.approx(0.8) and sea["tp_s"] == pytest.approx(2.0) and sea["direction_rad"] == -1.0


def test_domain_randomisation_draws_from_the_lists():
    env = ASVTrackingEnv(sea_state=[2, 4], trajectory=["circle", "figure8"])
    seen = {(info["sea"]["code"], info["trajectory"]) for info in (env.reset(seed=s)[1] for s in range(30))}
    assert {c for c, _ in seen} == {2, 4} and {t for _, t in seen} == {"circle", "figure8"}
    _, info = env.reset(seed=0, options={"sea_state": 5, "trajectory": "lawnmower"})
    assert info["sea"]["code"] == 5 and info["trajectory"] == "lawnmower"


@pytest.mark.parametrize("along", [-2.0, -0.5, 1.5])
@pytest.mark.parametrize("trajectory", ["line", "circle"])
def test_hull_timing_absorbs_a_start_behind_or_ahead_of_the_origin(along, trajectory):
    """Hardening (failed before for along < 0: the reference point stayed at the path's
    origin, so the tracking error was hypot(along, cross), 3.67 against 3.20 m of cross-track
    error in README's snippet). The projection is exact for the straight backward extension;
    on the circle the Newton projection leaves O(1e-3) m (curvature 1/30 m^-1)."""
    env = ASVTrackingEnv(sea_state=0, trajectory=trajectory)
    _, info = env.reset(seed=0, options={"initial_state": {"along_track_m": along, "cross_track_m": 3.0,
                                                           "heading_error_rad": 0.0}})
    assert abs(info["along_track_error"]) < 1e-2
    assert info["tracking_error"] == pytest.approx(abs(info["cross_track_error"]), abs=1e-2)
    for _ in range(20):
        _, _, _, _, info = env.step(np.zeros(1, np.float32))
        assert info["tracking_error"] == pytest.approx(abs(info["cross_track_error"]), abs=2e-2)
    # clock timing keeps the time-parameterised reference: the offset stays in the error
    clock = ASVTrackingEnv(sea_state=0, reference_timing="clock")
    _, info = clock.reset(seed=0, options={"initial_state": {"along_track_m": along, "cross_track_m": 3.0}})
    assert info["along_track_error"] == pytest.approx(along, abs=1e-9)


def test_config_defaults_are_the_constructors():
    """``TrackingConfig``'s field defaults document the env's defaults: they equal what the
    constructor resolves with no arguments (sea 3, line, rudder, 0.1 / 0.05 s, 120 s, cruise 0.5, ...)."""
    from asv_gym.envs.config import TrackingConfig, make_config

    assert TrackingConfig() == make_config()
    c = TrackingConfig()
    assert (c.sea_state, c.trajectory, c.action_mode, c.control_dt, c.physics_dt, c.episode_s, c.cruise_thrust,
            c.max_distance_m, c.n_preview, c.preview_dt_s, c.reference_timing) == (
        (3,), ("line",), "rudder", 0.1, 0.05, 120.0, 0.5, 50.0, 5, 2.0, "hull")
