"""Mutation testing of the numeric core with mutmut 2 (not in CI: slow).

    python -m tests.mutation eval/metrics.py asv_gym/physics/sea/drift.py ...   # run
    python -m tests.mutation --results                                         # survivors

Each path is mutated by ``mutmut run`` (one mutant at a time, written into the file in place
and restored after), and each mutant runs only the tests that cover that module
(``TESTS`` below, ``pytest -x``), so a mutant costs seconds. mutmut 2 rather than 3: mutmut 3
rewrites every function into a Python trampoline, which numba's ``@njit`` cannot compile.
numba's on-disk cache does not notice a mutated function called from another file, so the
runner deletes every ``*.nbi`` / ``*.nbc`` before each test run (and once after). Results
accumulate in ``.mutmut-cache`` (ignored by git); ``mutmut show ID`` prints a mutant's diff.
Requires the ``mutation`` extra (``pip install mutmut==2.5.1``). Run it under ``nice``: the
machine is shared.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shlex
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# module (or folder prefix) -> the tests that cover it; the longest matching prefix wins
TESTS: dict[str, list[str]] = {
    "eval/metrics.py": ["tests/eval/test_metrics.py"],
    "asv_gym/envs/core.py": ["tests/asv_gym/test_reward.py", "tests/asv_gym/test_env.py",
                             "tests/asv_gym/test_observation.py", "tests/asv_gym/test_trajectories.py"],
    "asv_gym/physics/sea/drift.py": ["tests/asv_gym/physics/sea/test_wave_response.py"],
    "asv_gym/physics/sea/filter.py": ["tests/asv_gym/physics/sea/test_elevation.py"],
    "asv_gym/physics/sea/spectra.py": ["tests/asv_gym/physics/sea/test_spectra.py",
                                       "tests/asv_gym/physics/sea/test_states.py"],
    "asv_gym/physics/sea": ["tests/asv_gym/physics/sea"],
    "asv_gym/physics": ["tests/asv_gym/physics"],
    "baselines/lyapunov.py": ["tests/baselines/test_lyapunov_function.py", "tests/baselines/test_paper_scenario.py"],
    "baselines/los_pid.py": ["tests/baselines/test_los_pid.py"],
    "baselines/mpc.py": ["tests/baselines/test_mpc.py"],
    "baselines/mpc_model.py": ["tests/baselines/test_mpc.py"],
    "baselines": ["tests/baselines"],
}


def tests_for(path: str) -> list[str]:
    keys = [k for k in TESTS if path == k or path.startswith(k.rstrip("/") + "/")]
    if not keys:
        raise SystemExit(f"no tests mapped for {path!r}; known: {sorted(TESTS)}")
    return TESTS[max(keys, key=len)]


def clear_numba_cache() -> None:
    for pattern in ("*.nbi", "*.nbc"):
        for f in ROOT.rglob(pattern):
            f.unlink(missing_ok=True)


def run_tests(tests: list[str]) -> int:
    """The runner mutmut calls for every mutant: fresh numba cache, then the module's tests."""
    clear_numba_cache()
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:randomly", *tests]
    return subprocess.call(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def mutate(path: str) -> int:
    tests = tests_for(path)
    runner = shlex.join([sys.executable, "-m", "tests.mutation", "--run-tests", *tests])
    cmd = ["mutmut", "run", "--paths-to-mutate", path, "--runner", runner, "--tests-dir", "tests",
           "--simple-output", "--no-progress"]
    print("$", shlex.join(cmd), flush=True)
    try:
        return subprocess.call(cmd, cwd=ROOT)
    finally:
        # mutmut restores the file after each mutant; an interrupted run could leave one behind
        dirty = subprocess.run(["git", "diff", "--name-only", "--", path], cwd=ROOT, capture_output=True,
                               text=True).stdout.split()
        if dirty:
            print(f"restoring {dirty} (interrupted mutant)", file=sys.stderr)
            subprocess.call(["git", "checkout", "--", *dirty], cwd=ROOT)
        clear_numba_cache()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.mutation", description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help=f"modules to mutate (prefixes of {sorted(TESTS)})")
    ap.add_argument("--results", action="store_true", help="print mutmut's results (survivors) and exit")
    ap.add_argument("--run-tests", nargs="+", metavar="TEST", help=argparse.SUPPRESS)  # the per-mutant runner
    a = ap.parse_args(argv)
    os.chdir(ROOT)
    if a.run_tests:
        return run_tests(a.run_tests)
    if a.results:
        return subprocess.call(["mutmut", "results"], cwd=ROOT)
    if not a.paths:
        ap.error("give at least one module path, e.g. eval/metrics.py")
    rc = 0
    for p in a.paths:
        if not (ROOT / p).exists():
            ap.error(f"no such path: {p!r}")
        rc |= mutate(p)
    return rc


if __name__ == "__main__":
    sys.exit(main())
