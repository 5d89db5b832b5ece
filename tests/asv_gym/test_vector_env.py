"""The native vector env ``ASVTrackingVectorEnv``: seeding s + i against the single env (with
autoresets, serial and parallel kernels), the three autoreset modes against gymnasium's own
SyncVectorEnv, infos with ``_key`` masks, and ``gym.make_vec``."""

from __future__ import annotations

import copy
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from asv_env_helpers import DR_KWARGS, STEP_INFO_KEYS, assert_step_info_equal, random_actions
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import asv_gym
from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.physics.simulator import PARALLEL_THRESHOLD


def _sync(n: int, mode: AutoresetMode, **kw) -> SyncVectorEnv:
    return SyncVectorEnv([lambda: ASVTrackingEnv(**kw) for _ in range(n)], autoreset_mode=mode)


# ---------------------------------------------------------------- seeding s + i
@pytest.mark.parametrize("num_envs", [8, PARALLEL_THRESHOLD])
def test_sub_env_i_equals_a_single_env_seeded_s_plus_i_across_autoresets(num_envs):
    venv = ASVTrackingVectorEnv(num_envs, **DR_KWARGS)
    assert venv.core.sim.parallel == (num_envs >= PARALLEL_THRESHOLD)
    idx = list(range(8)) if num_envs <= 8 else [0, 1, 2, 3, 97, 128, 200, num_envs - 1]
    singles = {i: ASVTrackingEnv(**DR_KWARGS) for i in idx}
    seed = 1234
    vobs, vinfo = venv.reset(seed=seed)
    for i, env in singles.items():
        obs, info = env.reset(seed=seed + i)
        assert np.array_equal(obs, vobs[i])
        assert_step_info_equal(info, {k: vinfo[k][i] for k in STEP_INFO_KEYS})
        assert info["trajectory"] == vinfo["trajectory"][i]
        assert all(info["sea"][k] == vinfo["sea"][k][i] for k in info["sea"])
    done = dict.fromkeys(idx, False)
    n_autoresets = 0
    vterm_total = 0
    actions = random_actions(70, (num_envs, 2), seed=6, scale=1.3)
    for a in actions:
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        vterm_total += int(vterm.sum())
        for i, env in singles.items():
            if done[i]:
                # NEXT_STEP: this step is the reset, the action is ignored
                obs, info = env.reset()
                rew, term, trunc = 0.0, False, False
                n_autoresets += 1
                assert all(info["sea"][k] == vinfo["sea"][k][i] for k in info["sea"])
            else:
                obs, rew, term, trunc, info = env.step(a[i])
            assert np.array_equal(obs, vobs[i]), (i, obs, vobs[i])
            assert rew == vrew[i] and term == vterm[i] and trunc == vtrunc[i]
            assert_step_info_equal(info, {k: vinfo[k][i] for k in STEP_INFO_KEYS})
            done[i] = term or trunc
    assert n_autoresets >= 2 * len(idx)  # every compared sub-env was reset at least twice
    assert vterm_total > 0  # terminations happened too


def test_seed_list_and_none_entries():
    venv = ASVTrackingVectorEnv(3, **DR_KWARGS)
    obs, _ = venv.reset(seed=[7, 70, 700])
    for i, s in enumerate((7, 70, 700)):
        assert np.array_equal(obs[i], ASVTrackingEnv(**DR_KWARGS).reset(seed=s)[0])
    again, _ = venv.reset(seed=[7, None, 700])
    assert np.array_equal(again[0], obs[0]) and np.array_equal(again[2], obs[2])
    assert not np.array_equal(again[1], obs[1])  # unseeded: continues its stream
    with pytest.raises(ValueError, match="2 seeds for 3 envs"):
        venv.reset(seed=[1, 2])


def test_same_seed_same_vector_rollout_and_different_seed_differs():
    actions = random_actions(60, (6, 2), seed=2)

    def roll(seed):
        venv = ASVTrackingVectorEnv(6, **DR_KWARGS)
        out = [venv.reset(seed=seed)[0]]
        rews, infos = [], []
        for a in actions:
            o, r, te, tr, info = venv.step(a)
            out.append(o)
            rews.append(r)
            infos.append(info)
        return np.array(out), np.array(rews), infos

    o1, r1, i1 = roll(3)
    o2, r2, i2 = roll(3)
    o3, _, _ = roll(4)
    assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
    for a, b in zip(i1, i2, strict=True):
        assert_step_info_equal(a, b)
    assert not np.array_equal(o1[0], o3[0])


