"""Thread set-up of ``asv_gym.threads``: configuration logic, not timings.

Each check runs in a fresh interpreter, because the OpenMP runtime reads its variables once,
when numba starts its thread pool. All of these failed before ``asv_gym/threads.py`` existed:
``import asv_gym`` left libgomp's spinning default (OMP_WAIT_POLICY unset) in force.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# a parallel kernel call (N = 512 >= the simulator's PARALLEL_THRESHOLD) starts numba's pool;
# OMP_DISPLAY_ENV makes the libgomp that numba loaded print the wait policy it actually uses
PARALLEL_STEP = textwrap.dedent("""
    import os, sys
    import numpy as np
    import asv_gym
    env = asv_gym.ASVTrackingVectorEnv(512)
    assert env.core.sim.parallel
    env.reset(seed=0)
    env.step(np.zeros((512, 1)))
    import numba
    print("LAYER", numba.threading_layer())
    print("POLICY", os.environ.get("OMP_WAIT_POLICY"))
""")


def _python(code: str, **env_changes: str | None) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    for k, v in env_changes.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    res = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    return res


def _lines(res: subprocess.CompletedProcess, key: str) -> list[str]:
    return [ln.split(None, 1)[1] for ln in res.stdout.splitlines() if ln.startswith(key + " ")]


def test_import_sets_a_passive_wait_policy_that_numbas_openmp_pool_uses():
    res = _python(PARALLEL_STEP, OMP_WAIT_POLICY=None, NUMBA_THREADING_LAYER=None, OMP_DISPLAY_ENV="true")
    assert _lines(res, "POLICY") == ["PASSIVE"]
    layer = _lines(res, "LAYER")[0]
    # omp is numba's first choice here (no TBB); where it is missing numba falls back to
    # workqueue, which never spins, so either layer is a non-busy-waiting set-up
    assert layer in ("omp", "workqueue"), layer
    if layer == "omp":
        assert "OMP_WAIT_POLICY = 'PASSIVE'" in res.stderr, res.stderr[-2000:]


def test_a_users_explicit_variables_are_kept():
    res = _python(PARALLEL_STEP, OMP_WAIT_POLICY="ACTIVE", OMP_DISPLAY_ENV="true")
    assert _lines(res, "POLICY") == ["ACTIVE"]
    if _lines(res, "LAYER")[0] == "omp":
        assert "OMP_WAIT_POLICY = 'ACTIVE'" in res.stderr
    # an explicit layer choice goes through to numba untouched
    res = _python(PARALLEL_STEP, NUMBA_THREADING_LAYER="workqueue")
    assert _lines(res, "LAYER") == ["workqueue"]


def test_configure_numba_threading_fills_in_only_missing_variables(monkeypatch):
    from asv_gym import threads

    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    assert threads.configure_numba_threading() == {"OMP_WAIT_POLICY": "PASSIVE"}
    assert os.environ["OMP_WAIT_POLICY"] == "PASSIVE"
    monkeypatch.setenv("OMP_WAIT_POLICY", "")  # set, even empty: the user's
    assert threads.configure_numba_threading() == {}
    assert os.environ["OMP_WAIT_POLICY"] == ""


TORCH = textwrap.dedent("""
    import torch
    from asv_gym.threads import configure_torch_threads
    print("BEFORE", torch.get_num_threads())
    print("AFTER", configure_torch_threads())
    print("NOW", torch.get_num_threads())
""")


def test_configure_torch_threads_picks_one_thread_unless_the_user_chose():
    res = _python(TORCH, OMP_NUM_THREADS=None, MKL_NUM_THREADS=None)
    assert _lines(res, "AFTER") == ["1"] and _lines(res, "NOW") == ["1"]
    res = _python(TORCH, OMP_NUM_THREADS="2", MKL_NUM_THREADS=None)
    assert _lines(res, "BEFORE") == ["2"] and _lines(res, "AFTER") == ["2"] and _lines(res, "NOW") == ["2"]


def test_configure_torch_threads_rejects_bad_counts():
    import pytest

    from asv_gym.threads import configure_torch_threads

    for bad in (0, True, 1.5, "2"):
        with pytest.raises(ValueError, match="num_threads"):
            configure_torch_threads(bad)  # type: ignore[arg-type]


def test_trainer_uses_the_shared_torch_thread_set_up():
    """train/trainer.py calls configure_torch_threads instead of its own torch.set_num_threads(1)."""
    src = (REPO / "train" / "trainer.py").read_text()
    assert "configure_torch_threads()" in src and "torch.set_num_threads(" not in src


def test_vector_env_runs_serial_when_numba_has_one_thread():
    """With one numba thread the parallel kernel is only overhead (failed before: N >= 256 always parallel)."""
    code = textwrap.dedent("""
        import asv_gym
        from asv_gym.envs import kernel
        print("KERNEL", asv_gym.ASVTrackingVectorEnv(512).core._step_kernel is kernel._env_step_parallel)
    """)
    assert _lines(_python(code, NUMBA_NUM_THREADS="1"), "KERNEL") == ["False"]
    assert _lines(_python(code, NUMBA_NUM_THREADS="2"), "KERNEL") == ["True"]
