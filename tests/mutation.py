"""Mutation testing of the numeric core with mutmut 2 (not in CI: slow).

    python -m tests.mutation eval/metrics.py asv_gym/physics/sea/drift.py ...   # run
    python -m tests.mutation --results                                         # survivors
    python -m tests.mutation --named      # issue 15's eight one-line bugs, each must be killed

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
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent

# module (or folder prefix) -> the tests that cover it; the longest matching prefix wins
TESTS: dict[str, list[str]] = {
    "eval/metrics.py": ["tests/eval/test_metrics.py"],
    "asv_gym/tasks.py": ["tests/asv_gym/test_tasks.py"],
    "asv_gym/observation.py": ["tests/asv_gym/test_observation.py"],
    "train/residual.py": ["tests/train/test_residual.py"],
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


# issue 15's eight one-line bugs (file, original text, mutated text, the tests that must kill it):
# ``python -m tests.mutation --named`` applies each, runs its tests and restores the file
NAMED: list[tuple[str, str, str, list[str]]] = [
    ("asv_gym/envs/core.py", "- consts[K_WEFFORT] * an * an", "+ consts[K_WEFFORT] * an * an",
     ["tests/asv_gym/test_reward.py"]),
    ("eval/metrics.py", "stats.trim_mean(_arr(x), 0.25, axis=axis)", "stats.trim_mean(_arr(x), 0.2, axis=axis)",
     ["tests/eval/test_metrics.py"]),
    ("eval/metrics.py", "n_resamples=n_resamples, confidence_level=confidence,\n                              "
     "method=\"percentile\", vectorized=True, axis=-1, rng=np.random.default_rng(seed))\n    return "
     "float(res.confidence_interval.low), float(res.confidence_interval.high)\n\n\ndef stratified",
     "n_resamples=n_resamples, confidence_level=0.9,\n                              "
     "method=\"percentile\", vectorized=True, axis=-1, rng=np.random.default_rng(seed))\n    return "
     "float(res.confidence_interval.low), float(res.confidence_interval.high)\n\n\ndef stratified",
     ["tests/eval/test_metrics.py"]),
    ("asv_gym/physics/params.py", "yaw_quadratic_factor: float = 10.0", "yaw_quadratic_factor: float = 11.0",
     ["tests/asv_gym/physics/test_calm_water.py::test_constant_steering_gives_a_steady_turn"]),
    ("asv_gym/physics/sea/drift.py", "return (0.5 * RHO", "return (0.605 * RHO",
     ["tests/asv_gym/physics/sea/test_wave_response.py"]),
    ("asv_gym/physics/sea/filter.py", "    lam = sea[S_LAMBDA]", "    lam = 1.1 * sea[S_LAMBDA]",
     ["tests/asv_gym/physics/sea/test_elevation.py::test_filter_transition_is_the_matrix_exponential_of_eq_10"]),
    ("baselines/lyapunov.py", "a_p=float(hull.m66 * w**3 / (lm * u))", "a_p=float(1.1 * hull.m66 * w**3 / (lm * u))",
     ["tests/baselines/test_lyapunov_function.py::test_design_gives_the_documented_gains_and_a_triple_pole"]),
    ("baselines/lyapunov.py", 'm = m - hull.yaw_coriolis(d["p"], d["q"])', 'm = m + hull.yaw_coriolis(d["p"], d["q"])',
     ["tests/baselines/test_lyapunov_function.py::test_coriolis_compensation_cancels_the_yaw_row_of_omega_x_M_omega"]),
]


def run_named() -> int:
    """Apply each NAMED mutation, run its tests, restore; 0 when every one was killed."""
    survived = 0
    for path, old, new, tests in NAMED:
        f = ROOT / path
        src = f.read_text()
        if src.count(old) != 1:
            raise SystemExit(f"{path}: the original text of a named mutation is not found once: {old!r}")
        try:
            f.write_text(src.replace(old, new))
            rc = run_tests(tests)
        finally:
            f.write_text(src)
            clear_numba_cache()
        killed = rc != 0
        survived += not killed
        print(f"{'KILLED  ' if killed else 'SURVIVED'} {path}: {old.splitlines()[0].strip()!r} -> "
              f"{new.splitlines()[0].strip()!r}  by {' '.join(tests)}", flush=True)
    return 1 if survived else 0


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
    # a fresh bytecode cache: a same-size mutant written within the second of the last import
    # would otherwise be read from the stale .pyc (mtime + size check) and falsely "survive"
    with tempfile.TemporaryDirectory() as pyc:
        env = {**os.environ, "PYTHONPYCACHEPREFIX": pyc}
        rc = subprocess.call(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # mutmut 2 counts only exit status 1 as a kill: a mutant that breaks the import makes pytest exit
    # with 2 (collection error) and would be recorded as a survivor. Every failure is a kill; 5 (no
    # tests collected) is not the mutant's doing and stays a survivor, to be looked at.
    return 0 if rc in (0, 5) else 1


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
    ap.add_argument("--named", action="store_true", help="check that the tests kill issue 15's eight mutations")
    ap.add_argument("--run-tests", nargs="+", metavar="TEST", help=argparse.SUPPRESS)  # the per-mutant runner
    a = ap.parse_args(argv)
    os.chdir(ROOT)
    if a.run_tests:
        return run_tests(a.run_tests)
    if a.results:
        return subprocess.call(["mutmut", "results"], cwd=ROOT)
    if a.named:
        return run_named()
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
