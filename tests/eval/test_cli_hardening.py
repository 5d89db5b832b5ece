"""Hardening of ``python -m eval``: --out checked before any work, a publish swap that
survives interruption, leftovers of killed evaluations, run folders as --policies, help defaults.

Every test here failed on the code before the fix (the docstring of each says how).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from eval_helpers import REPO

import eval.__main__ as M
from eval.report_folder import write_manifest

SMALL_ARGS = ["--sea-states", "3", "--episodes", "2", "--episode-s", "5", "--no-progress"]


def run_main(argv: list[str]) -> int:
    try:
        return M.main(argv)
    except SystemExit as e:
        return int(e.code)


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make any evaluation fail loudly: the checks under test must come before it."""
    import importlib

    module = importlib.import_module("eval.evaluate")  # the package re-exports a function of that name

    def boom(*a: object, **k: object) -> None:
        raise AssertionError("the evaluation ran before the --out check")

    monkeypatch.setattr(module, "evaluate", boom)


@pytest.mark.parametrize("out,needle", [("/proc/asv_gym_report", "cannot create folders in /proc"),
                                        ("{tmp}/afile/sub", "is not a folder, so")])
def test_unwritable_out_is_refused_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   no_work: None, out: str, needle: str) -> None:
    """Before: the whole evaluation ran, then a traceback (FileNotFoundError / NotADirectoryError)."""
    (tmp_path / "afile").write_text("x")
    assert run_main(["--policies", "lyapunov", "--out", out.replace("{tmp}", str(tmp_path)), *SMALL_ARGS]) == 2
    assert needle in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


# ---------------------------------------------------------------------- publish under interruption
def _report(folder: Path, tag: str) -> Path:
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps({"tag": tag}))
    (folder / "report.md").write_text(tag)
    write_manifest(folder, "0.0")
    return folder


def _tag(out: Path) -> str:
    return json.loads((out / "results.json").read_text())["tag"]


_KILL_AT = """
import os, signal, sys
from pathlib import Path
import eval.__main__ as M
stage, exchange = sys.argv[1], sys.argv[2] == "1"
M._PUBLISH_HOOK = lambda s: os.kill(os.getpid(), signal.SIGKILL) if s == stage else None
M.publish(Path(sys.argv[3]), Path(sys.argv[4]), exchange=exchange)
"""


def _publish_killed_at(stage: str, exchange: bool, tmp: Path, out: Path) -> int:
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, "-c", _KILL_AT, stage, "1" if exchange else "0", str(tmp), str(out)],
                       env=env, cwd=REPO, timeout=60, capture_output=True, text=True)
    return p.returncode


@pytest.mark.parametrize("stage", ["before_swap", "after_swap"])
def test_sigkill_during_the_exchange_leaves_old_or_new_report(tmp_path: Path, stage: str) -> None:
    """Before: two renames; a signal between them left no report at the path (there was no hook either)."""
    out, tmp = _report(tmp_path / "r", "old"), _report(tmp_path / ".r.tmp-1-x", "new")
    assert _publish_killed_at(stage, True, tmp, out) == -signal.SIGKILL
    assert _tag(out) == ("old" if stage == "before_swap" else "new")


