"""Sweep files cannot write outside ``sweeps/``, blow up memory or run unbounded grids, and a
killed driver's Ray processes are ended by the next start (the hardening issue, round 2)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from train_helpers import tiny_sweep

from train import sweep as S
from train import sweep_spec as SP


@pytest.mark.parametrize("name", ["/abs/path/x", "../../x", "..", ".", "a/b", "", "-rf", "x" * 101, 5, ["a"]])
def test_sweep_names_are_one_safe_folder_name(name) -> None:
    """Before: name /abs/path/x wrote at that absolute path and ../../x two levels up."""
    with pytest.raises(SP.SweepError, match="name = .* must be one folder name"):
        SP.parse_sweep({**tiny_sweep(), "name": name})


def test_a_bad_name_exits_2_before_anything_is_written(tmp_path: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**tiny_sweep(), "name": "../escaped"}))
    with pytest.raises(SystemExit) as e:
        S.main(["s.yaml"])
    assert e.value.code == 2 and "must be one folder name" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]
    assert not (tmp_path.parent / "escaped").exists()


def test_output_paths_are_checked_under_the_root(tmp_path: Path) -> None:
    assert S.check_under(tmp_path, tmp_path / "trials" / "a__b__s0") == (tmp_path / "trials" / "a__b__s0").resolve()
    with pytest.raises(SP.SweepError, match="outside the sweep folder"):
        S.check_under(tmp_path / "sweeps", tmp_path / "sweeps" / ".." / "x")
    os.symlink(tmp_path / "elsewhere", tmp_path / "link")
    with pytest.raises(SP.SweepError, match="outside the sweep folder"):
        S.check_under(tmp_path / "link", tmp_path / "link" / ".." / "out")


LAUGHS = "\n".join(["name: laughs", "algos: [ppo]", "tasks:", "  - env_kwargs:",
                    "      a: &a [x, x, x, x, x, x, x, x, x]"]
                   + [f"      {c}: &{c} [{', '.join(['*' + p] * 9)}]"
                      for p, c in zip("abcdefgh", "bcdefghi", strict=True)]) + "\n"


def test_billion_laughs_is_refused_in_small_memory(tmp_path: Path) -> None:
    """Before: a 586-byte file ran the machine out of memory in _task_name's json.dumps."""
    (tmp_path / "laughs.yaml").write_text(LAUGHS)
    assert len(LAUGHS) < 700
    # VmHWM: the peak of the child's own address space. ru_maxrss would carry the parent's peak over
    # fork + exec (Linux keeps it across execve), so a large pytest process failed this test by itself
    code = ("import sys\nfrom train.sweep_spec import load_sweep, SweepError\n"
            "try:\n    load_sweep(sys.argv[1])\nexcept SweepError as e:\n    print('refused', e)\n"
            "print(next(ln.split()[1] for ln in open('/proc/self/status') if ln.startswith('VmHWM:')))")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "laughs.yaml")], capture_output=True, text=True,
                       timeout=120, cwd=Path(__file__).resolve().parents[2])
    assert "refused" in r.stdout and "through aliases" in r.stdout, r.stderr[-500:]
    assert int(r.stdout.split()[-1]) < 400_000  # kB: the interpreter and numpy, not gigabytes


@pytest.mark.parametrize("text, needle", [
    ("seeds: " + "[" * 20000 + "]" * 20000, "nested too deeply"),
    ("name: big\n" + "# padding\n" * 120_000, r"characters of YAML \(limit"),
], ids=["deep", "huge"])
def test_deep_and_huge_sweep_files_are_sweep_errors(tmp_path: Path, text: str, needle: str) -> None:
    """Before: a 20 000-deep list raised RecursionError and a 200 MB file ran on."""
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(SP.SweepError, match=f"sweep file .*{needle}"):
        SP.load_sweep(tmp_path / "s.yaml")


def test_seed_counts_and_grid_products_are_bounded_before_configs_are_resolved() -> None:
    """Before: seeds: 1000000 spent minutes resolving trial configs."""
    t0 = time.perf_counter()
    with pytest.raises(SP.SweepError, match=r"seeds = 1000000 must be in \[1, 1000\]"):
        SP.parse_sweep({**tiny_sweep(), "seeds": 1_000_000})
    with pytest.raises(SP.SweepError, match="seeds: 1001 seeds, more than 1000"):
        SP.parse_sweep({**tiny_sweep(), "seeds": list(range(1001))})
    tasks = [{"name": f"t{k}", "env_kwargs": {"sea_state": 3}} for k in range(20)]
    with pytest.raises(SP.SweepError, match=r"2 algos x 20 tasks x 1000 seeds = 40000 trials, more than 10000"):
        SP.parse_sweep({**tiny_sweep(), "seeds": 1000, "tasks": tasks})
    assert time.perf_counter() - t0 < 5.0
    assert SP.parse_sweep({**tiny_sweep(), "seeds": 1000})["seeds"][-1] == 999  # at the bound: accepted


def test_a_killed_drivers_session_processes_are_ended_at_the_next_start(tmp_path: Path) -> None:
    """Ray's DashboardAgent and RuntimeEnvAgent ignore SIGTERM and outlived a SIGKILLed driver.
    Stand-ins: a process that ignores SIGTERM and carries the session's name in its command line."""
    session = tmp_path / "ray" / "session_2026-12-20_10-00-00_000001_4242"
    agent = subprocess.Popen([sys.executable, "-c", "import signal, time; signal.signal(signal.SIGTERM, "
                              "signal.SIG_IGN); time.sleep(120)", f"--session-dir={session}"])
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", "--session-dir=/x/session_other"])
    # the session's name, but not as a path component (a log viewer's argument): not Ray's, kept
    viewer = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", f"ray-{session.name}.log"])
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    try:
        (tmp_path / S.RAY_SESSION_FILE).write_text(f'{{"driver_pid": {dead.pid}, "session_dir": "{session}"}}')
        done = S.cleanup_killed_session(tmp_path)
        assert agent.wait(timeout=10) == -9 and any(str(agent.pid) in m for m in done)
        assert other.poll() is None and viewer.poll() is None  # not this session's Ray processes
        assert S.processes_of_session("/x/session_") == []  # a malformed name matches nothing
        assert not (tmp_path / S.RAY_SESSION_FILE).exists()
        # a live driver's session is left alone
        agent2 = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", f"--session-dir={session}"])
        (tmp_path / S.RAY_SESSION_FILE).write_text(f'{{"driver_pid": {os.getpid()}, "session_dir": "{session}"}}')
        assert S.cleanup_killed_session(tmp_path) == [] and agent2.poll() is None
        agent2.kill()
    finally:
        for p in (agent, other, viewer):
            if p.poll() is None:
                p.kill()
