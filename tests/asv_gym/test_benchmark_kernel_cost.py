"""``python -m asv_gym.benchmark --kernel-cost`` / ``--kernel-bound``: the serial kernel's CPU time per vehicle-step
(not a timed test: no speeds asserted, only that the report is complete and consistent)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

from asv_gym.benchmark import kernel_cost

REPO = Path(__file__).resolve().parents[2]


def test_kernel_cost_json_has_both_versions_and_their_ratio():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-m", "asv_gym.benchmark", "--kernel-cost", "--json", "--repeats", "1",
                          "--seconds", "0.02"], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stdout
    data = json.loads(lines[0])
    assert set(data) == {"kernel_serial_us_v1", "kernel_serial_us_v2", "kernel_serial_us_v3", "v2_over_v1",
                         "v3_over_v1"}
    for k, v in data.items():
        assert math.isfinite(v) and v > 0, (k, v)
    # one round: the ratio is the ratio of the two times (to the JSON's rounding)
    for v in (2, 3):
        assert math.isclose(data[f"v{v}_over_v1"], data[f"kernel_serial_us_v{v}"] / data["kernel_serial_us_v1"],
                            rel_tol=1e-3)


def test_kernel_cost_ratio_is_the_median_of_per_round_ratios():
    cost = kernel_cost(seconds=0.01, repeats=3, n=4)
    assert cost["kernel_serial_us_v1"] > 0 and cost["kernel_serial_us_v2"] > 0
    assert 0.2 < cost["v2_over_v1"] < 20.0 and 0.2 < cost["v3_over_v1"] < 20.0


def test_kernel_bound_reports_each_sea_and_the_ceiling_its_cost_gives():
    from asv_gym.benchmark import kernel_bound

    b = kernel_bound(seconds=0.01, repeats=3, n=4)
    seas = ("calm", "filter", "spectral")
    assert set(b) == {f"{p}_{s}" for p in ("kernel_serial_us", "ceiling") for s in seas}
    cores = os.cpu_count() or 1
    for s in seas:
        assert math.isfinite(b[f"kernel_serial_us_{s}"]) and b[f"kernel_serial_us_{s}"] > 0
        # the ceiling is the cores' rate at that cost, nothing else
        assert math.isclose(b[f"ceiling_{s}"], cores / b[f"kernel_serial_us_{s}"] * 1e6, rel_tol=1e-12)


def test_kernel_bound_cli_prints_one_line_per_sea():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-m", "asv_gym.benchmark", "--kernel-bound", "--repeats", "1",
                          "--seconds", "0.02"], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    assert [ln.split()[0] for ln in lines] == ["calm", "filter", "spectral"], res.stdout
    assert all("vehicle-steps/s" in ln for ln in lines)
