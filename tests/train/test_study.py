"""``python -m train.study``: seeds grouped into algorithms, normalised scores against the bound report,
rliable-style statistics, and reports that do not pair refused."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from train_helpers import REPO, subprocess_env

from train import study as S

SEEDS = [101, 102, 103, 104]
COMBOS = [(3, "line"), (4, "line")]


def _report(folder: Path, task: str, scores: dict[str, list[list[float]]], seeds: list[int] = SEEDS) -> None:
    """An eval report folder with one task: per policy, per combination, the per-episode headline."""
    records = [{"policy": p, "sea_state": sea, "trajectory": traj, "seeds": seeds,
                "per_episode": {"steady_rms_error_m": per[k]}}
               for p, per in scores.items() for k, (sea, traj) in enumerate(COMBOS)]
    res = {"config": {"headline_metric": "steady_rms_error_m", "task": {"env_kwargs": {"max_distance_m": 50.0}}},
           "results": records}
    (folder / task).mkdir(parents=True, exist_ok=True)
    (folder / task / "results.json").write_text(json.dumps(res))
    index = folder / "results.json"
    data = json.loads(index.read_text()) if index.exists() else {"tasks": {}}
    data["tasks"][task] = {}
    index.write_text(json.dumps(data))


def _const(v: float) -> list[list[float]]:
    return [[v] * len(SEEDS) for _ in COMBOS]


@pytest.fixture()
def reports(tmp_path: Path) -> tuple[Path, Path]:
    study, bound = tmp_path / "study", tmp_path / "bound"
    for task, shift in (("line", 0.0), ("curves", 0.5)):
        _report(study, task, {"lyapunov": _const(1.0 + shift), "los_pid": _const(0.8 + shift),
                              "runs/ppo_s1": _const(0.6 + shift), "runs/ppo_s2": _const(0.7 + shift),
                              "runs/ppo_s3": _const(0.9 + shift), "runs/sac_s1": _const(1.1 + shift)})
        _report(bound, task, {"lyapunov": _const(1.0 + shift), "oracle": _const(0.5 + shift)})
    return study, bound


def test_normalised_scores_and_statistics(reports: tuple[Path, Path]) -> None:
    study, bound = reports
    tasks, b = S.load_tasks(study), S.load_tasks(bound)
    policies = list(dict.fromkeys(r["policy"] for res in tasks.values() for r in res["results"]))
    algos = S.groups(policies, ["ppo=runs/ppo_s*", "sac=runs/sac_*"])
    assert algos == {"ppo": ["runs/ppo_s1", "runs/ppo_s2", "runs/ppo_s3"], "sac": ["runs/sac_s1"]}
    s = S.summarize(tasks, algos, b, n_resamples=500)
    ppo = s["tasks"]["line"]["algos"]["ppo"]
    # (lyapunov - x) / (lyapunov - oracle) with lyapunov 1.0 and oracle 0.5
    assert ppo["normalised_scores"] == pytest.approx([0.8, 0.6, 0.2])
    assert ppo["run_means"] == pytest.approx([0.6, 0.7, 0.9])
    assert s["tasks"]["line"]["classical"]["los_pid"]["normalised_score"] == pytest.approx(0.4)
    # P(run mean < LOS-PID's 0.8): two of three seeds
    assert ppo["p_improvement"]["los_pid"]["p"] == pytest.approx(2 / 3)
    lo, hi = ppo["iqm_ci95"]
    assert lo <= ppo["iqm"] <= hi and lo < hi
    agg = s["aggregate"]
    # the IQM (25 % trimmed mean) of the six (task, run) scores 0.2, 0.2, 0.6, 0.6, 0.8, 0.8 drops one at each end
    assert agg["normalised"]["ppo"]["iqm"] == pytest.approx(np.mean([0.2, 0.6, 0.6, 0.8]))
    assert agg["p_improvement"]["sac < lyapunov"]["p"] == 0.0
    prof = agg["profile"]["profiles"]["ppo"]["profile"]
    taus = np.array(agg["profile"]["taus"])
    assert prof[int(np.argmin(abs(taus - 0.5)))] == pytest.approx(2 / 3)  # scores 0.8 and 0.6 are above 0.5


def test_reports_that_do_not_pair_are_refused(reports: tuple[Path, Path], tmp_path: Path) -> None:
    study, _ = reports
    other = tmp_path / "other"
    _report(other, "line", {"lyapunov": _const(1.2), "oracle": _const(0.5)})  # another env: lyapunov differs
    with pytest.raises(S.StudyError, match="lyapunov differs"):
        S.summarize(S.load_tasks(study), {"ppo": ["runs/ppo_s1"]}, S.load_tasks(other))
    seeds = tmp_path / "seeds"
    _report(seeds, "line", {"lyapunov": _const(1.0), "oracle": _const(0.5)}, seeds=[7, 8, 9, 10])
    with pytest.raises(S.StudyError, match="do not pair"):
        S.summarize(S.load_tasks(study), {"ppo": ["runs/ppo_s1"]}, S.load_tasks(seeds))


def test_bound_reports_of_separate_tasks_merge_and_a_task_twice_is_refused(reports: tuple[Path, Path],
                                                                           tmp_path: Path) -> None:
    _, bound = reports
    extra = tmp_path / "extra"
    _report(extra, "realistic", {"lyapunov": _const(2.0), "oracle": _const(1.0)})
    assert set(S.merged_tasks([bound, extra])) == {"line", "curves", "realistic"}
    single = json.loads((extra / "realistic" / "results.json").read_text())  # a one-task report: no index
    single["config"]["task"]["name"] = "realistic"
    (tmp_path / "one").mkdir()
    (tmp_path / "one" / "results.json").write_text(json.dumps(single))
    assert list(S.load_tasks(tmp_path / "one")) == ["realistic"]
    with pytest.raises(S.StudyError, match="task line is in two"):
        S.merged_tasks([bound, bound])


def test_cli_writes_the_study_and_refuses_bad_input(reports: tuple[Path, Path], tmp_path: Path) -> None:
    study, bound = reports
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "train.study", str(study), "--bound", str(bound), "--algo", "ppo=runs/ppo_*",
           "--resamples", "200", "--out", str(out)]
    r = subprocess.run(cmd, cwd=REPO, env=subprocess_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert {p.name for p in out.iterdir()} == {"study.json", "study.md", "profile.png"}
    assert "| ppo | 3 |" in (out / "study.md").read_text()
    bad = cmd[:-1] + [str(tmp_path / "out2")]
    bad[bad.index("ppo=runs/ppo_*")] = "ppo=nothing*"
    r = subprocess.run(bad, cwd=REPO, env=subprocess_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "matches no policy" in r.stderr and not (tmp_path / "out2").exists()


def test_reads_the_reports_python_m_eval_writes(tmp_path: Path) -> None:
    # a real (tiny) eval run: two tasks, so an index plus one folder per task, and a one-task report
    from eval.__main__ import main as eval_main

    common = ["--policies", "lyapunov", "los_pid", "--episodes", "1", "--episode-s", "32", "--no-progress"]
    assert eval_main(["--tasks", "line", "realistic", *common, "--out", str(tmp_path / "two")]) == 0
    assert eval_main(["--tasks", "line", *common, "--out", str(tmp_path / "one")]) == 0
    tasks = S.load_tasks(tmp_path / "two")
    assert list(tasks) == ["line", "realistic"] and list(S.load_tasks(tmp_path / "one")) == ["line"]
    s = S.summarize(tasks, {"pid": ["los_pid"]}, S.load_tasks(tmp_path / "one"), n_resamples=200)
    line = s["tasks"]["line"]
    assert line["classical"]["los_pid"]["mean"] == pytest.approx(line["algos"]["pid"]["run_means"][0])
    assert "bound" not in line  # the one-task report has no oracle
    assert len(S.episode_scores(tasks["realistic"], "los_pid")[0]) == 6  # 3 sea states x 2 trajectories
