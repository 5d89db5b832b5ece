"""``python -m baselines.benchmark``: the MPC row runs and reports (not a timed test: no speeds asserted)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
pytest.importorskip("osqp")


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "baselines.benchmark", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)


def test_json_is_one_line_with_positive_ms_per_vehicle_step_at_1_and_64():
    res = _run("--json", "--seconds", "0.05", "--repeats", "1")
    assert res.returncode == 0, res.stderr
    (line,) = [ln for ln in res.stdout.splitlines() if ln.strip()]
    data = json.loads(line)
    assert set(data) == {"mpc_1_ms", "mpc_64_ms"}
    assert all(isinstance(v, float) and math.isfinite(v) and v > 0 for v in data.values())


def test_text_rows_and_bad_arguments():
    res = _run("--seconds", "0.05", "--repeats", "1")
    assert res.returncode == 0, res.stderr
    assert [ln.split(":")[0] for ln in res.stdout.splitlines()] == ["MPC baseline predict, N = 1",
                                                                    "MPC baseline predict, N = 64"]
    bad = _run("--repeats", "0")
    assert bad.returncode == 2 and "--repeats 0 in [1, 1000]" in bad.stderr