# ---------------------------------------------------------------- autoreset modes vs SyncVectorEnv
def test_next_step_matches_sync_vector_env_and_ignores_the_action_on_the_reset_step():
    n = 6
    native = ASVTrackingVectorEnv(n, autoreset_mode=AutoresetMode.NEXT_STEP, **DR_KWARGS)
    sync = _sync(n, AutoresetMode.NEXT_STEP, **DR_KWARGS)
    assert native.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    o_n, _ = native.reset(seed=21)
    o_s, _ = sync.reset(seed=21)
    assert np.array_equal(o_n, o_s)
    prev_done = np.zeros(n, bool)
    n_reset_steps = 0
    for a in random_actions(70, (n, 2), seed=8):
        if prev_done.any():
            # the reset step ignores the finished sub-envs' actions: any action, same result
            twin = copy.deepcopy(native)
            b = a.copy()
            b[prev_done] = -b[prev_done] + 0.5
            o_twin = twin.step(b)[0]
        o_n, r_n, te_n, tr_n, info_n = native.step(a)
        o_s, r_s, te_s, tr_s, info_s = sync.step(a)
        assert np.array_equal(o_n, o_s) and np.array_equal(r_n, r_s)
        assert np.array_equal(te_n, te_s) and np.array_equal(tr_n, tr_s)
        for k in STEP_INFO_KEYS:
            assert np.array_equal(info_n[k], info_s[k]), k
            assert info_n[f"_{k}"].all()
        if prev_done.any():
            assert np.array_equal(o_twin[prev_done], o_n[prev_done])
            assert (r_n[prev_done] == 0.0).all() and not te_n[prev_done].any() and not tr_n[prev_done].any()
            assert (info_n["time"][prev_done] == 0.0).all()
            n_reset_steps += 1
        prev_done = te_n | tr_n
    assert n_reset_steps >= 3


def test_same_step_final_masks_mark_only_the_finished_sub_envs():
    # sub-envs 0, 1 and 3 start beyond the 3 m limit, sub-env 2 inside it: a partial done
    env = ASVTrackingVectorEnv(4, autoreset_mode="SameStep", sea_state=0, max_distance_m=3.0)
    env.reset(seed=1)
    _, _, te, tr, info = env.step(np.zeros((4, 1)))
    done = te | tr
    assert done.any() and not done.all()
    assert np.array_equal(info["_final_obs"], done) and np.array_equal(info["_final_info"], done)
    for k in STEP_INFO_KEYS:
        assert np.array_equal(info["final_info"][f"_{k}"], done), k
    assert info["_tracking_error"].all()  # the reset step's own info: every sub-env has it


def test_same_step_matches_sync_vector_env_with_final_obs_and_final_info():
    n = 6
    native = ASVTrackingVectorEnv(n, autoreset_mode="SameStep", **DR_KWARGS)
    sync = _sync(n, AutoresetMode.SAME_STEP, **DR_KWARGS)
    # a DISABLED twin shows what each sub-env "would have returned" on its last step
    plain = ASVTrackingVectorEnv(n, autoreset_mode=AutoresetMode.DISABLED, **DR_KWARGS)
    assert native.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert np.array_equal(native.reset(seed=5)[0], sync.reset(seed=5)[0])
    plain.reset(seed=5)
    n_final = 0
    for a in random_actions(70, (n, 2), seed=9):
        p_obs, p_rew, p_te, p_tr, p_info = plain.step(a)
        o_n, r_n, te_n, tr_n, info_n = native.step(a)
        o_s, r_s, te_s, tr_s, info_s = sync.step(a)
        assert np.array_equal(o_n, o_s) and np.array_equal(r_n, r_s)
        assert np.array_equal(te_n, te_s) and np.array_equal(tr_n, tr_s)
        assert np.array_equal(r_n, p_rew) and np.array_equal(te_n, p_te) and np.array_equal(tr_n, p_tr)
        done = te_n | tr_n
        if not done.any():
            assert "final_obs" not in info_n
            assert np.array_equal(o_n, p_obs)
            continue
        n_final += int(done.sum())
        assert np.array_equal(info_n["_final_obs"], done) and np.array_equal(info_n["_final_info"], done)
        assert np.array_equal(info_s["_final_obs"], done)
        for i in np.flatnonzero(done):
            assert np.array_equal(info_n["final_obs"][i], p_obs[i])
            assert np.array_equal(info_n["final_obs"][i], info_s["final_obs"][i])
            for k in STEP_INFO_KEYS:
                assert np.array_equal(info_n["final_info"][k][i], p_info[k][i]), k
                assert np.array_equal(info_n["final_info"][k][i], info_s["final_info"][k][i]), k
                assert info_n["final_info"][f"_{k}"][i]
            # the returned obs / info are the reset ones
            assert info_n["time"][i] == 0.0 and not np.array_equal(o_n[i], p_obs[i])
        assert not info_n["final_info"]["_tracking_error"][~done].any()
        assert all(info_n["final_obs"][i] is None for i in np.flatnonzero(~done))
        assert np.array_equal(o_n[~done], p_obs[~done])
        # keep the DISABLED twin in step: reset the finished ones with the same generators
        plain.reset(options={"reset_mask": done})
    assert n_final >= 6


