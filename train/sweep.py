"""``python -m train.sweep SWEEP.yaml`` / ``asv-sweep``: algos x seeds x tasks on Ray, then one aggregate report.

Examples::

    python -m train.sweep sweep.yaml --out sweeps/demo                 # local Ray runtime, all cores
    python -m train.sweep sweep.yaml --out sweeps/demo --resume        # after a crash / kill
    ray start --head --port=6379                                       # on the head node
    ray start --address=HEAD_IP:6379                                   # on every other node
    python -m train.sweep sweep.yaml --out /shared/sweeps/demo --address HEAD_IP:6379

Sweep YAML (parsed and expanded into trials by ``train.sweep_spec``)::

    name: ppo_vs_sac                 # optional
    algos: [ppo, sac]                # or a mapping: name -> {algo: ppo, config: FILE, params: {key: value}}
    seeds: [0, 1, 2]                 # or an int N: seeds 0 .. N-1
    tasks:                           # env kwargs per task; name optional (default: from the kwargs)
      - {name: line3, env_kwargs: {sea_state: 3, trajectory: line}}
      - {env_kwargs: {sea_state: [2, 3, 4], trajectory: circle}}
      - {task: realistic}            # a benchmark task (asv_gym.tasks): trains as python -m train --task,
      - {task: line, name: line_int, env_kwargs: {observation_memory: integral}}  # evaluated on its protocol
    timesteps: 200000                # n_timesteps of every trial, or a mapping algo name -> int
    params: {n_envs: 8}              # config overrides for every trial (dotted keys for nested ones)
    cpus_per_trial: 1
    eval: {episodes: 20, seed_offset: 0}   # held-out test episodes per (sea state, trajectory) of a task

A trial is one (algo, task, seed): the trainer (``train.trainer.train``) into
``OUT/trials/<id>/`` (the usual run folder), then the held-out evaluation (``eval.evaluate``
on ``asv_gym.seeds.test_seeds``) of its best validation model, then ``result.json``, which is
written last and marks the trial finished. A ``{task: NAME}`` trial is evaluated on the task's protocol
(every sea state and trajectory, its env kwargs and reset options, ``eval.evaluate(..., task=)``) and
records the task's headline metric per episode (``heldout.headline``), which the report aggregates.
When every trial has ended, ``OUT/report/`` gets ``summary.json``, ``report.md`` and ``report.html``
(``train.sweep_report``).

Why plain Ray tasks and not Ray Tune trials: a trial here is a long, self-checkpointing
process (the trainer already writes atomic checkpoints and resumes from them, and writes its
results as files), so what is needed from Ray is placement of one function call per trial on
a node with free CPUs, and retry when a node dies. ``@ray.remote(num_cpus=k)`` tasks give
exactly that. Tune would add a second checkpoint/experiment-state format beside the
trainer's (``Tuner.restore`` resumes Tune's state, not our run folders) and a reporting
channel we do not need. The design is object-store-free: a task gets a small dict (the
trial's config) and returns a small dict; everything else is a file in the sweep folder, so
the sweep folder is the single source of truth and ``--resume`` is a scan of it (finished:
``result.json`` present, skipped; started: ``config.yaml`` present, trainer resumed from its
latest checkpoint; otherwise started fresh). On a cluster ``--out`` must be a folder every
node sees at the same path (NFS or similar), and every node needs this project installed
(``pip install "asv-gym[sweep]"``, same version).

Bad input (unknown algo, bad config key, more CPUs than exist, unreachable ``--address``):
exit status 2, a message naming the bad value, nothing written.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import socket
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from .config_yaml import ConfigError, load_yaml
from .sweep_spec import SweepError, build_trials, listify, load_sweep

CONNECT_TIMEOUT_S = 3.0


# ---------------------------------------------------------------------- one trial (runs in a Ray worker)
def _roundtrip(cfg: dict[str, Any]) -> Any:
    return yaml.safe_load(yaml.safe_dump(cfg, sort_keys=True))


def trial_state(folder: Path) -> str:
    """``finished`` (result.json), ``started`` (a run folder) or ``new``."""
    if (folder / "result.json").exists():
        return "finished"
    if (folder / "config.yaml").exists():
        return "started"
    return "new"


def _trained(folder: Path, n_timesteps: int) -> bool:
    p = folder / "run_state.json"
    if not p.exists():
        return False
    st = json.loads(p.read_text())
    return st.get("status") == "finished" and int(st.get("num_timesteps", -1)) >= n_timesteps


def heldout_evaluation(folder: Path, cfg: dict[str, Any], episodes: int, seed_offset: int,
                       task: str | None = None) -> dict[str, Any]:
    """Export the run's best validation model and evaluate it on the held-out test seeds of its task."""
    from eval.policies import exported_spec

    from .export import export_run

    export_dir = export_run(folder, folder / "export_best", "best")
    return evaluate_heldout(exported_spec(export_dir, "agent"), cfg, episodes, seed_offset, task)


