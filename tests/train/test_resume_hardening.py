"""Resume hardening: resume fallbacks, run-folder lock, wall-time checkpoints, validation schedule, progress.

Every test here failed on the code before the fix (the docstring of each says how).
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from train_helpers import REPO, subprocess_env, tiny_config

from train.__main__ import main
from train.trainer import train


@pytest.fixture
def run_copy(trained_runs: dict[str, Path], tmp_path: Path) -> Path:
    """A copy of the finished tiny PPO run (checkpoints at 256 and 512 steps, final model at 512)."""
    dst = tmp_path / "run"
    shutil.copytree(trained_runs["ppo"], dst)
    return dst


def _resume(run: Path, capsys: pytest.CaptureFixture[str], timesteps: int = 512) -> tuple[int, str]:
    try:
        rc = main(["--resume", str(run), "--timesteps", str(timesteps), "--no-progress"])
    except SystemExit as e:
        rc = int(e.code)
    cap = capsys.readouterr()
    return rc, cap.out + cap.err


def test_truncated_latest_checkpoint_falls_back_to_an_older_one(run_copy: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    """Before: BadZipFile traceback although model_256_steps.zip was complete."""
    ck = run_copy / "checkpoints"
    latest = json.loads((ck / "latest.json").read_text())
    assert latest["model"] == "model_512_steps.zip"
    data = (ck / latest["model"]).read_bytes()
    (ck / latest["model"]).write_bytes(data[: len(data) // 3])
    rc, out = _resume(run_copy, capsys, timesteps=768)
    assert rc == 0, out
    assert "model_512_steps.zip cannot be loaded" in out
    assert "falling back to checkpoint" in out and "model_256_steps.zip" in out
    assert f"resuming {run_copy} from 256 / 768" in out
    assert json.loads((run_copy / "run_state.json").read_text())["num_timesteps"] == 768


@pytest.mark.parametrize("damage", ["missing", "truncated", "no_model"])
def test_bad_latest_json_scans_the_checkpoints(run_copy: Path, capsys: pytest.CaptureFixture[str],
                                               damage: str) -> None:
    """Before: missing -> 'starting from scratch' (overwriting the checkpoints); truncated -> JSONDecodeError;
    no 'model' -> KeyError."""
    p = run_copy / "checkpoints" / "latest.json"
    if damage == "missing":
        p.unlink()
    elif damage == "truncated":
        p.write_text(p.read_text()[:10])
    else:
        p.write_text(json.dumps({"num_timesteps": 512}))
    rc, out = _resume(run_copy, capsys)
    assert rc == 0, out
    assert "scanning" in out and "from scratch" not in out
    assert f"resuming {run_copy} from 512 / 512" in out


def test_checkpoint_path_outside_the_run_folder_is_refused(run_copy: Path, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    """Before: latest.json naming ../../outside.zip loaded that file (here the 256-step model: 'from 256')."""
    ck = run_copy / "checkpoints"
    shutil.copy(ck / "model_256_steps.zip", tmp_path / "outside.zip")
    rel = "../../outside.zip"
    assert (ck / rel).resolve() == (tmp_path / "outside.zip").resolve()
    (ck / "latest.json").write_text(json.dumps({"num_timesteps": 256, "model": rel}))
    rc, out = _resume(run_copy, capsys)
    assert rc == 0, out
    assert "outside" in out and "refused" in out
    assert f"resuming {run_copy} from 512 / 512" in out  # the scan found the run's own newest checkpoint


def test_no_loadable_checkpoint_refuses_instead_of_overwriting(run_copy: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """Before: a traceback (BadZipFile). Now exit 2, and the files are left exactly as they were."""
    victims = [*sorted((run_copy / "checkpoints").glob("model_*_steps.zip")), run_copy / "model.zip"]
    for p in victims:
        p.write_bytes(b"PK\x03\x04 not a zip")
    before = {p: p.read_bytes() for p in (run_copy / "checkpoints").iterdir()}
    rc, out = _resume(run_copy, capsys, timesteps=768)
    assert rc == 2 and "no loadable checkpoint" in out and "Refusing to start from scratch" in out
    assert {p: p.read_bytes() for p in (run_copy / "checkpoints").iterdir()} == before


def test_stale_temporaries_of_killed_writes_are_removed(run_copy: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Before: .<name>.*.tmp files of killed atomic writes stayed in the run folder forever."""
    stale = [run_copy / "checkpoints" / ".model_768_steps.zip.k2j3.tmp", run_copy / ".config.yaml.abcd.tmp",
             run_copy / "eval" / ".evaluations.npz.x1.tmp"]
    for p in stale:
        p.write_bytes(b"half a file")
    keep = run_copy / "notes.tmp"  # not an atomic-write temporary (no leading dot): left alone
    keep.write_text("mine")
    rc, out = _resume(run_copy, capsys)
    assert rc == 0, out
    assert "removed 3 temporary file(s)" in out
    assert not any(p.exists() for p in stale) and keep.exists()


