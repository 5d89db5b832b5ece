"""``python -m eval``: argument errors (exit 2, nothing written), exported policies, baselines, atomic output."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from eval_helpers import REPO

from eval.__main__ import main

SMALL_ARGS = ["--sea-states", "3", "--episodes", "2", "--episode-s", "5", "--no-progress"]


def run_main(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as e:  # argparse's own errors
        return int(e.code)


def leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir())


@pytest.mark.parametrize("argv, needles", [
    (["--policies", "nonsense"], ("unknown policy 'nonsense'",
                                  "valid: lyapunov, los_pid, mpc, ppo, ppo_direct, sac, ppo_hover")),
    (["--policies", "lyapunov", "--sea-states", "7"], ("unknown sea state 7", "valid: WMO codes 0-6", "paper")),
    (["--policies", "lyapunov", "--sea-states", "stormy"], ("unknown sea state 'stormy'", "valid")),
    (["--policies", "lyapunov", "--trajectories", "spiral"], ("unknown trajectory 'spiral'", "valid: line, circle")),
    (["--policies", "lyapunov", "lyapunov"], ("given twice",)),
    (["--policies", "lyapunov", "--episodes", "0"], ("--episodes 0",)),
])
def test_bad_arguments_exit_2_and_write_nothing(argv: list[str], needles: tuple[str, ...], tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "reports" / "r"
    assert run_main([*argv, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert all(n in err for n in needles), err
    assert not (tmp_path / "reports").exists()


def test_unknown_policy_lists_the_choices(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert run_main(["--policies", "lyapunov", "pp0", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "'pp0'" in err and all(n in err for n in ("lyapunov", "los_pid", "ppo", "sac"))
    assert leftovers(tmp_path) == []


def test_missing_default_agent_says_how_to_get_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from eval import policies

    monkeypatch.setattr(policies, "pretrained_dir", lambda name: tmp_path / "none" / name)
    assert run_main(["--out", str(tmp_path / "r")]) == 2  # the defaults include ppo and sac
    err = capsys.readouterr().err
    assert "'ppo'" in err and "python -m train" in err and "--policies lyapunov los_pid" in err
    assert leftovers(tmp_path) == []


def test_corrupt_policy_folder_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad_policy"
    bad.mkdir()
    (bad / "policy.json").write_text("{ not json")
    (bad / "policy.safetensors").write_bytes(b"\x00" * 16)
    out = tmp_path / "r"
    assert run_main(["--policies", "lyapunov", str(bad), "--out", str(out), *SMALL_ARGS]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "JSON" in err
    empty = tmp_path / "empty_policy"
    empty.mkdir()
    assert run_main(["--policies", str(empty), "--out", str(out), *SMALL_ARGS]) == 2
    assert "missing" in capsys.readouterr().err
    assert leftovers(tmp_path) == ["bad_policy", "empty_policy"]


def test_module_entry_point_exits_2(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, "-m", "eval", "--policies", "lyapunov", "--sea-states", "9",
                        "--out", str(tmp_path / "r")], capture_output=True, text=True, env=env, cwd=tmp_path,
                       timeout=120)
    assert p.returncode == 2 and "unknown sea state 9" in p.stderr and "valid" in p.stderr
    assert leftovers(tmp_path) == []


@pytest.fixture(scope="module")
def exported_thrust_policy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An (untrained) tiny PPO exported for action_mode='rudder_thrust'."""
    pytest.importorskip("stable_baselines3")
    export = pytest.importorskip("asv_gym.policy.export")
    from stable_baselines3 import PPO

    from asv_gym.envs.tracking import ASVTrackingEnv

    env = ASVTrackingEnv(action_mode="rudder_thrust")
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    out = tmp_path_factory.mktemp("exported") / "ppo_thrust"
    export.export_policy(model, None, out, {"env_kwargs": {"action_mode": "rudder_thrust", "sea_state": [0, 1]}})
    return out


def test_exported_policy_runs_in_its_action_mode(exported_thrust_policy: Path, tmp_path: Path) -> None:
    out = tmp_path / "r"
    assert run_main(["--policies", str(exported_thrust_policy), "--out", str(out), *SMALL_ARGS]) == 0
    res = json.loads((out / "results.json").read_text())
    (rec,) = res["results"]
    assert rec["action_mode"] == "rudder_thrust" and rec["p_beats_lyapunov"] is None
    (pol,) = res["config"]["policies"]
    assert pol["kind"] == "exported" and pol["algo"] == "ppo"
    assert pol["env_kwargs"] == {"action_mode": "rudder_thrust", "reference_timing": "clock"}