def evaluate_heldout(spec: Any, cfg: dict[str, Any], episodes: int, seed_offset: int,
                     task: str | None = None) -> dict[str, Any]:
    """``spec`` (an ``eval.policies.PolicySpec``) on the held-out test seeds: with ``task`` (a benchmark
    task name) on that task's protocol (every sea state and trajectory, its env kwargs, reset options,
    episode length, steady-state window and headline error); else on the sea states, trajectories and
    episode length of ``cfg``'s env kwargs."""
    from eval.evaluate import evaluate

    bench = None
    if task is not None:
        from asv_gym.tasks import get_task

        bench = get_task(task)
        seas, trajs, episode_s = list(bench.sea_states), list(bench.trajectories), bench.episode_s
    else:
        env = cfg["env_kwargs"]
        seas = listify(env.get("sea_state", 3))
        trajs = listify(env.get("trajectory", "line"))
        episode_s = float(env.get("episode_s", 120.0))
    version = cfg.get("env_version", 1)
    ev = evaluate([spec], seas, trajs, episodes, seed_offset, episode_s, progress=False, task=bench,
                  env_version=version)
    headline = ev.config["headline_metric"]
    rms: list[float] = []
    scores: list[float | None] = []
    combos = []
    for r in ev.records:  # fixed order: trajectories, then sea states (evaluate's loop order)
        rms += r["per_episode"]["rms_error_m"]
        scores += r["per_episode"][headline]
        combos.append({"sea_state": r["sea_state"], "trajectory": r["trajectory"], "rms_error_m": r["rms_error_m"],
                       "iqm_rms_error_m": r["iqm_rms_error_m"], headline: r[headline],
                       "terminated": r["terminated"]})
    out = {"sea_states": seas, "trajectories": trajs, "episodes": episodes, "seed_offset": seed_offset,
           "episode_s": episode_s, "seeds": ev.config["seeds"], "rms_error_m": rms, "per_combination": combos,
           "notes": ev.notes, "env_kwargs": ev.config["policies"][0]["env_kwargs"], "env_version": version}
    if bench is not None:  # the task's headline (steady-state RMS of its headline error) is what the report uses
        out.update({"task": ev.config["task"], "headline_metric": headline, "headline": scores})
    return json.loads(json.dumps(out, default=str))  # plain JSON (tuples as lists) for result.json


def validation_curve(folder: Path) -> dict[str, list[float]]:
    import numpy as np

    npz = folder / "eval" / "evaluations.npz"
    if not npz.exists():
        return {"timesteps": [], "rms_error_m": [], "mean_reward": []}
    with np.load(npz, allow_pickle=False) as z:
        t = z["timesteps"].tolist()
        rms = np.nanmean(z["rms_tracking_error"], axis=1) if "rms_tracking_error" in z else np.full(len(t), np.nan)
        rew = np.nanmean(z["results"], axis=1)
    return {"timesteps": [int(x) for x in t], "rms_error_m": [float(x) for x in rms],
            "mean_reward": [float(x) for x in rew]}