# ---------------------------------------------------------------------- lock
def test_run_folder_lock_is_exclusive_and_dies_with_its_process(tmp_path: Path) -> None:
    """Before: no lock at all (no RunLock, now train.lock.RunLock); two trainings mixed their files."""
    from train.lock import LockError, RunLock

    folder = tmp_path / "run"
    folder.mkdir()
    code = ("import sys, time; from train.lock import RunLock; RunLock(sys.argv[1]).acquire(); "
            "print('locked', flush=True); time.sleep(120)")
    proc = subprocess.Popen([sys.executable, "-c", code, str(folder)], cwd=REPO, env=subprocess_env(),
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
        with pytest.raises(LockError, match=f"pid {proc.pid}"):
            RunLock(folder).acquire()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    # the lock file is still there, but its holder is dead: the lock is free
    assert (folder / ".lock").read_text().strip() == str(proc.pid)
    with RunLock(folder):
        with pytest.raises(LockError):  # a second descriptor in this process conflicts as well
            RunLock(folder).acquire()


def test_second_training_into_a_locked_folder_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Before: both trainings ran into one --out. Also checks the SAC n_steps warning on the CLI."""
    from train.lock import RunLock

    out = tmp_path / "run"
    out.mkdir()
    with RunLock(out):
        with pytest.raises(SystemExit) as exc:
            main(["--algo", "sac", "--timesteps", "300", "--n-envs", "1", "-p", "learning_starts=10",
                  "-p", "n_steps=4", "--out", str(out), "--no-progress"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "in use by another training" in err and str(out) in err
    assert "warning: n_steps for sac is the n of n-step returns" in err
    assert sorted(p.name for p in out.iterdir()) == [".lock"], "nothing may be written into a locked run"


# ---------------------------------------------------------------------- wall-time checkpoints
def test_checkpoints_by_wall_time_besides_steps(tmp_path: Path) -> None:
    """Before: only save_freq (steps) triggered checkpoints; save_interval_s did not exist."""
    from stable_baselines3 import PPO

    from train import config as C
    from train.callbacks import AtomicCheckpointCallback
    from train.vec_env import ASVSB3VecEnv

    assert C.FRAMEWORK_KEYS["save_interval_s"] == 600.0  # default: every 10 minutes
    now = [0.0]
    model = PPO("MlpPolicy", ASVSB3VecEnv(1, episode_s=5.0), n_steps=16, batch_size=16,
                policy_kwargs={"net_arch": [4]}, device="cpu")
    cb = AtomicCheckpointCallback(save_freq=0, ckpt_dir=tmp_path / "ck", save_interval_s=600.0,
                                  clock=lambda: now[0])
    cb.init_callback(model)
    model.num_timesteps = 16
    now[0] = 599.0
    cb.on_rollout_start()
    assert not (tmp_path / "ck" / "latest.json").exists()
    now[0] = 600.0
    cb.on_rollout_start()
    assert json.loads((tmp_path / "ck" / "latest.json").read_text())["num_timesteps"] == 16
    model.num_timesteps = 32
    now[0] = 1000.0  # only 400 s since the last save
    cb.on_rollout_start()
    assert not (tmp_path / "ck" / "model_32_steps.zip").exists()


# ---------------------------------------------------------------------- validation schedule + progress lines
def _evaluated_at(run: Path) -> list[int]:
    with np.load(run / "eval" / "evaluations.npz") as z:
        return [int(t) for t in z["timesteps"]]


def test_validation_schedule_and_progress_totals_survive_a_resume(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Before: n_calls restarted on resume (uninterrupted [256, 512, 768, 1024], resumed [256, 512, 640, 896]),
    and no progress line was printed when stdout is not a terminal."""
    kw = {"save_freq": 128, "eval_freq": 256, "progress_interval_s": 0.0}  # rollouts are 2 x 64 = 128 steps
    full = tmp_path / "full"
    train(tiny_config("ppo", n_timesteps=1000, **kw), full, progress=True)
    out = capsys.readouterr().out
    assert _evaluated_at(full) == [256, 512, 768, 1024]
    assert "training from 0 to 1,024 steps (n_timesteps 1,000 rounded up to whole rollouts of 128 steps)" in out
    assert "steps 128/1,024 (12 %)" in out and "steps 1,024/1,024 (100 %)" in out
    assert "latest validation RMS tracking error" in out and "steps/s" in out

    # a run killed at 450 steps, after its validation at 512 but with the newest checkpoint at 384
    part = tmp_path / "part"
    train(tiny_config("ppo", n_timesteps=640, **kw), part, progress=False)
    assert _evaluated_at(part) == [256, 512]
    for n in (512, 640):
        for name in (f"model_{n}_steps.zip", f"vecnormalize_{n}_steps.npz"):
            (part / "checkpoints" / name).unlink()
    for name in ("model.zip", "vecnormalize.npz", "checkpoints/latest.json"):
        (part / name).unlink()
    capsys.readouterr()
    cfg = tiny_config("ppo", n_timesteps=1000, **kw)
    train(cfg, part, progress=True, resume=True)
    out = capsys.readouterr().out
    assert f"resuming {part} from 384 / 1000" in out
    assert _evaluated_at(part) == [256, 512, 768, 1024], "validation must follow the global step count"
    assert "training from 384 to 1,024 steps" in out and "steps 512/1,024" in out
    assert (part / "eval" / "best.json").is_file()


def test_progress_bar_counts_global_steps_after_a_resume() -> None:
    """Before: SB3's bar counted from 0 against the steps left (shown as 851,968/844,352 after a resume)."""
    from stable_baselines3 import PPO

    from train.callbacks import GlobalProgressBarCallback
    from train.vec_env import ASVSB3VecEnv

    model = PPO("MlpPolicy", ASVSB3VecEnv(2, episode_s=5.0), n_steps=16, batch_size=16,
                policy_kwargs={"net_arch": [4]}, device="cpu")
    model.num_timesteps = 384
    cb = GlobalProgressBarCallback(final=1024)
    cb.init_callback(model)
    cb.on_training_start({}, {})
    try:
        assert cb.pbar.n == 384 and cb.pbar.total == 1024
        cb.on_step()
        assert cb.pbar.n == 386  # one vector step = n_envs timesteps
    finally:
        cb.on_training_end()


# ---------------------------------------------------------------------- SAC that would never train
def test_sac_with_fewer_steps_than_learning_starts_is_refused(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """Before: it printed 'finished' and exported an untrained policy."""
    out = tmp_path / "never"
    with pytest.raises(SystemExit) as exc:
        main(["--algo", "sac", "--timesteps", "500", "-p", "learning_starts=1000", "--out", str(out), "--no-progress"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "SAC would never train" in err and "learning_starts = 1000" in err
    assert not out.exists()


def test_policy_json_records_whether_the_policy_was_trained(trained_runs: dict[str, Path]) -> None:
    """Before: policy.json said nothing about gradient updates (an untrained export looked finished)."""
    for run in trained_runs.values():
        tr = json.loads((run / "export" / "policy.json").read_text())["training"]
        assert tr["n_updates"] > 0 and tr["trained"] is True
