"""``eval.jobs``: the evaluation's jobs in worker processes give the serial run's results, in job order;
bad ``--workers`` values exit 2; a worker's exception reaches the caller and no worker outlives it."""

from __future__ import annotations

import json
import time
from functools import partial
from pathlib import Path

import numpy as np
import pytest
from eval_helpers import echo_after, failing_factory

from eval import jobs
from eval.__main__ import main
from eval.evaluate import evaluate
from eval.policies import PolicySpec, baseline_spec


def workers_alive() -> list[int]:
    """The pids of this process's live worker processes (zombies and the resource tracker left out)."""
    import os

    out = []
    for d in Path("/proc").iterdir():
        try:
            stat = (d / "stat").read_text().rsplit(") ", 1)[1].split()
            cmd = (d / "cmdline").read_bytes()
        except (OSError, IndexError):
            continue
        if int(stat[1]) == os.getpid() and stat[0] != "Z" and b"spawn_main" in cmd:
            out.append(int(d.name))
    return out


SMALL = {"sea_states": [3, "paper"], "trajectories": ["line", "circle"], "episodes": 3, "seed_offset": 2,
         "episode_s": 8.0, "progress": False}


def test_workers_give_the_serial_results_in_job_order(monkeypatch: pytest.MonkeyPatch) -> None:
    specs = [baseline_spec("lyapunov"), baseline_spec("los_pid")]
    serial = evaluate(specs, **SMALL, workers=1)
    calls = []
    real = jobs.run_jobs
    monkeypatch.setattr(jobs, "run_jobs", lambda *a, **k: calls.append(a[2]) or real(*a, **k))
    parallel = evaluate(specs, **SMALL, workers=2)
    assert calls == [2]  # the jobs did run in two worker processes
    order = [(r["trajectory"], r["sea_state"], r["policy"]) for r in parallel.records]
    assert order == [(t, s, p) for t in ("line", "circle") for s in (3, "paper") for p in ("lyapunov", "los_pid")]
    assert json.dumps(parallel.results(), allow_nan=False) == json.dumps(serial.results(), allow_nan=False)
    for a, b in ((serial.errors, parallel.errors), (serial.cross_errors, parallel.cross_errors)):
        assert list(a) == list(b) and all(np.array_equal(a[k], b[k]) for k in a)
    assert list(serial.showcase) == list(parallel.showcase) == ["lyapunov", "los_pid"]
    for name, ro in serial.showcase.items():
        other = parallel.showcase[name]
        assert list(ro.traces) == list(other.traces)
        assert all(np.array_equal(ro.traces[c], other.traces[c], equal_nan=True) for c in ro.traces)
        assert np.array_equal(ro.length, other.length) and np.array_equal(ro.time, other.time)
    assert parallel.showcase_episode == serial.showcase_episode
    assert not workers_alive()


def test_run_jobs_returns_results_in_job_order(tmp_path: Path) -> None:
    done = []
    marker = str(tmp_path / "last_done")  # job 0 waits for job 3: the other worker runs jobs 1-3 meanwhile
    out = jobs.run_jobs(echo_after, [(0, 0.0, marker), (1, 0.0), (2, 0.0), (3, 0.0, None, marker)], 2,
                        lambda i, r: done.append(i))
    assert [i for i, _ in out] == [0, 1, 2, 3]
    assert done == [1, 2, 3, 0]  # finished out of order, gathered in order
    assert len({pid for _, pid in out}) == 2
    assert not workers_alive()


def test_worker_exception_reaches_the_caller_and_no_worker_survives() -> None:
    specs = [baseline_spec("lyapunov"), PolicySpec("broken", partial(failing_factory), {"action_mode": "rudder"})]
    with pytest.raises(RuntimeError, match="sentinel: this policy cannot be built"):
        evaluate(specs, **SMALL, workers=2)
    assert not workers_alive()


def test_interrupt_in_the_parent_terminates_the_workers() -> None:
    def interrupt(i: int, _: object) -> None:
        raise KeyboardInterrupt

    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        jobs.run_jobs(echo_after, [(0, 0.0)] + [(k, 30.0) for k in range(1, 6)], 2, interrupt)
    assert time.perf_counter() - t0 < 25.0  # the 30 s jobs were ended, not waited for
    assert not workers_alive()


@pytest.mark.parametrize("value", ["0", "-1", "x", "1.5"])
def test_cli_rejects_bad_workers(value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    assert main(["--policies", "lyapunov", "--workers", value, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"--workers {value!r}" in err and "integer >= 1" in err and "auto" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value, expect", [(1, 1), ("3", 3), ("auto", None)])
def test_resolve_workers(value: object, expect: int | None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(jobs.os, "cpu_count", lambda: 16)
    assert jobs.resolve_workers(value, 48) == (expect or jobs.MAX_AUTO_WORKERS)
    assert jobs.resolve_workers("auto", 3) == 3
    with pytest.raises(ValueError, match="workers 0 must be 'auto' or an integer >= 1"):
        jobs.resolve_workers(0, 48)
    with pytest.raises(ValueError, match="workers True"):
        evaluate([baseline_spec("lyapunov")], **SMALL, workers=True)


def test_worker_threads_share_the_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(jobs.os, "cpu_count", lambda: 2)
    assert jobs.worker_threads(2) == 1 and jobs.worker_threads(1) == 2 and jobs.worker_threads(8) == 1


KILLED_PARENT = """
import multiprocessing, sys
from eval_helpers import echo_after
from eval import jobs

def report(i, _):
    if i == 0:
        print(" ".join(str(p.pid) for p in multiprocessing.active_children()), flush=True)

if __name__ == "__main__":
    jobs.run_jobs(echo_after, [(0, 0.0)] + [(k, 60.0) for k in range(1, 4)], 2, report)
"""


def test_workers_exit_when_their_parent_is_killed(tmp_path: Path) -> None:
    import os
    import signal
    import subprocess
    import sys

    from eval_helpers import REPO

    script = tmp_path / "parent.py"
    script.write_text(KILLED_PARENT)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), str(Path(__file__).parent)])}
    err = tmp_path / "stderr.txt"
    with err.open("w") as f:
        proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=f, text=True, env=env)
    line = proc.stdout.readline()
    pids = [int(p) for p in line.split()]
    assert len(pids) == 2, (line, err.read_text())
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 15.0
    alive = pids
    while alive and time.monotonic() < deadline:
        time.sleep(0.2)
        alive = [p for p in pids if _alive(p)]
    for p in alive:  # do not leave them behind if the test fails
        os.kill(p, signal.SIGKILL)
    assert not alive


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[-1][0] != "Z"
    except FileNotFoundError:
        return False


def test_one_pool_serves_several_runs() -> None:
    with jobs.worker_pool(2) as pool:
        first = jobs.run_jobs(echo_after, [(0, 0.0), (1, 0.2)], 2, pool=pool)
        open_ = set(workers_alive())
        second = jobs.run_jobs(echo_after, [(0, 0.0), (1, 0.2)], 2, pool=pool)
        assert len(open_) == 2 and {p for _, p in first + second} <= open_  # the same two processes
    assert not workers_alive()
    with jobs.worker_pool(1) as none:
        assert none is None