def run_trial(trial: dict[str, Any], sweep_dir: str, submitted_at: float | None = None) -> dict[str, Any]:
    """Train (or resume) one trial, evaluate it on held-out seeds, write ``result.json`` (last)."""
    started = time.time()
    from asv_gym.io import atomic_write_json

    from .trainer import train

    folder = Path(sweep_dir) / "trials" / trial["id"]
    if (folder / "result.json").exists():
        return json.loads((folder / "result.json").read_text())
    cfg = trial["config"]
    t0 = time.perf_counter()
    resumed = (folder / "config.yaml").exists()
    if not _trained(folder, cfg["n_timesteps"]):
        train(cfg, folder, progress=False, resume=resumed,
              argv=["--config", "<sweep trial>", "--out", str(folder)] + (["--resume"] if resumed else []),
              args={"sweep": str(sweep_dir), "trial": trial["id"]})
    train_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    heldout = heldout_evaluation(folder, cfg, trial["eval"]["episodes"], trial["eval"]["seed_offset"],
                                 trial.get("benchmark"))
    eval_s = time.perf_counter() - t1
    state = json.loads((folder / "run_state.json").read_text())
    result = {"id": trial["id"], "agent": trial["agent"], "algo": trial["algo"], "task": trial["task"],
              "benchmark": trial.get("benchmark"), "seed": trial["seed"], "n_timesteps": cfg["n_timesteps"],
              "num_timesteps": state.get("num_timesteps"),
              "generation": state.get("generation"), "resumed": resumed, "host": socket.gethostname(),
              "pid": os.getpid(), "submitted_at": submitted_at, "started_at": started,
              "train_s": train_s, "eval_s": eval_s, "finished_at": time.time(),
              "env_kwargs": cfg["env_kwargs"], "validation": validation_curve(folder), "heldout": heldout}
    atomic_write_json(folder / "result.json", result)
    return result


# ---------------------------------------------------------------------- Ray
def check_address(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """TCP reachability of ``HOST:PORT`` or ``ray://HOST:PORT`` within ``timeout_s`` (ray.init would retry ~minutes)."""
    if address == "auto":
        return
    m = re.match(r"^(?:ray://)?(\[[^\]]+\]|[^:/\s]+):(\d{1,5})$", address)
    if not m:
        raise SweepError(f"--address {address!r} must be 'auto', HOST:PORT (e.g. 10.0.0.1:6379) or ray://HOST:PORT")
    host, port = m.group(1).strip("[]"), int(m.group(2))
    hint = "start the cluster with 'ray start --head --port=6379' on the head node"
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as e:
        raise SweepError(f"--address {address}: cannot reach {host}:{port} within {timeout_s:g} s ({e}); "
                         f"{hint}") from None
    if address.startswith("ray://"):
        return
    # a port that accepts TCP is not yet a Ray GCS (ray.init would then retry for minutes): probe in a
    # child process that can be killed after timeout_s
    import subprocess

    probe = f"import ray; ray.init(address={address!r}, logging_level='ERROR'); ray.shutdown()"
    try:
        r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=timeout_s + 10)
    except subprocess.TimeoutExpired:
        raise SweepError(f"--address {address}: {host}:{port} accepts connections but no Ray cluster answered "
                         f"within {timeout_s + 10:g} s; {hint}") from None
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["?"])[-1]
        raise SweepError(f"--address {address}: not a Ray cluster ({last[:200]}); {hint}")


def _worker_env(cpus: int) -> dict[str, str]:
    # the workers must import this checkout's packages (the driver's), and keep BLAS/numba pools to their CPUs
    import train

    root = str(Path(train.__file__).resolve().parents[1])
    env = {"PYTHONPATH": os.pathsep.join([root] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else []))}
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = os.environ.get(var, str(cpus))
    return env


