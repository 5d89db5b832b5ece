"""The hull-model version through training, export and evaluation: a run's ``env_version`` builds
that version's env, its export says so, and eval runs an agent only on the version it learned."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from train_helpers import REPO, subprocess_env, tiny_config

from asv_gym.policy.loader import load_policy
from asv_gym.versions import params_version
from eval.evaluate import evaluate
from eval.policies import baseline_spec, exported_spec
from train import config as C
from train.common import make_eval_env
from train.trainer import train


@pytest.mark.parametrize("version", [1, 2, 3])
def test_the_config_builds_the_env_of_its_version(version: int) -> None:
    cfg = C.validate(tiny_config("ppo", env_version=version))
    env = make_eval_env(cfg)
    assert params_version(env.get_attr("config")[0].params) == version
    env.close()


def test_a_v1_config_builds_the_env_it_always_built() -> None:
    # no params kwarg at all on v1: the env's own default (KayakParams()), as before env_version existed
    assert "params" not in C.env_kwargs_of(C.validate(tiny_config("ppo")))
    cfg = tiny_config("ppo", env_version=2, env_kwargs={"params": {"max_thrust_n": 120.0}})
    over = C.env_kwargs_of(C.validate(cfg))
    assert params_version(over["params"]) == 2 and over["params"].max_thrust_n == 120.0


@pytest.mark.parametrize("bad", [0, 4, "2", 2.0, True])
def test_unknown_env_versions_are_refused(bad: object) -> None:
    with pytest.raises(C.ConfigError, match="env_version"):
        C.validate(tiny_config("ppo", env_version=bad))


def test_another_versions_hull_model_is_refused() -> None:
    from asv_gym.physics.params import ENV_VERSION_PARAMS

    with pytest.raises(C.ConfigError, match="hull model of ASVTracking-v2"):  # v2's switches on a v1 run
        C.validate(tiny_config("ppo", env_version=1, env_kwargs={"params": dict(ENV_VERSION_PARAMS[2])}))


def test_export_records_the_version_and_eval_runs_it_only_there(tmp_path: Path) -> None:
    cfg = C.validate(tiny_config("ppo", env_version=2))
    train(cfg, tmp_path / "run", progress=False)
    export = tmp_path / "run" / "export"
    meta = json.loads((export / "policy.json").read_text())
    assert meta["env_id"] == "ASVTracking-v2" and load_policy(export).env_version == 2
    agent = exported_spec(export, "agent")
    on_v1 = evaluate([baseline_spec("los_pid"), agent], [3], ["line"], 2, episode_s=10.0, progress=False)
    assert [r["policy"] for r in on_v1.records] == ["los_pid"] and on_v1.config["env_id"] == "ASVTracking-v1"
    assert any("trained on ASVTracking-v2" in n for n in on_v1.notes)
    on_v2 = evaluate([baseline_spec("los_pid"), agent], [3], ["line"], 2, episode_s=10.0, progress=False,
                     env_version=2)
    assert [r["policy"] for r in on_v2.records] == ["los_pid", "agent"] and on_v2.config["env_id"] == "ASVTracking-v2"
    # the hull model differs: the same controller on the same seeds tracks differently
    assert on_v1.records[0]["rms_error_m"] != on_v2.records[0]["rms_error_m"]


def test_a_bad_export_env_id_is_refused(tmp_path: Path) -> None:
    cfg = C.validate(tiny_config("ppo"))
    train(cfg, tmp_path / "run", progress=False)
    meta_path = tmp_path / "run" / "export" / "policy.json"
    meta = json.loads(meta_path.read_text())
    assert meta["env_id"] == "ASVTracking-v1"
    meta["env_id"] = "ASVTracking-v9"
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="ASVTracking-v9"):
        load_policy(meta_path.parent)


@pytest.mark.parametrize("cli", [["-m", "train", "--algo", "ppo", "--env-version", "4"],
                                 ["-m", "eval", "--env-version", "4"]])
def test_clis_refuse_an_unknown_version_with_exit_2(cli: list[str], tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, *cli, "--out", str(tmp_path / "out")], cwd=REPO, env=subprocess_env(),
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "env" in r.stderr and "4" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
