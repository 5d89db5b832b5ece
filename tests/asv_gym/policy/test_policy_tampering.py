"""Tampered exports: a residual export must agree with its training config (a tampered ``policy.json``
with ``"residual": null`` or without the key ran the bare correction as the whole policy)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from asv_gym.policy.loader import PolicyFileError, load_policy

PRETRAINED = Path(__file__).resolve().parents[3] / "train" / "pretrained"


@pytest.fixture
def residual_export(tmp_path: Path) -> Path:
    dst = tmp_path / "ppo"
    shutil.copytree(PRETRAINED / "ppo", dst)
    return dst


def _edit(folder: Path, fn) -> None:
    meta = json.loads((folder / "policy.json").read_text())
    fn(meta)
    (folder / "policy.json").write_text(json.dumps(meta))


def test_the_shipped_residual_agent_loads_and_says_los_pid(residual_export: Path) -> None:
    meta = load_policy(residual_export).meta
    assert meta["residual"] == meta["training"]["config"]["residual"] == {"base": "los_pid", "scale": 0.25}


@pytest.mark.parametrize("tamper, needle", [
    (lambda m: m.__setitem__("residual", None), r"residual = None but the agent was trained with "
                                                r"training.config.residual = \{'base': 'los_pid'"),
    (lambda m: m.pop("residual"), r"residual = None but the agent was trained with"),
    (lambda m: m.__setitem__("residual", {"base": "lyapunov", "scale": 0.25}), "trained with training.config"),
    (lambda m: m.__setitem__("residual", {"base": "los_pid", "scale": 0.5}), "trained with training.config"),
    (lambda m: m["training"]["config"].__setitem__("residual", None), "but the agent was trained with"),
    (lambda m: m.__setitem__("residual", {"base": "os.system"}), r"residual.base = 'os.system'"),
])
def test_a_residual_that_disagrees_with_training_is_refused(residual_export: Path, tamper, needle) -> None:
    _edit(residual_export, tamper)
    with pytest.raises(PolicyFileError, match=needle):
        load_policy(residual_export)


def test_eval_refuses_the_tampered_agent_with_exit_2(residual_export: Path, tmp_path: Path, capsys) -> None:
    import eval.__main__ as M

    _edit(residual_export, lambda m: m.__setitem__("residual", None))
    code = M.main(["--policies", str(residual_export), "--sea-states", "3", "--episodes", "1", "--episode-s", "5",
                   "--no-progress", "--out", str(tmp_path / "r")])
    assert code == 2 and "trained with training.config.residual" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_a_direct_agent_may_leave_residual_null(tmp_path: Path) -> None:
    dst = tmp_path / "ppo_direct"
    shutil.copytree(PRETRAINED / "ppo_direct", dst)
    assert load_policy(dst).meta.get("residual") is None
    _edit(dst, lambda m: m.__setitem__("residual", {"base": "los_pid", "scale": 0.25}))
    with pytest.raises(PolicyFileError, match="trained with training.config.residual = None"):
        load_policy(dst)


@pytest.mark.parametrize("key, value, needle", [("n_preview", "5", "n_preview = '5' must be an integer"),
                                                ("preview_dt_s", True, "preview_dt_s = True must be a real number")])
def test_a_bad_interface_value_in_policy_json_exits_2_naming_it(tmp_path: Path, capsys, key, value, needle) -> None:
    """Before: eval exited 1 with a TypeError traceback."""
    import eval.__main__ as M

    dst = tmp_path / "ppo_direct"
    shutil.copytree(PRETRAINED / "ppo_direct", dst)
    _edit(dst, lambda m: m["env_kwargs"].__setitem__(key, value))
    code = M.main(["--policies", str(dst), "--sea-states", "3", "--episodes", "1", "--episode-s", "5",
                   "--no-progress", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == 2 and needle in err and "Traceback" not in err