def start_ray(address: str | None, num_cpus: int | None, cpus_per_trial: int) -> dict[str, Any]:
    """``ray.init``: a local runtime (``num_cpus`` of this machine) or join ``address``; check the CPU request."""
    import ray

    if address is None:
        have = os.cpu_count() or 1
        n = have if num_cpus is None else num_cpus
        if n > have:
            raise SweepError(f"--num-cpus {n}: this machine has {have} CPUs")
        if cpus_per_trial > n:
            raise SweepError(f"cpus_per_trial = {cpus_per_trial} but the local Ray runtime has {n} CPUs "
                             f"(--num-cpus, at most {have} here)")
        # address="local": a new runtime even when a cluster started with 'ray start' runs on this machine.
        # worker_niceness 0: Ray runs workers at nice 15 by default, so on a shared machine a trial got a
        # quarter of the CPU a plain `python -m train` got (measured: 197 s against ~50 s)
        ray.init(address="local", num_cpus=n, include_dashboard=False, object_store_memory=100 * 2**20,
                 log_to_driver=True, logging_level="WARNING", runtime_env={"env_vars": _worker_env(cpus_per_trial)},
                 _system_config={"worker_niceness": 0})
    else:
        check_address(address)
        try:
            # thread pools only: a cluster's nodes import their own installed copy of the project
            env = {k: v for k, v in _worker_env(cpus_per_trial).items() if k != "PYTHONPATH"}
            ray.init(address=address, logging_level="WARNING", runtime_env={"env_vars": env})
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise SweepError(f"--address {address}: cannot join the Ray cluster: {e}") from None
        node_cpus = [float(nd.get("Resources", {}).get("CPU", 0)) for nd in ray.nodes() if nd.get("Alive")]
        if cpus_per_trial > max(node_cpus, default=0):
            ray.shutdown()
            raise SweepError(f"cpus_per_trial = {cpus_per_trial} but the largest node of {address} has "
                             f"{max(node_cpus, default=0):g} CPUs")
    return {k: float(v) for k, v in ray.cluster_resources().items() if k in ("CPU", "memory")}


# ---------------------------------------------------------------------- Ray's processes after a SIGKILL
RAY_SESSION_FILE = "ray_session.json"


def _session_dir() -> str | None:
    """The local Ray runtime's session folder (``/tmp/ray/session_...``), or None where unknown."""
    try:
        import ray

        return str(ray._private.worker.global_worker.node.get_session_dir_path())
    except Exception:  # a Ray without this private path: no cleanup record, nothing else changes
        return None


def record_ray_session(out: Path) -> None:
    """Note the driver's pid and its local Ray session in ``out``, so that the next start can end
    Ray's processes (dashboard and runtime-env agents ignore SIGTERM and outlive a killed driver)."""
    from asv_gym.io import atomic_write_json

    session = _session_dir()
    if session:
        atomic_write_json(out / RAY_SESSION_FILE, {"driver_pid": os.getpid(), "session_dir": session})


# Ray's session folder name: session_<YYYY-MM-DD>_<HH-MM-SS>_<microseconds>_<pid>
SESSION_NAME_RE = re.compile(r"^session_\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d_\d+_\d+$")


def processes_of_session(session_dir: str) -> list[int]:
    """Pids (Linux ``/proc``) of this user's Ray processes whose command line names the session
    folder ``session_dir`` as a path component (``--session-dir=...``, ``--log-dir=.../logs``):
    a well-formed session name only, a process that is Ray's (``ray`` in its command line), of
    this uid; an editor showing the session's logs is not one of them."""
    name = os.path.basename(session_dir.rstrip("/"))
    if not SESSION_NAME_RE.match(name):
        return []
    component = re.compile(rb"(^|[/=])" + re.escape(name.encode()) + rb"(/|$)")
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            args = (entry / "cmdline").read_bytes().split(b"\0")
            uid = entry.stat().st_uid
        except OSError:
            continue
        if (uid == os.getuid() and int(entry.name) != os.getpid() and any(b"ray" in a for a in args)
                and any(component.search(a) for a in args)):
            found.append(int(entry.name))
    return sorted(found)


