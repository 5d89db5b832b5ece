"""``python -m eval.datasets build``: real Minari datasets written only inside --out, loaded back,
the env recovered from the dataset and an episode replayed bit for bit from its seed."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

minari = pytest.importorskip("minari")

from asv_gym.seeds import VALIDATION_SEED_START  # noqa: E402
from eval import datasets as D  # noqa: E402

ARGS = ["build", "--task", "line", "--policies", "lyapunov", "los_pid", "--episodes", "2", "--episode-s", "3",
        "--noise", "0.2", "--seed", "40", "--quiet"]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("datasets")
    before = os.environ.get("MINARI_DATASETS_PATH")
    assert D.main([*ARGS, "--out", str(root / "ds")]) == 0
    assert os.environ.get("MINARI_DATASETS_PATH") == before  # restored
    return root


def _load(root: Path, did: str):
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root / "ds")
    try:
        return minari.load_dataset(did)
    finally:
        if old is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def test_writes_only_inside_out(built):
    assert sorted(p.name for p in built.iterdir()) == ["ds"]
    assert sorted(p.name for p in (built / "ds").iterdir()) == ["asv_gym"]  # no staging folder left
    assert sorted(p.name for p in (built / "ds" / "asv_gym").iterdir()) == [
        "line-los_pid-v0", "line-lyapunov-v0", "namespace_metadata.json"]


def test_dataset_contents_and_metadata(built):
    import asv_gym

    ds = _load(built, "asv_gym/line-lyapunov-v0")
    assert ds.total_episodes == 2 and ds.total_steps == 2 * 30
    meta = json.loads(ds.storage.metadata["asv_gym"])
    assert meta["controller"] == "lyapunov" and meta["asv_gym_version"] == asv_gym.__version__
    assert meta["noise_sigma"] == 0.2 and meta["task"] == "line" and meta["seeds"] == [40, 41]
    assert all(0 <= s < VALIDATION_SEED_START for s in meta["seeds"])  # training seeds only
    assert [m["seed"] for m in ds.storage.get_episode_metadata([0, 1])] == [40, 41]
    ep = ds[0]
    assert ep.observations.shape == (31, 25) and ep.actions.shape == (30, 1)
    assert ep.rewards.shape == (30,) and ep.terminations.shape == ep.truncations.shape == (30,)
    assert ep.truncations[-1] and not ep.terminations.any()
    for key in ("tracking_error", "cross_track_error", "heading_error", "rudder_angle", "position", "time"):
        assert len(ep.infos[key]) == 31
    expert = ep.infos["expert_action"]
    assert np.isnan(expert[0]).all() and np.isfinite(expert[1:]).all()
    # the executed actions are the controller's plus the recorded noise, clipped
    noise = ep.actions - expert[1:]
    assert 0.1 < float(np.std(noise)) < 0.3 and np.abs(ep.actions).max() <= 1.0


@pytest.mark.parametrize("did", ["asv_gym/line-lyapunov-v0", "asv_gym/line-los_pid-v0"])
def test_recovered_env_replays_an_episode_bit_for_bit(built, did):
    ds = _load(built, did)
    env = ds.recover_environment()
    assert env.spec.id == "asv_gym/Line-v1" and env.unwrapped.config.episode_s == 3.0
    ep = ds[1]
    seed = next(iter(ds.storage.get_episode_metadata([1])))["seed"]
    obs, info = env.reset(seed=seed)
    np.testing.assert_array_equal(obs, ep.observations[0])
    errors, rewards = [info["tracking_error"]], []
    for k, a in enumerate(ep.actions):
        obs, r, terminated, truncated, info = env.step(a)
        np.testing.assert_array_equal(obs, ep.observations[k + 1])
        assert (terminated, truncated) == (ep.terminations[k], ep.truncations[k])
        errors.append(info["tracking_error"])
        rewards.append(r)
    np.testing.assert_array_equal(errors, ep.infos["tracking_error"])
    np.testing.assert_array_equal(rewards, ep.rewards)
    np.testing.assert_array_equal(info["position"], ep.infos["position"][-1])


@pytest.mark.parametrize(("argv", "message"), [
    (["--noise", "2"], "--noise 2.0 must be a number in [0, 1]"),
    (["--noise", "nan"], "--noise nan must be a number in [0, 1]"),
    (["--episodes", "0"], "--episodes 0 must be an integer in [1, 10000]"),
    (["--seed", str(VALIDATION_SEED_START - 1)],
     f"the seeds {VALIDATION_SEED_START - 1} .. {VALIDATION_SEED_START} must lie in the training range "
     f"[0, {VALIDATION_SEED_START})"),
    (["--episode-s", "-1"], "--episode-s -1.0 must be in (0, 3600] s"),
    (["--task", "nope"], "--task 'nope': unknown task; valid: paper, line"),
    (["--policies", "lyapunov", "no_such_policy"], "unknown policy 'no_such_policy'"),
])
def test_bad_input_exits_2_naming_the_value_and_writes_nothing(argv, message, tmp_path, capsys):
    base = ["build", "--task", "line", "--policies", "lyapunov", "--episodes", "2", "--quiet"]
    out = tmp_path / "ds"
    assert D.main([*base, *argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_existing_dataset_is_refused(built, capsys):
    assert D.main([*ARGS[:5], "--episodes", "1", "--out", str(built / "ds")]) == 2
    assert "dataset 'asv_gym/line-lyapunov-v0' already exists" in capsys.readouterr().err


def test_a_failing_build_leaves_nothing(tmp_path, monkeypatch):
    """The second policy's rollout fails: the first, complete dataset is not published either."""
    real = D._episode
    calls = []

    def failing(env, policy, seed, noise, episode_id):
        calls.append(seed)
        if len(calls) == 3:  # the first episode of the second policy
            raise RuntimeError("simulated crash")
        return real(env, policy, seed, noise, episode_id)

    monkeypatch.setattr(D, "_episode", failing)
    out, kept = tmp_path / "new", tmp_path / "kept"
    with pytest.raises(RuntimeError, match="simulated crash"):
        D.build("line", ["lyapunov", "los_pid"], out, episodes=2, episode_s=2.0)
    assert not out.exists()
    kept.mkdir()
    (kept / "mine.txt").write_text("x")
    calls.clear()
    with pytest.raises(RuntimeError, match="simulated crash"):
        D.build("line", ["lyapunov", "los_pid"], kept, episodes=2, episode_s=2.0)
    assert sorted(p.name for p in kept.iterdir()) == ["mine.txt"]