def test_tampered_exported_policy_is_refused(exported_thrust_policy: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    bad = tmp_path / "tampered"
    shutil.copytree(exported_thrust_policy, bad)
    blob = bytearray((bad / "policy.safetensors").read_bytes())
    blob[-1] ^= 0xFF
    (bad / "policy.safetensors").write_bytes(bytes(blob))
    out = tmp_path / "r"
    assert run_main(["--policies", "lyapunov", str(bad), "--out", str(out), *SMALL_ARGS]) == 2
    assert "sha256" in capsys.readouterr().err
    assert not out.exists()


def test_baselines_cli_deterministic_and_paired(tmp_path: Path) -> None:
    pytest.importorskip("baselines")
    args = ["--policies", "lyapunov", "los_pid", *SMALL_ARGS, "--episodes", "3"]
    assert run_main([*args, "--out", str(tmp_path / "a")]) == 0
    assert run_main([*args, "--out", str(tmp_path / "b")]) == 0
    a = (tmp_path / "a" / "results.json").read_bytes()
    assert a == (tmp_path / "b" / "results.json").read_bytes()
    recs = {r["policy"]: r for r in json.loads(a)["results"]}
    assert recs["lyapunov"]["seeds"] == recs["los_pid"]["seeds"] == [1_000_000_000 + k for k in range(3)]
    np.testing.assert_array_equal(recs["lyapunov"]["per_episode"]["initial_state"],
                                  recs["los_pid"]["per_episode"]["initial_state"])
    assert recs["lyapunov"]["p_beats_lyapunov"] is None and recs["los_pid"]["p_beats_lyapunov"] is not None
    assert recs["lyapunov"]["rms_error_m"] != recs["los_pid"]["rms_error_m"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b"]  # no temporary folders left


def test_existing_report_is_replaced_and_other_folders_are_refused(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("baselines")
    out = tmp_path / "r"
    out.mkdir()
    (out / "results.json").write_text("{}")
    (out / "stale.png").write_bytes(b"x")  # a figure an older report of this command wrote
    from eval.report_folder import write_manifest

    write_manifest(out, "0.0")
    assert run_main(["--policies", "los_pid", "--out", str(out), *SMALL_ARGS]) == 0
    assert not (out / "stale.png").exists() and json.loads((out / "results.json").read_text())["results"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    assert run_main(["--policies", "los_pid", "--out", str(precious), *SMALL_ARGS]) == 2
    assert "refusing" in capsys.readouterr().err
    assert (precious / "notes.txt").read_text() == "keep me"


def test_summary_tables_fit_the_terminal_without_cutting_names(capsys):
    """Hardening (failed before: at 80 columns rich cut the cells, 'lyapu…', 'pape…')."""
    from types import SimpleNamespace

    from eval.__main__ import print_summary

    seas = [0, 1, 2, 3, 4, 5, "paper", "paper_consistent"]
    names = ["lyapunov", "los_pid", "ppo", "sac"]
    records = [{"policy": p, "sea_state": s, "trajectory": "line", "rms_error_m": 0.5 + 0.01 * i,
                "rms_error_ci95": [0.38, 0.77], "rms_cross_track_m": 0.45, "rms_cross_track_ci95": [0.3, 0.6]}
               for i, (p, s) in enumerate((p, s) for p in names for s in seas)]
    ev = SimpleNamespace(config={"sea_states": seas, "trajectories": ["line"], "episodes": 20,
                                 "policies": [{"name": n} for n in names]}, records=records)
    for width in (80, 120):
        print_summary(ev, width=width)
        out = capsys.readouterr().out
        lines = out.splitlines()
        assert max(map(len, lines)) <= width
        assert "…" not in out
        for n in names:  # every policy name in full
            assert f" {n} " in out
        for s in ("WMO 0", "WMO 5", "paper", "paper_consistent"):
            assert s in out
        assert "0.50 [0.38, 0.77]" in out and "0.57 [0.38, 0.77]" in out
    # 80 columns: the 8 sea states split over several tables, each with all 4 policies
    print_summary(ev, width=80)
    out = capsys.readouterr().out
    n_tables = out.count("RMS tracking error") + out.count("RMS cross-track error")
    assert n_tables > 2 and out.count(" lyapunov ") == n_tables