def cleanup_killed_session(out: Path) -> list[str]:
    """End what a killed sweep driver left of its local Ray runtime; returns what was done. A
    session whose driver still runs (another sweep in this folder) is left alone."""
    path = out / RAY_SESSION_FILE
    try:
        rec = json.loads(path.read_text())
        pid, session = int(rec["driver_pid"]), str(rec["session_dir"])
    except (OSError, ValueError, KeyError, TypeError):
        return []
    from asv_gym.io import pid_alive

    if pid_alive(pid):
        return []
    done = []
    for p in processes_of_session(session):
        try:
            os.kill(p, signal.SIGKILL)
            done.append(f"ended Ray process {p} of the killed sweep driver {pid} ({os.path.basename(session)})")
        except (ProcessLookupError, PermissionError):
            pass
    path.unlink(missing_ok=True)
    return done


def check_under(root: Path, path: Path) -> Path:
    """``path`` resolved, refused unless it lies inside ``root`` (a trial id cannot climb out)."""
    r, p = root.resolve(), path.resolve()
    if r != p and r not in p.parents:
        raise SweepError(f"output path {path} resolves to {p}, outside the sweep folder {r}")
    return p


# ---------------------------------------------------------------------- the sweep folder
def prepare_folder(out: Path, trials: list[dict[str, Any]], resume: bool) -> dict[str, str]:
    """Check ``out`` against ``--resume`` and the saved trial configs; returns id -> state. Writes nothing."""
    saved = out / "sweep.json"
    if not resume and out.exists() and (saved.exists() or (out / "trials").exists()):
        raise SweepError(f"{out} already holds a sweep; continue it with --resume or choose another --out")
    if not resume and out.exists() and not out.is_dir():
        raise SweepError(f"--out {out} exists and is not a folder")
    if resume and not saved.exists():
        raise SweepError(f"--resume: {out} holds no sweep (no sweep.json); start one without --resume")
    states: dict[str, str] = {}
    for t in trials:
        folder = out / "trials" / t["id"]
        check_under(out, folder)
        states[t["id"]] = trial_state(folder)
        if states[t["id"]] != "new" and (folder / "config.yaml").exists():
            try:
                old = load_yaml(folder / "config.yaml", f"trial {t['id']}'s config")
            except ConfigError as e:
                raise SweepError(str(e)) from None
            if _roundtrip(old) != _roundtrip(t["config"]):
                diff = sorted(k for k in set(old) | set(t["config"]) if old.get(k) != t["config"].get(k))
                raise SweepError(f"trial {t['id']} in {out} was started with another config (keys {diff} differ); "
                                 "resume with the sweep file it was started with, or use another --out")
    return states