def test_disabled_raises_on_a_finished_sub_env_and_reset_mask_resets_only_those():
    n = 4
    kw = {**DR_KWARGS, "trajectory": "line", "sea_state": 2}
    native = ASVTrackingVectorEnv(n, autoreset_mode=AutoresetMode.DISABLED, **kw)
    sync = _sync(n, AutoresetMode.DISABLED, **kw)
    native.reset(seed=0)
    sync.reset(seed=0)
    a = np.zeros((n, 2), np.float32)
    for _ in range(20):  # 2 s episodes: all truncate at step 20
        o_n, _, te, tr, _ = native.step(a)
        o_s, *_ = sync.step(a)
        assert np.array_equal(o_n, o_s)
    assert (tr | te).all()
    with pytest.raises(RuntimeError, match=r"sub-envs \[0, 1, 2, 3\] finished"):
        native.step(a)
    mask = np.array([True, False, True, False])
    before = o_n.copy()
    o_n, info = native.reset(options={"reset_mask": mask})
    o_s, _ = sync.reset(options={"reset_mask": mask})
    assert np.array_equal(o_n, o_s)
    assert np.array_equal(o_n[~mask], before[~mask]) and not np.array_equal(o_n[mask], before[mask])
    assert (info["time"][mask] == 0.0).all() and (info["time"][~mask] == pytest.approx(2.0))
    with pytest.raises(RuntimeError, match=r"sub-envs \[1, 3\] finished"):
        native.step(a)
    o_n, _ = native.reset(seed=10, options={"reset_mask": ~mask})
    o_s, _ = sync.reset(seed=10, options={"reset_mask": ~mask})
    assert np.array_equal(o_n, o_s)
    assert np.array_equal(o_n[1], ASVTrackingEnv(**kw).reset(seed=11)[0])  # seed s + i for i = 1
    o_n, r_n, *_ = native.step(a)
    o_s, r_s, *_ = sync.step(a)
    assert np.array_equal(o_n, o_s) and np.array_equal(r_n, r_s)
    with pytest.raises(ValueError, match=r"reset_mask of shape \(3,\)"):
        native.reset(options={"reset_mask": np.ones(3, bool)})


def test_unknown_autoreset_mode_and_bad_vector_arguments():
    with pytest.raises(ValueError, match="'sometimes'"):
        ASVTrackingVectorEnv(2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="num_envs = 0"):
        ASVTrackingVectorEnv(0)
    with pytest.raises(ValueError, match="max_episode_steps = 0"):
        ASVTrackingVectorEnv(2, max_episode_steps=0)
    venv = ASVTrackingVectorEnv(2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 1), np.float32))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(1,\)"):
        venv.step(np.zeros(1, np.float32))
    with pytest.raises(ValueError, match="NaN or inf"):
        venv.step(np.array([[0.0], [np.nan]]))


def test_vector_actions_are_clipped():
    venvs = [ASVTrackingVectorEnv(3, action_mode="rudder_thrust") for _ in range(2)]
    for v in venvs:
        v.reset(seed=4)
    big = np.array([[5.0, -9.0], [-3.0, 7.0], [0.2, 0.3]])
    for _ in range(5):
        o1 = venvs[0].step(big)[0]
        o2 = venvs[1].step(np.clip(big, -1, 1))[0]
        assert np.array_equal(o1, o2)


def test_vector_infos_carry_masks_and_batched_shapes():
    n = 5
    venv = ASVTrackingVectorEnv(n, sea_state=[1, 3], trajectory=["circle", "line"])
    _, info = venv.reset(seed=0)
    for k in (*STEP_INFO_KEYS, "sea", "trajectory"):
        assert k in info and np.array_equal(info[f"_{k}"], np.ones(n, bool)), k
    assert info["position"].shape == (n, 3) and info["euler"].shape == (n, 3) and info["tracking_error"].shape == (n,)
    assert info["sea"]["hs_m"].shape == (n,) and info["sea"]["_hs_m"].all()
    obs, _, _, _, info = venv.step(np.zeros((n, 1), np.float32))
    assert np.array_equal(obs[:, 1], info["cross_track_error"].astype(np.float32))
    assert info["tracking_error"] == pytest.approx(np.hypot(info["along_track_error"], info["cross_track_error"]))
    assert set(info["sea"]["code"]) <= {1, 3}


