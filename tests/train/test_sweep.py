"""Sweeps on a local Ray runtime: a tiny 2 algos x 2 seeds grid, killed mid-sweep and resumed, then reported."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from train_helpers import PPO_STEPS, REPO, SAC_STEPS, subprocess_env, tiny_sweep

pytest.importorskip("ray")

from train import sweep as S  # noqa: E402
from train import sweep_spec as SP  # noqa: E402


def _cmd(yaml_path: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "train.sweep", str(yaml_path), "--out", str(out), "--num-cpus", "1", *extra]


def _session_pids(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid``, from /proc."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # exited while we looked
            continue
        if int(fields[3]) == sid and fields[0] != "Z":  # after "pid (comm)": state, ppid, pgrp, session
            pids.append(int(stat.parent.name))
    return pids


def kill_session(sid: int, timeout_s: float = 30.0) -> None:
    """SIGKILL every process of session ``sid`` and wait until none is left: a crash of the whole sweep.

    Ray workers run in process groups of their own, so a kill of the driver's group leaves them
    training for a second or two (observed: up to ~2 s) and they may still finish the trial.
    """
    deadline = time.monotonic() + timeout_s
    while pids := _session_pids(sid):
        assert time.monotonic() < deadline, f"session {sid} survives SIGKILL: {pids}"
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.05)


def _state(folder: Path) -> dict[str, Any]:
    p = folder / "run_state.json"
    try:
        return json.loads(p.read_text()) if p.exists() else {}
    except json.JSONDecodeError:  # never half-written (atomic), but be safe while polling
        return {}


@pytest.fixture(scope="module")
def killed_and_resumed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Run the sweep on one CPU (trials one at a time), SIGKILL its whole session (driver, raylet, workers)
    once one trial has finished and another is mid-training with a checkpoint, then ``--resume`` it to the end."""
    tmp = tmp_path_factory.mktemp("sweep")
    spec_file = tmp / "sweep.yaml"
    spec_file.write_text(yaml.safe_dump(tiny_sweep()))
    out = tmp / "out"
    log = open(tmp / "first.log", "w")
    proc = subprocess.Popen(_cmd(spec_file, out), cwd=REPO, env=subprocess_env(), stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    finished: dict[str, bytes] = {}
    partial: dict[str, int] = {}
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            trials = sorted((out / "trials").glob("*")) if (out / "trials").exists() else []
            done = {t.name: (t / "result.json").read_bytes() for t in trials if (t / "result.json").exists()}
            mid = {t.name: json.loads((t / "checkpoints" / "latest.json").read_text())["num_timesteps"]
                   for t in trials if not (t / "result.json").exists() and (t / "checkpoints" / "latest.json").exists()
                   and _state(t).get("status") == "running"}
            if done and mid:
                kill_session(proc.pid)
                finished, partial = done, mid
                break
            time.sleep(0.05)
    finally:
        kill_session(proc.pid)
        proc.wait()
        log.close()
    assert finished and partial, f"no mid-sweep state was seen:\n{(tmp / 'first.log').read_text()[-3000:]}"
    # a trial still mid-training when the group was killed (its run_state says running)
    partial = {k: v for k, v in partial.items() if _state(out / "trials" / k).get("status") == "running"}
    r = subprocess.run(_cmd(spec_file, out, "--resume"), cwd=REPO, env=subprocess_env(), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return {"out": out, "finished": finished, "partial": partial, "stdout": r.stdout + r.stderr}


def test_resume_skips_finished_trials(killed_and_resumed: dict[str, Any]) -> None:
    out, finished = killed_and_resumed["out"], killed_and_resumed["finished"]
    for tid, before in finished.items():
        folder = out / "trials" / tid
        assert (folder / "result.json").read_bytes() == before  # not rerun, not rewritten
        assert _state(folder)["generation"] == 0
        assert not list((folder / "monitor").glob("train_1*"))
        assert f"{tid}: finished earlier, skipped" in killed_and_resumed["stdout"]


def test_resume_continues_unfinished_trials_from_their_checkpoint(killed_and_resumed: dict[str, Any]) -> None:
    out = killed_and_resumed["out"]
    assert killed_and_resumed["partial"], "the killed trial had already finished training"
    for tid, ckpt_steps in killed_and_resumed["partial"].items():
        folder = out / "trials" / tid
        res = json.loads((folder / "result.json").read_text())
        st = _state(folder)
        assert res["resumed"] and st["generation"] == 1 and st["status"] == "finished"
        assert res["num_timesteps"] == res["n_timesteps"] > ckpt_steps
        assert len((folder / "cmd.txt").read_text().splitlines()) == 2
        t = res["validation"]["timesteps"]
        assert t == sorted(set(t)) and t[-1] == res["n_timesteps"]  # one learning curve across the restart


def test_every_trial_finished_with_its_budget(killed_and_resumed: dict[str, Any]) -> None:
    out = killed_and_resumed["out"]
    ids = {SP.trial_id(a, "line3", s) for a in ("ppo", "sac") for s in (0, 1)}
    assert {p.name for p in (out / "trials").iterdir()} == ids
    for tid in ids:
        res = json.loads((out / "trials" / tid / "result.json").read_text())
        assert res["id"] == tid
        assert res["num_timesteps"] == (PPO_STEPS if tid.startswith("ppo") else SAC_STEPS)
        assert len(res["heldout"]["rms_error_m"]) == 4  # eval.episodes, one (sea state, trajectory)
        assert res["heldout"]["seeds"][0] == 1_000_000_000  # asv_gym.seeds.TEST_SEED_START: held-out


def test_aggregate_report(killed_and_resumed: dict[str, Any]) -> None:
    from train import aggregate as A

    rep = killed_and_resumed["out"] / "report"
    for name in ("summary.json", "report.md", "report.html"):
        assert (rep / name).stat().st_size > 0
    s = json.loads((rep / "summary.json").read_text())
    assert s["agents"] == ["ppo", "sac"] and s["tasks"] == ["line3"] and s["missing"] == []
    res = {a: [json.loads((killed_and_resumed["out"] / "trials" / SP.trial_id(a, "line3", k) / "result.json")
                          .read_text())["heldout"]["rms_error_m"] for k in (0, 1)] for a in ("ppo", "sac")}
    for a in ("ppo", "sac"):
        agg = s["aggregate"][a]
        assert agg["runs"] == 2 and agg["episodes"] == 8
        assert agg["iqm"] == pytest.approx(A.pooled([res[a]], "iqm"))
        assert agg["iqm_ci95"][0] <= agg["iqm"] <= agg["iqm_ci95"][1]
    poi = {(p["x"], p["y"]): p["p"] for p in s["probability_of_improvement"]}
    assert poi[("ppo", "sac")] + poi[("sac", "ppo")] == pytest.approx(1.0)
    board = s["leaderboard"]["line3"]
    assert [r["rank"] for r in board] == [1, 2] and board[0]["iqm"] <= board[1]["iqm"]
    curves = s["learning_curves"]["line3"]
    assert curves["ppo"]["timesteps"] == [1024, 2048, 3072, 4096] and curves["ppo"]["runs"] == 2
    md = (rep / "report.md").read_text()
    assert "## Task line3" in md and "Probability of improvement" in md
    assert "data:image/png;base64," in (rep / "report.html").read_text()


# ---------------------------------------------------------------------- bad input: exit 2, nothing written
def _write(tmp: Path, spec: dict[str, Any]) -> Path:
    p = tmp / "s.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


@pytest.mark.parametrize("change, extra, message", [
    ({"algos": ["ppo", "dqn"]}, [], "algo = 'dqn'"),
    ({"cpus_per_trial": 64}, [], "cpus_per_trial = 64"),
    ({}, ["--num-cpus", "4096"], "--num-cpus 4096"),
    ({"seeds": [0, 0]}, [], "distinct"),
    ({"params": {"n_stepz": 3}}, [], "n_stepz"),
    ({"tasks": [{"env_kwargs": {"sea_state": 99}}]}, [], "sea_state"),
    ({}, ["--address", "not an address"], "--address"),
    ({}, ["--address", "127.0.0.1:1"], "cannot reach 127.0.0.1:1"),
])
def test_bad_input_exits_2_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                              change: dict[str, Any], extra: list[str], message: str) -> None:
    spec = {**tiny_sweep(), **change}
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        S.main([str(_write(tmp_path, spec)), "--out", str(out), *extra])
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_resume_needs_a_sweep_and_a_new_sweep_needs_a_fresh_folder(tmp_path: Path) -> None:
    spec = _write(tmp_path, tiny_sweep())
    with pytest.raises(SystemExit) as e:
        S.main([str(spec), "--out", str(tmp_path / "none"), "--resume"])
    assert e.value.code == 2 and not (tmp_path / "none").exists()
    (tmp_path / "old" / "trials").mkdir(parents=True)
    (tmp_path / "old" / "sweep.json").write_text("{}")
    with pytest.raises(SystemExit) as e:
        S.main([str(spec), "--out", str(tmp_path / "old")])
    assert e.value.code == 2