def _ray_error_text(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


def run_sweep(spec: dict[str, Any], trials: list[dict[str, Any]], out: Path, states: dict[str, str],
              address: str | None, num_cpus: int | None, command: str) -> int:
    import ray

    from asv_gym.io import atomic_write_json, atomic_write_text

    t0 = time.perf_counter()
    resources = start_ray(address, num_cpus, spec["cpus_per_trial"])  # SweepError here: nothing written yet
    ray_start_s = time.perf_counter() - t0
    failed: dict[str, str] = {}
    try:
        out.mkdir(parents=True, exist_ok=True)
        if address is None:
            record_ray_session(out)
        atomic_write_json(out / "sweep.json", {"spec": spec, "trials": [t["id"] for t in trials]})
        prev = (out / "cmd.txt").read_text() if (out / "cmd.txt").exists() else ""
        atomic_write_text(out / "cmd.txt", prev + command + "\n")
        todo = [t for t in trials if states[t["id"]] != "finished"]
        for t in trials:
            if states[t["id"]] == "finished":
                print(f"[sweep] {t['id']}: finished earlier, skipped")
        remote = ray.remote(run_trial).options(num_cpus=spec["cpus_per_trial"], max_retries=2)
        print(f"[sweep] Ray: {resources} ({'local runtime' if address is None else address}), started in "
              f"{ray_start_s:.1f} s; {len(todo)} of {len(trials)} trials to run")
        pending = {remote.remote(t, str(out.resolve()), time.time()): t for t in todo}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            t = pending.pop(done[0])
            try:
                r = ray.get(done[0])
                (out / "trials" / t["id"] / "error.txt").unlink(missing_ok=True)
                print(f"[sweep] {t['id']}: {r['num_timesteps']} steps ({'resumed' if r['resumed'] else 'fresh'}), "
                      f"train {r['train_s']:.1f} s, held-out eval {r['eval_s']:.1f} s, held-out RMS "
                      f"{sum(r['heldout']['rms_error_m']) / len(r['heldout']['rms_error_m']):.3f} m")
            except Exception as e:  # a failed trial must not lose the others
                failed[t["id"]] = _ray_error_text(e)
                atomic_write_text(out / "trials" / t["id"] / "error.txt", failed[t["id"]] + "\n")
                print(f"[sweep] {t['id']}: FAILED ({failed[t['id']].splitlines()[0][:200]})", file=sys.stderr)
    finally:
        ray.shutdown()
        (out / RAY_SESSION_FILE).unlink(missing_ok=True)
    from .sweep_report import write_sweep_report

    paths = write_sweep_report(out, trial_ids=[t["id"] for t in trials], command=command,
                               timing={"ray_start_s": ray_start_s, "wall_s": time.perf_counter() - t0,
                                       "resources": resources})
    print(f"[sweep] report: {paths['markdown']}, {paths['html']}, {paths['summary']}")
    if failed:
        print(f"[sweep] {len(failed)} trial(s) failed: {', '.join(failed)} (see trials/<id>/error.txt; "
              "rerun with --resume)", file=sys.stderr)
        return 1
    return 0


# ---------------------------------------------------------------------- CLI
def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m train.sweep", description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__[__doc__.index("Examples::"):__doc__.index("A trial is one")].strip())
    p.add_argument("sweep", help="sweep YAML (algos, seeds, tasks, timesteps, params, cpus_per_trial, eval)")
    p.add_argument("--out", metavar="DIR", help="sweep folder (default sweeps/<name>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in --out: finished trials are skipped, started ones resume")
    p.add_argument("--address", metavar="ADDR",
                   help="join a running Ray cluster (HOST:6379, ray://HOST:10001 or 'auto'); default: start a "
                        "local Ray runtime on this machine")
    p.add_argument("--num-cpus", type=int, metavar="N",
                   help="CPUs of the local Ray runtime (default: all of this machine's)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    import shlex

    command = "python -m train.sweep " + shlex.join(list(sys.argv[1:] if argv is None else argv))
    if args.num_cpus is not None and args.num_cpus < 1:
        parser.error(f"--num-cpus must be >= 1, got {args.num_cpus}")
    if args.num_cpus is not None and args.address:
        parser.error("--num-cpus is for the local runtime; a cluster's CPUs are set by 'ray start --num-cpus'")
    try:
        import ray  # noqa: F401
    except ImportError:
        parser.error("Ray is not installed: pip install 'asv-gym[sweep]' (or pip install 'ray[tune]')")
    signal.signal(signal.SIGTERM, _interrupt)  # kill PID: shut Ray down on the way out, as Ctrl-C does
    try:
        spec = load_sweep(args.sweep)
        trials = build_trials(spec)
        out = Path(args.out) if args.out else check_under(Path("sweeps"), Path("sweeps") / spec["name"])
        for msg in cleanup_killed_session(out):
            print(f"[sweep] {msg}", file=sys.stderr)
        states = prepare_folder(out, trials, args.resume)
        return run_sweep(spec, trials, out, states, args.address, args.num_cpus, command)
    except SweepError as e:
        parser.error(str(e))
    return 2


if __name__ == "__main__":
    sys.exit(main())