def test_sigkill_between_fallback_renames_is_recovered_by_the_next_run(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    """Before: the old report stayed hidden in .r.old-PID forever and the path was empty."""
    pytest.importorskip("baselines")
    out, tmp = _report(tmp_path / "r", "old"), _report(tmp_path / ".r.tmp-1-x", "new")
    assert _publish_killed_at("between_renames", False, tmp, out) == -signal.SIGKILL
    assert not out.exists() and len(list(tmp_path.glob(".r.old-*"))) == 1  # the window the fallback has
    assert run_main(["--policies", "los_pid", "--out", str(out), *SMALL_ARGS]) == 0
    err = capsys.readouterr().err
    assert "restored the report" in err and "removed .r.tmp-1-x" not in err  # pid 1 is alive: not ours
    assert json.loads((out / "results.json").read_text())["results"]  # then replaced by the new report
    assert sorted(p.name for p in tmp_path.iterdir()) == [".r.tmp-1-x", "r"]


def test_interrupt_between_fallback_renames_puts_the_old_report_back(tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: KeyboardInterrupt between the renames left the report only in .r.old-PID."""
    out, tmp = _report(tmp_path / "r", "old"), _report(tmp_path / ".r.tmp-1-x", "new")

    def interrupt(stage: str) -> None:
        if stage == "between_renames":
            raise KeyboardInterrupt

    monkeypatch.setattr(M, "_PUBLISH_HOOK", interrupt)
    with pytest.raises(KeyboardInterrupt):
        M.publish(tmp, out, exchange=False)
    assert _tag(out) == "old" and _tag(tmp) == "new" and not list(tmp_path.glob(".r.old-*"))


def test_leftovers_of_dead_evaluations_are_cleaned(tmp_path: Path) -> None:
    """Before: .R.tmp-* and .R.old-* folders of killed evaluations were never removed."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # its pid is now free: nobody owns these folders
    out = _report(tmp_path / "r", "current")
    _report(tmp_path / f".r.tmp-{dead.pid}-abc", "unfinished")
    _report(tmp_path / f".r.old-{dead.pid}", "previous")
    _report(tmp_path / f".r.tmp-{os.getpid()}-live", "running")  # a live evaluation's: kept
    done = M.recover_interrupted(out)
    assert len(done) == 2 and _tag(out) == "current"
    assert sorted(p.name for p in tmp_path.iterdir()) == [f".r.tmp-{os.getpid()}-live", "r"]


# ---------------------------------------------------------------------- run folder as --policies
@pytest.fixture(scope="module")
def fake_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run folder (config.yaml) whose export/ holds an (untrained) tiny PPO export."""
    export = pytest.importorskip("asv_gym.policy.export")
    from stable_baselines3 import PPO

    from asv_gym.envs.tracking import ASVTrackingEnv

    model = PPO("MlpPolicy", ASVTrackingEnv(), n_steps=64, batch_size=64, policy_kwargs={"net_arch": [8]}, seed=0,
                device="cpu")
    run = tmp_path_factory.mktemp("runs") / "ppo_s0"
    run.mkdir()
    (run / "config.yaml").write_text("algo: ppo\n")
    export.export_policy(model, None, run / "export", {"env_kwargs": {}})
    return run


def test_run_folder_is_accepted_as_a_policy(fake_run: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """Before: 'policy file .../policy.json is missing' (exit 2)."""
    out = tmp_path / "r"
    assert run_main(["--policies", str(fake_run), "--out", str(out), *SMALL_ARGS]) == 0
    assert "evaluating its export/ (final model)" in capsys.readouterr().err
    (pol,) = json.loads((out / "results.json").read_text())["config"]["policies"]
    assert pol["kind"] == "exported"


def test_run_folder_without_export_says_how_to_export(fake_run: Path, tmp_path: Path, no_work: None,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """Before: only 'policy.json is missing'."""
    bare = tmp_path / "bare_run"
    bare.mkdir()
    (bare / "config.yaml").write_text((fake_run / "config.yaml").read_text())
    assert run_main(["--policies", str(bare), "--out", str(tmp_path / "r"), *SMALL_ARGS]) == 2
    err = capsys.readouterr().err
    assert "training run folder without an exported policy" in err and f"python -m train.export {bare}" in err


# ---------------------------------------------------------------------- help
def test_eval_help_shows_every_default(monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: --episodes and --no-progress had no default in their help; the prog was fixed."""
    parser = M.build_parser()
    fmt = M.HelpFormatter(parser.prog)
    for action in parser._actions:
        if not isinstance(action, argparse._HelpAction):
            assert "default" in fmt._get_help_string(action), action.option_strings
    monkeypatch.setattr(sys, "argv", ["/usr/bin/asv-eval"])
    assert M.build_parser().prog == "asv-eval"


@pytest.mark.parametrize("args, needle", [
    (["--validation", "--seed", "-10000"], "--seed -10000 must be >= 0 (an offset into the validation seeds"),
    (["--seed", "-1"], "--seed -1 must be >= 0 (an offset into the test seeds"),
    (["--episodes", "1000000000"], "--episodes 1000000000 must be in [1, 10000]"),
])
def test_seed_offsets_and_episode_counts_are_bounded_before_any_work(tmp_path: Path, capsys, args, needle) -> None:
    """Before: --validation --seed -10000 ran on the training-time validation seeds, and
    --episodes 10^9 ended in MemoryError."""
    base = ["--policies", "lyapunov", "--sea-states", "3", "--episode-s", "5", "--no-progress"]
    extra = [] if "--episodes" in args else ["--episodes", "2"]
    assert run_main([*base, *extra, *args, "--out", str(tmp_path / "r")]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_seeds_of_refuses_negative_offsets() -> None:
    from eval.evaluate import seeds_of

    with pytest.raises(ValueError, match="seed offset -10000 must be an integer >= 0"):
        seeds_of("validation", 2, -10000)
    assert seeds_of("validation", 1, 0) == [500_010_000]
