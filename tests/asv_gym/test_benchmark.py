"""``python -m asv_gym.benchmark`` runs and reports (not a timed test: no speeds asserted)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KEYS = {"pendulum_v1", "single", "vector_1", "vector_64", "vector_1024", "kernel_1", "kernel_1024",
        "single_filter", "vector_1024_filter", "kernel_1024_filter", "vector_1024_paper_platform", "single_sensors"}


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "asv_gym.benchmark", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=180)


def test_json_output_is_one_line_with_positive_rates():
    res = _run("--json", "--seconds", "0.05", "--repeats", "1")
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stdout
    data = json.loads(lines[0])
    assert set(data) == KEYS
    for k, v in data.items():
        assert isinstance(v, (int, float)) and math.isfinite(v) and v > 0, (k, v)


def test_sensor_ratios_print_four_positive_ratios():
    res = _run("--sensor-ratios", "1", "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert set(data) == {f"{k}_{c}" for k in ("single_sensors_over_ideal", "paper_platform_over_ideal_1024")
                         for c in ("cpu", "wall")}
    assert all(math.isfinite(v) and v > 0 for v in data.values()), data


def test_env_ratios_print_four_positive_ratios():
    res = _run("--env-ratios", "1", "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert set(data) == {f"{k}_over_pendulum_{c}" for k in ("single", "vector_1") for c in ("cpu", "wall")}
    assert all(math.isfinite(v) and v > 0 for v in data.values()), data
    text = _run("--env-ratios", "1")
    assert text.returncode == 0 and "gym.make / Pendulum-v1 rate: CPU" in text.stdout, text.stderr


def test_bad_arguments_are_rejected():
    res = _run("--json", "--seconds", "0")
    assert res.returncode == 2 and "--seconds 0.0 must be > 0" in res.stderr


def _spinners() -> list[int]:
    """Pids of live busy-neighbour processes of the benchmark (matched by their code)."""
    from asv_gym.benchmark import _SPIN

    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().split(b"\0")
                state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if _SPIN.encode() in cmd and state != "Z":
                out.append(int(d.name))
    return out


def test_load_option_prints_idle_and_loaded_tables_and_stops_its_neighbours():
    """Hardening (failed before: no --load option, argparse exit 2)."""
    res = _run("--json", "--seconds", "0.05", "--repeats", "1", "--load")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert set(data) == {"idle", "loaded"} and set(data["idle"]) == set(data["loaded"]) == KEYS
    assert all(v > 0 for part in data.values() for v in part.values())
    res = _run("--seconds", "0.05", "--repeats", "1", "--load", "2")
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert "with 2 busy" in lines[0] and max(map(len, lines)) <= 80
    assert any(ln.startswith("vector env N = 1024 / N = 64") and "x loaded" in ln for ln in lines)
    assert _spinners() == []
    bad = _run("--load", "-1")
    assert bad.returncode == 2 and "--load -1 must be in [0, 64]" in bad.stderr


def test_busy_neighbours_are_stopped_on_error_and_die_with_their_parent():
    import pytest

    from asv_gym.benchmark import busy_neighbours

    with pytest.raises(RuntimeError), busy_neighbours(2) as procs:
        assert all(p.poll() is None for p in procs)
        raise RuntimeError("boom")
    assert all(p.returncode is not None for p in procs)
    # a benchmark killed with SIGKILL cannot clean up: its orphaned neighbours notice and exit
    code = ("import os, time\nfrom asv_gym.benchmark import busy_neighbours\n"
            "with busy_neighbours(1) as p:\n    print(p[0].pid, flush=True)\n    os.kill(os.getpid(), 9)\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == -9
    pid = int(res.stdout.split()[0])
    import time

    for _ in range(300):  # polls for up to 30 s on a loaded machine; it exits within milliseconds
        if pid not in _spinners():
            break
        time.sleep(0.1)
    assert pid not in _spinners()
