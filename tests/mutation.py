"""Mutation testing of the numeric core with mutmut 2 (not in CI: slow).

    python -m tests.mutation eval/metrics.py asv_gym/physics/sea/drift.py ...   # run
    python -m tests.mutation --results                                         # survivors
    python -m tests.mutation --named      # eight named one-line bugs, each must be killed
    python -m tests.mutation --sample 300 --workers 2   # a seeded random sample over SCOPE
    python -m tests.mutation --sample-report            # its score, CI and survivors

Each path is mutated by ``mutmut run`` (one mutant at a time, written into the file in place
and restored after), and each mutant runs only the tests that cover that module
(``TESTS`` below, ``pytest -x``), so a mutant costs seconds. mutmut 2 rather than 3: mutmut 3
rewrites every function into a Python trampoline, which numba's ``@njit`` cannot compile.
numba's on-disk cache does not notice a mutated function called from another file, so the
runner deletes every ``*.nbi`` / ``*.nbc`` before each test run (and once after). Results
accumulate in ``.mutmut-cache`` (ignored by git); ``mutmut show ID`` prints a mutant's diff.
Requires the ``mutation`` extra (``pip install mutmut==2.5.1``). Run it under ``nice``: the
machine is shared.

``--sample N`` estimates the score over the whole of ``SCOPE`` (the scoped modules, about 7,300
mutants: hours per module on two cores, since a mutant of a numba kernel recompiles the
simulator) from a simple random sample of N of mutmut's own mutants, drawn with a seeded
generator. Each worker mutates its own copy of the tree, first checks that the module's tests
pass there unmutated (a failing baseline would count every mutant as killed), and kills a test
run that takes more than ``TIMEOUT_FACTOR`` times that baseline (reported as "timeout", counted
as killed: the mutant made the code hang). Results go to ``.mutation-results/`` one JSON line
per mutant, so an interrupted sample resumes; ``--sample-report`` prints the kill rate with its
Wilson 95 % interval and every survivor's diff.
"""

from __future__ import annotations

import argparse
import difflib
import json
import math
import os
import pathlib
import queue
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent

# module (or folder prefix) -> the tests that cover it; the longest matching prefix wins
TESTS: dict[str, list[str]] = {
    "eval/metrics.py": ["tests/eval/test_metrics.py"],
    "asv_gym/tasks.py": ["tests/asv_gym/test_tasks.py"],
    "asv_gym/observation.py": ["tests/asv_gym/test_observation.py"],
    "asv_gym/policy/residual.py": ["tests/train/test_residual.py", "tests/asv_gym/policy"],
    # the input checks first (fast), then the env's behaviour, vector env, conditions and sensors
    "asv_gym/envs": ["tests/asv_gym/test_errors.py", "tests/asv_gym/test_reward.py", "tests/asv_gym/test_schema.py",
                     "tests/asv_gym/test_episode.py",
                             "tests/asv_gym/test_env.py", "tests/asv_gym/test_observation.py",
                             "tests/asv_gym/test_trajectories.py", "tests/asv_gym/physics/test_current_wind.py",
                             "tests/asv_gym/test_vector_env.py", "tests/asv_gym/test_conditions.py",
                             "tests/asv_gym/sensors"],
    "asv_gym/physics/sea/drift.py": ["tests/asv_gym/physics/sea/test_wave_response.py"],
    "asv_gym/physics/sea/filter.py": ["tests/asv_gym/physics/sea/test_elevation.py"],
    "asv_gym/physics/sea/spectra.py": ["tests/asv_gym/physics/sea/test_spectra.py",
                                       "tests/asv_gym/physics/sea/test_states.py"],
    "asv_gym/physics/sea": ["tests/asv_gym/physics/sea"],
    # the database builder and its CLI: nothing at run time imports them
    "asv_gym/physics/hull/build.py": ["tests/asv_gym/physics/hull"],
    "asv_gym/physics/hull/__main__.py": ["tests/asv_gym/physics/hull"],
    "asv_gym/physics": ["tests/asv_gym/physics"],
    "baselines/lyapunov.py": ["tests/baselines/test_lyapunov_function.py", "tests/baselines/test_paper_scenario.py"],
    "baselines/los_pid.py": ["tests/baselines/test_los_pid.py"],
    "baselines/mpc.py": ["tests/baselines/test_mpc.py"],
    "baselines/mpc_model.py": ["tests/baselines/test_mpc.py"],
    "baselines": ["tests/baselines"],
}


