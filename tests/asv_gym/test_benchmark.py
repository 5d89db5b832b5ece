"""``python -m asv_gym.benchmark`` runs and reports (not a timed test: no speeds asserted)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KEYS = {"pendulum_v1", "single", "vector_1", "vector_64", "vector_1024", "kernel_1", "kernel_1024"}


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


def test_bad_arguments_are_rejected():
    res = _run("--json", "--seconds", "0")
    assert res.returncode == 2 and "--seconds 0.0 must be > 0" in res.stderr
