"""Training CLI, artefacts, checkpoint/resume after SIGKILL, config validation, the VecEnv adapter."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from train_helpers import REPO, subprocess_env, tiny_config

from train import config as C
from train.__main__ import main
from train.vec_env import ASVSB3VecEnv


# ---------------------------------------------------------------------- artefacts
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_run_writes_every_artefact(trained_runs: dict[str, Path], algo: str) -> None:
    out = trained_runs[algo]
    for name in ("model.zip", "vecnormalize.npz", "config.yaml", "args.yaml", "cmd.txt", "versions.json",
                 "run_state.json", "learning_curve.png", "export/policy.safetensors", "export/policy.json",
                 "eval/evaluations.npz", "eval/best_model.zip", "eval/best_vecnormalize.npz", "eval/best.json",
                 "checkpoints/latest.json"):
        assert (out / name).is_file(), name
    assert list((out / "tb").rglob("events.out.tfevents.*")), "no TensorBoard events"
    assert list((out / "monitor").glob("*.monitor.csv"))
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["algo"] == algo and cfg["env_kwargs"]["episode_s"] == 10.0
    versions = json.loads((out / "versions.json").read_text())
    assert {"torch", "stable_baselines3", "gymnasium", "numpy"} <= set(versions)
    latest = json.loads((out / "checkpoints/latest.json").read_text())
    assert (out / "checkpoints" / latest["model"]).is_file()
    assert (out / "checkpoints" / latest["vecnormalize"]).is_file()
    if algo == "sac":  # save_replay_buffer: true in the tiny config
        assert (out / "checkpoints" / latest["replay_buffer"]).is_file()
        assert len(list((out / "checkpoints").glob("replay_buffer_*"))) == 1  # older buffers pruned
    assert not list(out.rglob("*.tmp")), "temporary files left behind"
    with np.load(out / "eval/evaluations.npz") as z:
        assert len(z["timesteps"]) >= 1 and z["rms_tracking_error"].shape[0] == len(z["timesteps"])
        assert np.all(np.isfinite(z["rms_tracking_error"]))
    state = json.loads((out / "run_state.json").read_text())
    assert state["status"] == "finished" and state["num_timesteps"] >= cfg["n_timesteps"]
    meta = json.loads((out / "export/policy.json").read_text())
    assert meta["algo"] == algo and meta["training"]["num_timesteps"] == state["num_timesteps"]


# ---------------------------------------------------------------------- SIGKILL + resume
def _expected_steps(algo: str, total: int, n_envs: int, n_steps: int) -> int:
    rollout = n_envs * (n_steps if algo == "ppo" else 1)  # SAC: train_freq 1 = one vector step
    return math.ceil(total / rollout) * rollout


@pytest.mark.parametrize("algo,total,save_freq", [("ppo", 2_560, 512), ("sac", 600, 200)])
def test_sigkill_then_resume_reaches_the_right_step_count(tmp_path: Path, algo: str, total: int,
                                                          save_freq: int) -> None:
    out = tmp_path / "run"
    arch = "{pi: [8, 8], vf: [8, 8]}" if algo == "ppo" else "[8, 8]"
    extra = ["-p", "n_steps=64", "-p", "batch_size=64", "-p", "n_epochs=1"] if algo == "ppo" else \
        ["-p", "learning_starts=100", "-p", "batch_size=32", "-p", "buffer_size=5000", "-p", "save_replay_buffer=true"]
    cmd = [sys.executable, "-m", "train", "--algo", algo, "--timesteps", str(total), "--n-envs", "2",
           "--out", str(out), "--no-progress", "-p", f"policy_kwargs.net_arch={arch}", "-p", f"save_freq={save_freq}",
           "-p", "eval_freq=0", "-p", "env_kwargs.episode_s=10", *extra]
    proc = subprocess.Popen(cmd, cwd=REPO, env=subprocess_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    latest = out / "checkpoints" / "latest.json"
    deadline = time.time() + 60
    while not latest.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it could be killed: raise total"
    killed_at = json.loads(latest.read_text())["num_timesteps"]
    assert 0 < killed_at < total
    assert not (out / "model.zip").exists()

    res = subprocess.run([sys.executable, "-m", "train", "--resume", str(out), "--no-progress"], cwd=REPO,
                         env=subprocess_env(), capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stderr[-3000:]
    assert f"resuming {out} from {killed_at}" in res.stdout
    state = json.loads((out / "run_state.json").read_text())
    expected = _expected_steps(algo, total, 2, 64)
    assert state == {"generation": 1, "status": "finished", "num_timesteps": expected}
    from stable_baselines3 import PPO, SAC

    model = {"ppo": PPO, "sac": SAC}[algo].load(out / "model.zip", device="cpu")
    assert model.num_timesteps == expected
    assert len((out / "cmd.txt").read_text().splitlines()) == 2
    assert (out / "args_resume1.yaml").exists()
    assert len(list((out / "tb").iterdir())) == 1, "the resumed run must continue the same TensorBoard run"


# ---------------------------------------------------------------------- config / CLI errors
@pytest.mark.parametrize("argv,needle", [
    (["--algo", "ppo", "-p", "bogus_key=1"], "unknown config key"),
    (["--algo", "ppo", "-p", "n_steps=abc"], "n_steps"),
    (["--algo", "sac", "-p", "n_epochs=3"], "unknown config key"),          # a PPO kwarg on SAC
    (["--algo", "ppo", "-p", "env_kwargs.foo=1"], "unknown env_kwargs"),
    (["--algo", "ppo", "--sea-states", "9"], "sea"),
    (["--algo", "ppo", "-p", "learning_rate=lin_x"], "learning_rate"),
    (["--algo", "ppo", "-p", "policy_kwargs.activation_fn=swish"], "activation_fn"),
    (["--algo", "ppo", "--seed", "600000000"], "seed"),
    (["--algo", "ppo", "--n-envs", "0"], "n-envs"),
    (["--algo", "ppo", "--bogus-flag"], "unrecognized arguments"),
    (["--algo", "dqn"], "invalid choice"),
])
def test_bad_config_or_flag_exits_2_before_training(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                    argv: list[str], needle: str) -> None:
    out = tmp_path / "never"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out), "--no-progress"])
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err
    assert not out.exists(), "nothing may be written for a bad config"


def test_bad_flag_exit_code_from_the_real_cli() -> None:
    res = subprocess.run([sys.executable, "-m", "train", "--algo", "ppo", "--no-such-flag"], cwd=REPO,
                         env=subprocess_env(), capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "unrecognized arguments" in res.stderr


def test_unknown_key_in_config_file_is_rejected(tmp_path: Path) -> None:
    f = tmp_path / "cfg.yaml"
    f.write_text(yaml.safe_dump({"n_timesteps": 100, "learning_rat": 1e-3}))
    with pytest.raises(C.ConfigError, match="learning_rat"):
        C.resolve("ppo", f)


def test_unknown_algo_kwarg_is_rejected() -> None:
    with pytest.raises(C.ConfigError, match="unknown config key"):
        tiny_config("ppo", gradient_steps=2)  # a SAC kwarg


def test_overrides_and_schedules() -> None:
    cfg = tiny_config("ppo", learning_rate="lin_1e-3")
    kw = C.algo_kwargs(cfg)
    assert kw["learning_rate"](1.0) == pytest.approx(1e-3) and kw["learning_rate"](0.5) == pytest.approx(5e-4)
    cfg = C.resolve("sac", None, None, ["policy_kwargs.net_arch=[16, 16]", "train_freq=[2, step]", "seed=7"])
    assert cfg["policy_kwargs"]["net_arch"] == [16, 16] and cfg["seed"] == 7
    assert C.algo_kwargs(cfg)["train_freq"] == (2, "step")
    assert C.normalize_kwargs(cfg)["norm_reward"] is False
    assert C.normalize_kwargs(tiny_config("ppo"))["norm_reward"] is True


def test_resume_refuses_config_changes(tmp_path: Path, trained_runs: dict[str, Path]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--resume", str(trained_runs["ppo"]), "--seed", "3"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["--resume", str(tmp_path), "--no-progress"])  # not a run
    assert exc.value.code == 2


def test_fresh_run_refuses_an_existing_run_folder(trained_runs: dict[str, Path]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--algo", "ppo", "--out", str(trained_runs["ppo"]), "--no-progress"])
    assert exc.value.code == 2


# ---------------------------------------------------------------------- SB3 VecEnv adapter
def test_vec_env_adapter_same_step_semantics() -> None:
    env = ASVSB3VecEnv(3, sea_state=[2, 3], trajectory=["line", "circle"], episode_s=1.0)  # 10-step episodes
    env.seed(123)
    obs = env.reset()
    assert obs.shape == (3, 25) and obs.dtype == np.float32
    for t in range(10):
        obs, rew, dones, infos = env.step(np.zeros((3, 1), dtype=np.float32))
        assert rew.shape == (3,) and dones.shape == (3,) and isinstance(infos, list) and len(infos) == 3
        if t < 9:
            assert not dones.any() and "terminal_observation" not in infos[0]
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"].shape == (25,)
        assert not np.array_equal(info["terminal_observation"], obs[i])  # obs is the next episode's first
        assert info["rms_tracking_error"] > 0 and info["time"] == pytest.approx(1.0)  # the final step's info
    # seeds: a second adapter with the same seed reproduces the episodes
    env2 = ASVSB3VecEnv(3, sea_state=[2, 3], trajectory=["line", "circle"], episode_s=1.0)
    env2.seed(123)
    env.seed(123)
    np.testing.assert_array_equal(env.reset(), env2.reset())
    # fixed_seed: every reset replays the same (validation) episodes
    ev = ASVSB3VecEnv(2, fixed_seed=500_000_000, episode_s=1.0)
    first = ev.reset()
    ev.step(np.ones((2, 1)))
    np.testing.assert_array_equal(first, ev.reset())


def test_learning_curve_from_monitor_logs_alone(trained_runs: dict[str, Path], tmp_path: Path) -> None:
    import shutil

    from train.plot import plot_learning_curve, read_monitor

    shutil.copytree(trained_runs["ppo"] / "monitor", tmp_path / "monitor")  # no eval/ folder
    rets, lens = read_monitor(tmp_path / "monitor")
    assert len(rets) == len(lens) >= 1 and lens.sum() <= 512
    assert plot_learning_curve(tmp_path, tmp_path / "lc.png").stat().st_size > 1000