# eight named one-line bugs (file, original text, mutated text, the tests that must kill it):
# ``python -m tests.mutation --named`` applies each, runs its tests and restores the file
NAMED: list[tuple[str, str, str, list[str]]] = [
    ("asv_gym/envs/reward.py", "-(w_effort * an * an)", "+(w_effort * an * an)",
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
    rc, _ = _timed_tests(ROOT, tests, None)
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


# the modules whose mutation score docs/testing.md reports
SCOPE = ("asv_gym/physics", "asv_gym/envs", "eval/metrics.py", "baselines")
RESULTS = ROOT / ".mutation-results"
TIMEOUT_FACTOR = 3.0


def scope_files(scope: tuple[str, ...] = SCOPE) -> list[str]:
    out: list[str] = []
    for s in scope:
        p = ROOT / s
        files = sorted(p.rglob("*.py")) if p.is_dir() else [p]
        out += [f.relative_to(ROOT).as_posix() for f in files]
    return out


def enumerate_mutants(files: list[str]) -> list[dict]:
    """Every mutmut mutant of ``files``: (file, line number, index on the line, the line)."""
    import mutmut

    out = []
    for f in files:
        for mid in mutmut.list_mutations(mutmut.Context(filename=f)):
            out.append({"file": f, "line_number": mid.line_number, "index": mid.index, "line": mid.line})
    return out


def mutant_key(m: dict) -> str:
    return f"{m['file']}:{m['line_number']}:{m['index']}"


def mutated_source(root: pathlib.Path, m: dict) -> tuple[str, str]:
    """(original, mutated) source of mutant ``m`` of the copy at ``root``."""
    import mutmut

    path = root / m["file"]
    src = path.read_text()
    lines = src.split("\n")
    ln = m["line_number"]
    if ln >= len(lines) or lines[ln] != m["line"]:  # the file was edited since: find the line by its text
        hits = [i for i, line in enumerate(lines) if line == m["line"]]
        if not hits:
            raise RuntimeError(f"mutant {mutant_key(m)}: its line {m['line']!r} is no longer in {m['file']}")
        ln = min(hits, key=lambda i: abs(i - m["line_number"]))
    mid = mutmut.RelativeMutationID(line=m["line"], index=m["index"], line_number=ln, filename=m["file"])
    new, n = mutmut.mutate(mutmut.Context(source=src, mutation_id=mid, filename=m["file"]))
    if n != 1:
        raise RuntimeError(f"mutant {mutant_key(m)} not found in {path}")
    return src, new


def _copy_tree(dst: pathlib.Path) -> None:
    """The tracked and untracked-but-not-ignored files of the checkout, into ``dst``."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split("\n")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file():
            (dst / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / f)


def _timed_tests(root: pathlib.Path, tests: list[str], timeout: float | None) -> tuple[int | None, float]:
    """pytest -x over ``tests`` in the copy at ``root`` with fresh numba and bytecode caches:
    (exit status or None on timeout, seconds)."""
    for pattern in ("*.nbi", "*.nbc"):
        for f in root.rglob(pattern):
            f.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-n", "0", "-p", "no:cacheprovider", "-p", "no:randomly",
           *tests]
    t0 = time.perf_counter()
    # a fresh bytecode cache: a same-size mutant written within the second of the last import
    # would otherwise be read from the stale .pyc (mtime + size check) and falsely "survive"
    with tempfile.TemporaryDirectory() as pyc:
        env = {**os.environ, "PYTHONPYCACHEPREFIX": pyc, "PYTHONPATH": str(root)}
        proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            rc: int | None = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.wait()
            rc = None
    return rc, time.perf_counter() - t0


def _diff(m: dict, old: str, new: str) -> str:
    return "".join(l for l in difflib.unified_diff(old.splitlines(True), new.splitlines(True), n=0)
                   if l[:1] in "+-" and not l.startswith(("+++", "---")))


def _run_pool(todo: list[dict], out: pathlib.Path, workers: int) -> None:
    """Run ``todo`` in order over ``workers`` threads, each with its own copy of the tree."""
    import threading

    jobs: queue.Queue = queue.Queue()
    for m in todo:
        jobs.put(m)
    lock = threading.Lock()
    baselines: dict[tuple[str, ...], float | None] = {}  # shared: the copies are identical
    with ThreadPoolExecutor(workers) as ex:
        for f in [ex.submit(_worker, w, jobs, out, lock, baselines) for w in range(min(workers, len(todo)))]:
            f.result()


def _worker(i: int, jobs, out: pathlib.Path, lock, baselines: dict) -> None:
    root = pathlib.Path(tempfile.mkdtemp(prefix=f"asv-mutation-{i}-"))
    try:
        _copy_tree(root)
        while True:
            try:
                m = jobs.get_nowait()
            except queue.Empty:
                return
            tests = tests_for(m["file"])
            key = tuple(tests)
            with lock:
                measure = key not in baselines
                if measure:
                    baselines[key] = None  # being measured by this worker
            if measure:
                rc, dt = _timed_tests(root, tests, None)
                if rc != 0:
                    raise SystemExit(f"worker {i}: {tests} fail on the unmutated tree (exit {rc}); fix that first")
                baselines[key] = dt
                print(f"[w{i}] baseline {' '.join(tests)}: {dt:.0f} s", flush=True)
            base = baselines[key]  # None while another worker measures it: a generous limit meanwhile
            path = root / m["file"]
            old, new = mutated_source(root, m)
            try:
                path.write_text(new)
                rc, dt = _timed_tests(root, tests, 600.0 if base is None else max(60.0, TIMEOUT_FACTOR * base))
            finally:
                path.write_text(old)
            status = "timeout" if rc is None else "survived" if rc in (0, 5) else "killed"
            m = {k: m[k] for k in ("file", "line_number", "index", "line", "rank") if k in m}
            rec = {**m, "status": status, "exit": rc, "seconds": round(dt, 1), "diff": _diff(m, old, new),
                   "tests": tests}
            with lock, out.open("a") as fh:
                fh.write(json.dumps(rec) + "\n")
            print(f"[w{i}] {status:8s} {mutant_key(m)} ({dt:.0f} s) {rec['diff'].strip()[:120]!r}", flush=True)
    finally:
        shutil.rmtree(root, ignore_errors=True)


def sample_path(seed: int) -> pathlib.Path:
    return RESULTS / f"sample-seed{seed}.jsonl"


def draw_sample(population: list[dict], n: int, seed: int) -> list[dict]:
    """``n`` mutants drawn without replacement (seeded), in a seeded random order ("rank"): the
    first k of them are a simple random sample too, so an interrupted run still gives an
    unbiased estimate from its longest completed prefix."""
    import numpy as np

    rng = np.random.default_rng(seed)
    idx = rng.choice(len(population), size=min(n, len(population)), replace=False)
    idx = np.sort(idx)[rng.permutation(idx.size)]
    return [{**population[k], "rank": rank} for rank, k in enumerate(idx)]


def run_sample(n: int, seed: int, workers: int) -> int:
    """Draw ``n`` mutants of SCOPE at random (seeded), run those not yet recorded."""

    population = enumerate_mutants(scope_files())
    chosen = draw_sample(population, n, seed)
    RESULTS.mkdir(exist_ok=True)
    plan = RESULTS / f"sample-seed{seed}-plan.json"
    if not plan.exists():  # the draw, fixed at the first run (later edits of the sources move line numbers)
        plan.write_text(json.dumps({"population": len(population), "sample": [mutant_key(m) for m in chosen]}))
    out = sample_path(seed)
    done = {mutant_key(json.loads(l)) for l in out.read_text().splitlines()} if out.exists() else set()
    todo = [m for m in chosen if mutant_key(m) not in done]
    print(f"{len(population)} mutants in {SCOPE}; sample of {len(chosen)} (seed {seed}); {len(todo)} to run",
          flush=True)
    _run_pool(todo, out, workers)
    return sample_report(seed)


def recheck(seed: int, workers: int) -> int:
    """Run the survivors of ``seed``'s sample again against the current tests (after tests were added)."""
    recs = [json.loads(l) for l in sample_path(seed).read_text().splitlines()]
    out = recheck_path(seed)
    done = {mutant_key(json.loads(l)) for l in out.read_text().splitlines()} if out.exists() else set()
    todo = [r for r in recs if r["status"] == "survived" and equivalent_reason(r) is None
            and mutant_key(r) not in done]
    print(f"re-checking {len(todo)} survivors of sample seed {seed} against the current tests", flush=True)
    _run_pool(todo, out, workers)
    return sample_report(seed)


def recheck_path(seed: int) -> pathlib.Path:
    return RESULTS / f"sample-seed{seed}-recheck.jsonl"


def equivalent_reason(r: dict) -> str | None:
    return EQUIVALENT.get((r["file"], r["diff"]))


# surviving mutants judged equivalent (no test can tell them from the original), with the reason;
# keyed by (file, the mutant's diff) so edits elsewhere in the file keep the key
EQUIVALENT: dict[tuple[str, str], str] = {
    ("asv_gym/physics/hull/build.py",
     '-                   n_jobs: int = 1, progress: bool = False, command: str = "") -> HydroDatabase:\n'
     '+                   n_jobs: int = 2, progress: bool = False, command: str = "") -> HydroDatabase:\n'):
        "n_jobs only sets capytaine's joblib workers: the coefficients are the same numbers",
    ("asv_gym/envs/core.py",
     "-        self.ref_len = int(math.ceil(max(u_ref, HOVER_SPEED_M_S) * self.horizon_s / DS_M)) + 2\n"
     "+        self.ref_len = int(math.ceil(max(u_ref, HOVER_SPEED_M_S) * self.horizon_s / DS_M)) - 2\n"):
        "the table already runs 10 s past the episode and the preview; 4 samples (1 m) fewer are never "
        "reached, and the trajectories draw the same numbers (checked: same table prefix, same generator state)",
    ("asv_gym/physics/hull/geometry.py",
     "-        f = np.where(x >= xm, 1.0 - xi_f**self.bow_planform_exponent, "
     "1.0 - xi_a**self.stern_planform_exponent)\n"
     "+        f = np.where(x > xm, 1.0 - xi_f**self.bow_planform_exponent, "
     "1.0 - xi_a**self.stern_planform_exponent)\n"):
        "at x = x_max_beam both branches give 1 (xi_f = xi_a = 0 there)",
    ("asv_gym/physics/simulator.py",
     "-        if not (control_dt > 0 and n_sub >= 1 and abs(n_sub * physics_dt - control_dt) < 1e-9):\n"
     "+        if not (control_dt >= 0 and n_sub >= 1 and abs(n_sub * physics_dt - control_dt) < 1e-9):\n"):
        "control_dt = 0 gives n_sub = 0, which the next condition rejects",
    ("baselines/common.py",
     "-                st[np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (n,))] = 0.0\n"
     "+                st[np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-2), (n,))] = 0.0\n"):
        "numpy 2 reads any negative size in reshape as 'inferred', as -1",
    ("eval/metrics.py", "-    def pooled(*xs: np.ndarray, axis: int = -1) -> np.ndarray:\n"
                        "+    def pooled(*xs: np.ndarray, axis: int = -2) -> np.ndarray:\n"):
        "scipy.stats.bootstrap always passes axis=-1 to a vectorised statistic: the default is never used",
    ("asv_gym/physics/hull/geometry.py",
     "-        faces = np.column_stack([faces[:, 0], faces[:, 3], faces[:, 2], faces[:, 1]])\n"
     "+        faces = np.column_stack([faces[:, 0], faces[:, 3], faces[:, 3], faces[:, 1]])\n"):
        "the wetted mesh's defensive re-orientation never runs: its ring order (starboard, keel, port; "
        "stations aft to fore) already gives outward normals at every resolution used (tested)",
    ("baselines/lyapunov.py", "-        v = 0.5 * ((k * zeta**2).sum(-1) + (J * omega**2).sum(-1))\n"
                              "+        v = 0.5 * ((k * zeta**2).sum(+1) + (J * omega**2).sum(-1))\n"):
        "zeta is (N, 3): axis 1 is axis -1",
    ("baselines/mpc.py", "-    RHO = 0.1  # OSQP's initial ADMM step size (its default)\n"
                         "+    RHO = 1.1  # OSQP's initial ADMM step size (its default)\n"):
        "OSQP's initial ADMM step changes the iterations, not the solution (within eps = 1e-6)",
    ("asv_gym/physics/sea/current.py", "-    d = env[ENV_CUR_DIR] + env[ENV_CUR_DA]\n"
                                       "+    d = env[ENV_CUR_DIR] - env[ENV_CUR_DA]\n"):
        "equivalent in distribution: the direction wander is a zero-mean Gauss-Markov process, symmetric "
        "about 0, so its sign flipped gives the same statistics of currents (only a golden-value test would see it)",
    ("asv_gym/physics/sea/loads.py",
     "-        sn, cs = fast_sincos(w[k] * t - kk[k] * (x * cm[k] + y * sm[k]) + eps[k])\n"
     "+        sn, cs = fast_sincos(w[k] * t - kk[k] * (x * cm[k] + y * sm[k]) - eps[k])\n"):
        "equivalent in distribution: the phases are uniform on [0, 2 pi), and so are their negatives",
    # from the validation sample (seed 1)
    ('baselines/mpc.py',
     '-        args = (x, a, f, np.full(1, 0.5), np.zeros((1, 2)) + [0.0, 1.0], np.zeros((1, 2)), np.ones(1), np.zeros((1, 3)),\n'  # noqa: E501
     '+        args = (x, a, f, np.full(1, 0.5), np.zeros((1, 2)) + [0.0, 1.0], np.zeros((1, 3)), np.ones(1), np.zeros((1, 3)),\n'):  # noqa: E501
        "the compile warm-up's inputs: its output is discarded and the arrays keep their dtype and rank, so numba compiles the same signature",  # noqa: E501
    ('baselines/mpc.py',
     '-        a, f = np.zeros((1, H + 1)), np.full((1, H), 0.5)\n'
     '+        a, f = np.zeros((1, H + 1)), np.full((2, H), 0.5)\n'):
        "the compile warm-up's inputs: its output is discarded and the arrays keep their dtype and rank, so numba compiles the same signature",  # noqa: E501
    ('baselines/mpc.py',
     '-        x[0, 2] = 1.0\n'
     '+        x[0, 2] = 2.0\n'):
        "the compile warm-up's inputs: its output is discarded",
    ('asv_gym/physics/simulator.py',
     '-    coef = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)\n'
     '+    coef = (0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)\n'):
        "the filter coefficients' initial value: overwritten before their only use (the filter model)",
    ('asv_gym/physics/sea/loads.py',
     '-@njit(cache=True, error_model="numpy")\n'
     '+@njit(cache=False, error_model="numpy")\n'):
        "numba's on-disk cache changes the compile time only",
    ('asv_gym/physics/dynamics.py',
     '-@njit(cache=True, inline="always", error_model="numpy")\n'
     '+@njit(cache=False, inline="always", error_model="numpy")\n'):
        "numba's on-disk cache changes the compile time only",
    ('asv_gym/physics/sea/filter.py',
     '-                          bounds=(0.01, 1.0), method="bounded", options={"xatol": 1e-6})\n'
     '+                          bounds=(0.01, 2.0), method="bounded", options={"xatol": 1e-6})\n'):
        "the damping-ratio fit's upper bound: the optimum is interior (0.10-0.26), so bounded Brent finds it within xatol either way (the fitted values are pinned to 5e-4)",  # noqa: E501
    ('baselines/los_pid.py',
     '-        grow = (np.abs(n) >= n_avail) & (np.sign(n) == -np.sign(psi_tilde))\n'
     '+        grow = (np.abs(n) > n_avail) & (np.sign(n) == -np.sign(psi_tilde))\n'):
        '|N| == N_avail exactly (a float equality) is the only case where >= and > differ',
    ('asv_gym/physics/sea/states.py',
     '-@dataclass(frozen=True, eq=False)\n'
     '+@dataclass(frozen=True, eq=True)\n'):
        'a generated __eq__/__hash__ on SeaRealisation: nothing compares or hashes realisations',
    ('asv_gym/physics/simulator.py',
     '-        f.__qualname__ = f"{py_func.__qualname__}_{\'parallel\' if parallel else \'serial\'}"\n'
     '+        f.__qualname__ = f"XX{py_func.__qualname__}_{\'parallel\' if parallel else \'serial\'}XX"\n'):
        "the compiled kernel's __qualname__ only names numba's cache files",
    ('asv_gym/physics/sea/spectra.py',
     '-    return mean_rad + np.interp(u, f, x)\n'
     '+    return mean_rad - np.interp(u, f, x)\n'):
        'equivalent in distribution: the cos-2s spreading is symmetric about the mean direction',
    ("baselines/mpc_model.py", '-@njit(cache=True, error_model="numpy")\n'
                               '+@njit(cache=False, error_model="numpy")\n'):
        "numba's on-disk cache changes the compile time only",
}

# surviving mutants that are not equivalent but left alone on purpose (they still count as survivors)
EXPLAINED: dict[tuple[str, str], str] = {
    ('asv_gym/physics/hull/__main__.py',
     '-              f"B diag {np.diag(db.radiation_damping[k])}")\n'
     '+              f"XXB diag {np.diag(db.radiation_damping[k])}XX")\n'):
        "the summary command's console text",
    ('asv_gym/physics/hull/__main__.py',
     '-    for w in (1.0, 3.0, 6.0, 10.0):\n'
     '+    for w in (1.0, 3.0, 7.0, 10.0):\n'):
        'the frequencies the summary command prints',
    ('baselines/common.py',
     '-        self.params = p\n'
     '+        self.params = None\n'):
        'HullModel.params, a public attribute nothing in the project reads',
    ('asv_gym/physics/hull/build.py',
     '-    heading = default_heading_grid() if heading_rad is None else np.asarray(heading_rad, dtype=float)\n'
     '+    heading = None\n'):
        'the default heading grid of build_database: only a full 295 s capytaine build runs that line (the grid itself is tested)',  # noqa: E501
    ('asv_gym/physics/sea/states.py',
     '-        return {"name": self.name, "code": self.code, "spectrum": self.spectrum, "hs_m": self.hs_m,\n'
     '+        return {"name": self.name, "code": self.code, "spectrum": self.spectrum, "XXhs_mXX": self.hs_m,\n'):
        "SeaRealisation.info()'s keys: checked by the env tests (info['sea']), which the runner does not map to states.py",  # noqa: E501
    ("baselines/paper.py", "-    fig, ax = plt.subplots(figsize=(7, 4))\n"
                           "+    fig, ax = plt.subplots(figsize=(7, 5))\n"):
        "the figure's size in inches: the tests check that the PNGs are written, not their layout",
    ("asv_gym/physics/simulator.py", "-        x[4] += max(-0.5, min(0.5, dtheta))\n"
                                     "+        x[4] += max(-1.5, min(0.5, dtheta))\n"):
        "a safety clamp of the pitch that starts a hull on the wave: never reached (4096 resets in code 6: "
        "|pitch| <= 0.31 rad)",
    ("baselines/mpc_model.py", "-    eps = 1e-6\n+    eps = 2e-06\n"):
        "the finite-difference step of the QP's Jacobians: doubling it changes them by O(eps), below what "
        "the closed-loop tests resolve",
}


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k / n (95 % by default)."""
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return c - h, c + h


def sample_report(seed: int) -> int:
    out = sample_path(seed)
    if not out.exists():
        raise SystemExit(f"no sample results at {out}; run --sample N --seed {seed} first")
    recs = [json.loads(l) for l in out.read_text().splitlines()]
    plan = json.loads((RESULTS / f"sample-seed{seed}-plan.json").read_text())
    rank = {key: i for i, key in enumerate(plan["sample"])}
    done = {mutant_key(r) for r in recs}
    prefix = next((i for i, key in enumerate(plan["sample"]) if key not in done), len(plan["sample"]))
    # the estimate uses the longest completed prefix of the random order (a random sample itself)
    recs = sorted((r for r in recs if rank[mutant_key(r)] < prefix), key=lambda r: rank[mutant_key(r)])
    k = sum(r["status"] != "survived" for r in recs)
    lo, hi = wilson(k, len(recs))
    print(f"\nsample seed {seed}: {len(done)} of {len(plan['sample'])} drawn mutants run; the first {prefix} "
          f"in the random order are complete and give the estimate. Of {plan['population']} mutants:")
    print(f"{k} of {len(recs)} killed in the run ({100 * k / max(len(recs), 1):.1f} %, "
          f"Wilson 95 % [{100 * lo:.1f}, {100 * hi:.1f}] %)")
    rp = recheck_path(seed)
    later = {mutant_key(json.loads(l)): json.loads(l) for l in rp.read_text().splitlines()} if rp.exists() else {}
    for r in recs:  # the final status: killed by a later test, equivalent, or still surviving
        if r["status"] == "survived" and later.get(mutant_key(r), {}).get("status", "survived") != "survived":
            r["status"] = "killed later"
        elif r["status"] == "survived" and equivalent_reason(r):
            r["status"] = "equivalent"
    k2 = sum(r["status"] not in ("survived", "equivalent") for r in recs)
    n2 = len(recs) - sum(r["status"] == "equivalent" for r in recs)
    lo2, hi2 = wilson(k2, n2)
    print(f"with the current tests: {k2} of {n2} non-equivalent mutants killed ({100 * k2 / max(n2, 1):.1f} %, "
          f"Wilson 95 % [{100 * lo2:.1f}, {100 * hi2:.1f}] %); "
          f"{sum(r['status'] == 'killed later' for r in recs)} killed by later tests, "
          f"{len(recs) - n2} equivalent")
    by: dict[str, list[int]] = {}  # module: [killed in the run, killed now, equivalent, sampled]
    for r in recs:
        top = next(s for s in SCOPE if r["file"] == s or r["file"].startswith(s + "/"))
        c = by.setdefault(top, [0, 0, 0, 0])
        c[0] += r["status"] in ("killed", "timeout")
        c[1] += r["status"] not in ("survived", "equivalent")
        c[2] += r["status"] == "equivalent"
        c[3] += 1
    for top, (k0, k1, eq, nn) in by.items():
        print(f"  {top}: {nn} sampled, {k0} killed in the run, {k1} killed now, {eq} equivalent")
    print(f"  timeouts (counted as killed): {sum(r['status'] == 'timeout' for r in recs)}")
    for r in recs:
        if r["status"] == "equivalent":
            print(f"EQUIVALENT {mutant_key(r)}: {equivalent_reason(r)}\n{r['diff']}", end="")
    for r in recs:
        if r["status"] == "survived":
            why = EXPLAINED.get((r["file"], r["diff"]))
            print(f"SURVIVED {mutant_key(r)}" + (f" (explained: {why})" if why else "") + f"\n{r['diff']}", end="")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.mutation", description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", help=f"modules to mutate (prefixes of {sorted(TESTS)})")
    ap.add_argument("--results", action="store_true", help="print mutmut's results (survivors) and exit")
    ap.add_argument("--named", action="store_true", help="check that the tests kill the eight named mutations")
    ap.add_argument("--sample", type=int, metavar="N", help="run a seeded random sample of N mutants of SCOPE")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers for --sample (default 1)")
    ap.add_argument("--recheck", action="store_true", help="run --seed's surviving mutants against the current tests")
    ap.add_argument("--sample-report", action="store_true", help="print the score and survivors of --seed's sample")
    ap.add_argument("--run-tests", nargs="+", metavar="TEST", help=argparse.SUPPRESS)  # the per-mutant runner
    a = ap.parse_args(argv)
    os.chdir(ROOT)
    if a.run_tests:
        return run_tests(a.run_tests)
    if a.results:
        return subprocess.call(["mutmut", "results"], cwd=ROOT)
    if a.named:
        return run_named()
    if a.sample is not None:
        if a.sample < 1 or a.workers < 1:
            ap.error(f"--sample and --workers must be >= 1, got {a.sample} and {a.workers}")
        return run_sample(a.sample, a.seed, a.workers)
    if a.recheck:
        return recheck(a.seed, a.workers)
    if a.sample_report:
        return sample_report(a.seed)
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
