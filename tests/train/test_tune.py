"""Optuna tuning: the trainer's eval hook, pruning, a 3-trial sqlite study seen by a second process, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from train_helpers import REPO, TINY, subprocess_env, tiny_config

optuna = pytest.importorskip("optuna")

from train import config as C  # noqa: E402
from train import tune as T  # noqa: E402
from train.trainer import train  # noqa: E402

TUNE_FLAGS = ["--algo", "ppo", "--timesteps", "512", "--sea-states", "3", "--trajectories", "line",
              "-p", "env_kwargs.episode_s=10", "--n-startup-trials", "1", "--seed", "0"] + \
    [x for k, v in TINY["ppo"].items() if k != "n_timesteps" for x in ("-p", f"{k}={json.dumps(v)}")]


def test_eval_hook_sees_each_validation_and_can_stop_training(tmp_path: Path) -> None:
    calls: list[tuple[int, float]] = []

    def hook(step: int, rms: float) -> bool:
        calls.append((step, rms))
        return False  # stop at the first evaluation

    cfg = tiny_config("ppo")  # 512 steps, evaluation every 256
    model = train(cfg, tmp_path / "run", progress=False, eval_hook=hook)
    assert [s for s, _ in calls] == [256]
    assert 0.0 < calls[0][1] < 50.0  # a mean RMS tracking error in m (episodes end beyond 50 m)
    assert model.num_timesteps == 256 < cfg["n_timesteps"]
    assert json.loads((tmp_path / "run" / "run_state.json").read_text())["status"] == "finished"


def test_pruned_trial_stops_at_its_first_report(tmp_path: Path) -> None:
    base = tiny_config("ppo")
    study = optuna.create_study(direction="minimize", pruner=optuna.pruners.ThresholdPruner(upper=0.0))
    study.optimize(T.make_objective(base, {"gamma": {"type": "float", "low": 0.9, "high": 0.99}}, tmp_path),
                   n_trials=1)
    t = study.trials[0]
    assert t.state == optuna.trial.TrialState.PRUNED
    assert list(t.intermediate_values) == [256] and t.user_attrs["num_timesteps"] == 256


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "train.tune", *args], cwd=REPO, env=subprocess_env(),
                          capture_output=True, text=True, timeout=300)


def test_sqlite_study_completes_and_is_shared(tmp_path: Path) -> None:
    out = tmp_path / "tune"
    r = _run(*TUNE_FLAGS, "--trials", "3", "--out", str(out))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    url = f"sqlite:///{(out / 'study.db').resolve()}"
    # a second process attached to the same storage sees the 3 trials and adds one (--trials is the total)
    r2 = _run(*TUNE_FLAGS, "--trials", "4", "--out", str(out))
    assert r2.returncode == 0, r2.stdout[-2000:] + r2.stderr[-2000:]
    assert f"study 'ppo_default' in {url}: 3 finished trials, target 4" in r2.stdout
    study = optuna.load_study(study_name="ppo_default", storage=url)
    states = [t.state for t in study.trials]
    assert [t.number for t in study.trials] == [0, 1, 2, 3]
    assert all(s in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED) for s in states)
    assert states[0] == optuna.trial.TrialState.COMPLETE  # nothing to compare with: never pruned
    for t in study.trials:
        assert set(t.params) == set(T.DEFAULT_SPACES["ppo"])
        assert Path(t.user_attrs["run"]).is_dir()
    # the best trial's config: a train/configs-style YAML that the trainer accepts and that holds the best values
    best = json.loads((out / "best.json").read_text())
    assert best["trial"] == study.best_trial.number and best["value"] == pytest.approx(study.best_value)
    cfg = C.resolve("ppo", out / "best_ppo.yaml")
    for key in study.best_trial.params:
        node: Any = cfg
        for part in key.split("."):
            node = node[part]
        expected = T.suggest(optuna.trial.FixedTrial(study.best_trial.params), {key: T.DEFAULT_SPACES["ppo"][key]})
        assert node == expected[key], key
    assert cfg["env_kwargs"]["sea_state"] == [3] and cfg["n_timesteps"] == 512


def test_bad_storage_exits_2_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for url in ("not-a-url", f"sqlite:///{tmp_path}/missing/dir/x.db"):
        with pytest.raises(SystemExit) as e:
            T.main([*TUNE_FLAGS, "--trials", "1", "--storage", url, "--out", str(tmp_path / "o")])
        assert e.value.code == 2
        assert "--storage" in capsys.readouterr().err
    assert not (tmp_path / "o").exists() and not (tmp_path / "missing").exists()


@pytest.mark.parametrize("url", ["postgresql://user:S3cretPASS@127.0.0.1:1/optuna",
                                 "sqlite+pysqlite://admin:S3cretPASS@/nonexistent/dir/x.db"])
def test_storage_errors_never_echo_the_password(tmp_path: Path, capsys: pytest.CaptureFixture[str], url: str) -> None:
    with pytest.raises(SystemExit) as e:
        T.main([*TUNE_FLAGS, "--trials", "1", "--storage", url, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "--storage" in err and ":***@" in err
    assert "S3cretPASS" not in err


def test_empty_storage_is_refused_not_replaced_by_the_default(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    for url in ("", "  "):
        with pytest.raises(SystemExit) as e:
            T.main([*TUNE_FLAGS, "--trials", "1", "--storage", url, "--out", str(tmp_path / "o")])
        assert e.value.code == 2 and "empty" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_redact_url_hides_only_the_password() -> None:
    assert T.redact_url("postgresql://u:p@h:5432/d") == "postgresql://u:***@h:5432/d"
    assert T.redact_url("sqlite:////abs/path/study.db") == "sqlite:////abs/path/study.db"
    assert T.redact_url("mysql://u@h/d") == "mysql://u@h/d"


@pytest.mark.parametrize("space, message", [
    ({"gamma": {"type": "float", "low": 0.99, "high": 0.9}}, "low <= high"),
    ({"ent_coef": {"type": "float", "low": 0.0, "high": 0.1, "log": True}}, "log scale"),
    ({"n_stepz": {"type": "int", "low": 1, "high": 2}}, "n_stepz"),
    ({"n_epochs": {"type": "int", "low": 1.5, "high": 3}}, "must be ints"),
    ({"learning_rate": {"type": "categorical", "choices": ["fast"]}}, "learning_rate"),
    ({"net": {"type": "categorical", "choices": []}}, "non-empty"),
])
def test_bad_space_is_refused(space: dict[str, Any], message: str) -> None:
    base = tiny_config("ppo")
    with pytest.raises(T.TuneError, match=message):
        T.check_space_configs(base, T.check_space(space))


def test_unknown_task_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tasks = tmp_path / "s.yaml"
    tasks.write_text("algos: [ppo]\ntasks: [{name: line3, env_kwargs: {sea_state: 3}}]\n")
    with pytest.raises(SystemExit) as e:
        T.main(["--algo", "ppo", "--trials", "1", "--task", "circle9", "--tasks", str(tasks),
                "--out", str(tmp_path / "o")])
    assert e.value.code == 2 and "valid: line3" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