def test_paper_scenario_in_the_vector_env():
    venv = ASVTrackingVectorEnv(3, trajectory="figure8")
    obs, info = venv.reset(seed=0, options={"scenario": "paper"})
    assert list(info["trajectory"]) == ["line"] * 3
    assert info["position"][:, :2] == pytest.approx(np.tile([0.0, 10.0], (3, 1)))
    assert info["euler"][:, 2] == pytest.approx([math.pi / 18] * 3)
    assert (obs[:, 1] == 10.0).all() and (obs[:, 0] == 0.0).all()


def test_vector_env_pickles():
    venv = ASVTrackingVectorEnv(4, **DR_KWARGS)
    venv.reset(seed=8)
    clone = pickle.loads(pickle.dumps(venv))
    for a in random_actions(40, (4, 2), seed=1):
        o1, r1, te1, tr1, i1 = venv.step(a)
        o2, r2, te2, tr2, i2 = clone.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
        assert np.array_equal(te1, te2) and np.array_equal(tr1, tr2)
        assert_step_info_equal(i1, i2)


# ---------------------------------------------------------------- make_vec
def test_make_vec_vector_entry_point_truncates_by_itself():
    venv = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=3, vectorization_mode="vector_entry_point",
                        max_episode_steps=20)
    assert isinstance(venv, ASVTrackingVectorEnv)
    venv.reset(seed=0, options={"initial_state": {"cross_track_m": 0.0, "along_track_m": 0.0}})
    a = np.zeros((3, 1), np.float32)
    for k in range(1, 21):
        _, r, te, tr, _ = venv.step(a)
        assert not te.any() and tr.all() == (k == 20) and tr.any() == (k == 20)
    _, r, te, tr, info = venv.step(a)  # NEXT_STEP autoreset
    assert (r == 0).all() and not tr.any() and (info["time"] == 0).all()
    # the registered default is the spec's 1200 steps (120 s)
    default = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(default, ASVTrackingVectorEnv) and default.config.episode_steps == 1200
    assert default.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


def test_make_vec_honours_episode_s_like_make():
    venv = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=2, vectorization_mode="vector_entry_point",
                        episode_s=1.0)
    single = gym.make("asv_gym:ASVTracking-v1", episode_s=1.0)
    venv.reset(seed=0)
    single.reset(seed=0)
    vt = [venv.step(np.zeros((2, 1), np.float32))[3][0] for _ in range(10)]
    st = [single.step(np.zeros(1, np.float32))[3] for _ in range(10)]
    assert vt == st and vt[-1] and not any(vt[:-1])


def test_make_vec_sync_mode_matches_the_native_env():
    sync = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=3, vectorization_mode="sync", episode_s=2.0)
    native = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=3, vectorization_mode="vector_entry_point",
                          episode_s=2.0)
    assert np.array_equal(sync.reset(seed=2)[0], native.reset(seed=2)[0])
    for a in random_actions(25, (3, 1), seed=0):
        o1, r1, te1, tr1, _ = sync.step(a)
        o2, r2, te2, tr2, _ = native.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
        assert np.array_equal(te1, te2) and np.array_equal(tr1, tr2)
    assert asv_gym.ENV_ID == "ASVTracking-v1"


def test_sensor_mode_reset_of_one_sub_env_leaves_the_others_estimate_based():
    """A masked reset re-observes only the reset rows: the others keep their navigation-estimate
    observation (not the truth) and stay equal to single envs of the same seeds."""
    from gymnasium.vector import AutoresetMode

    from asv_gym import ASVTrackingEnv

    venv = ASVTrackingVectorEnv(2, sea_state=4, sensors="rtk", autoreset_mode=AutoresetMode.DISABLED)
    single = ASVTrackingEnv(sea_state=4, sensors="rtk")
    venv.reset(seed=40)
    so, _ = single.reset(seed=41)
    a = np.full((2, 1), 0.1, np.float32)
    for k in range(60):
        vo, *_ = venv.step(a)
        so, *_ = single.step(a[1])
        if k == 30:  # restart sub-env 0 only
            vo, _ = venv.reset(options={"reset_mask": np.array([True, False])})
        np.testing.assert_array_equal(vo[1], so)
