"""Callbacks: atomic checkpoints, validation evaluation with the tracking-error metric, episode logging."""

from __future__ import annotations

import json
import re
import sys
import time
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, sync_envs_normalization

from asv_gym.io import atomic_write, atomic_write_json

CKPT_RE = re.compile(r"^model_(\d+)_steps\.zip$")


# ---------------------------------------------------------------------- VecNormalize stats without pickle
def save_vecnormalize(vn: VecNormalize, path: str | Path) -> None:
    """Running statistics as a plain ``.npz`` (VecNormalize.save pickles the wrapper)."""
    arrays = {"obs_mean": vn.obs_rms.mean, "obs_var": vn.obs_rms.var, "obs_count": np.array(vn.obs_rms.count),
              "ret_mean": np.array(vn.ret_rms.mean), "ret_var": np.array(vn.ret_rms.var),
              "ret_count": np.array(vn.ret_rms.count), "returns": vn.returns,
              "clip_obs": np.array(vn.clip_obs), "clip_reward": np.array(vn.clip_reward),
              "epsilon": np.array(vn.epsilon), "gamma": np.array(vn.gamma),
              "norm_obs": np.array(vn.norm_obs), "norm_reward": np.array(vn.norm_reward)}

    def write(p: Path) -> None:
        with open(p, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(path, write)


def load_vecnormalize_stats(vn: VecNormalize, path: str | Path) -> None:
    with np.load(path, allow_pickle=False) as z:
        vn.obs_rms.mean = z["obs_mean"].copy()
        vn.obs_rms.var = z["obs_var"].copy()
        vn.obs_rms.count = float(z["obs_count"])
        vn.ret_rms.mean = z["ret_mean"].copy()
        vn.ret_rms.var = z["ret_var"].copy()
        vn.ret_rms.count = float(z["ret_count"])
        if z["returns"].shape == vn.returns.shape:
            vn.returns = z["returns"].copy()


def save_model(model: BaseAlgorithm, path: str | Path) -> None:
    def write(p: Path) -> None:
        with open(p, "wb") as f:
            model.save(f)

    atomic_write(path, write)


def save_replay_buffer(model: Any, path: str | Path) -> None:
    def write(p: Path) -> None:
        with open(p, "wb") as f:
            model.save_replay_buffer(f)

    atomic_write(path, write)


# ---------------------------------------------------------------------- checkpoints
def _inside(ckpt_dir: Path, name: Any) -> bool:
    """``name`` is a plain file name of ``ckpt_dir`` (no folder part, no ``..``, no link leaving it)."""
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
        return False
    target = (ckpt_dir / name).resolve()
    return target.parent == ckpt_dir.resolve()


def read_latest_pointer(ckpt_dir: str | Path) -> tuple[dict[str, Any] | None, str | None]:
    """``(info, problem)``: the checkpoint ``latest.json`` names, or why it cannot be used."""
    d = Path(ckpt_dir)
    p = d / "latest.json"
    if not p.exists():
        return None, f"{p} is missing"
    try:
        with open(p, "rb") as f:
            info = json.loads(f.read(1 << 16).decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as e:
        return None, f"{p} is unreadable (truncated or corrupt: {e})"
    if not isinstance(info, dict) or "model" not in info:
        return None, f"{p} names no model"
    for key in ("model", "vecnormalize", "replay_buffer"):
        if key in info and not _inside(d, info[key]):
            return None, f"{p} names {str(info[key])[:200]!r} for {key}, which is outside {d}: refused"
    if not (d / info["model"]).is_file():
        return None, f"{p} names {info['model']}, which does not exist"
    if not isinstance(info.get("num_timesteps"), int):
        m = CKPT_RE.match(info["model"])
        info["num_timesteps"] = int(m.group(1)) if m else -1
    return info, None


def scan_checkpoints(ckpt_dir: str | Path) -> list[dict[str, Any]]:
    """Every ``model_<N>_steps.zip`` of ``ckpt_dir`` as a checkpoint record, newest first."""
    d = Path(ckpt_dir)
    if not d.is_dir():
        return []
    out = []
    for p in d.iterdir():
        m = CKPT_RE.match(p.name)
        if m and p.is_file() and _inside(d, p.name):
            n = int(m.group(1))
            info: dict[str, Any] = {"num_timesteps": n, "model": p.name}
            for key, name in (("vecnormalize", f"vecnormalize_{n}_steps.npz"),
                              ("replay_buffer", f"replay_buffer_{n}_steps.pkl")):
                if (d / name).is_file():
                    info[key] = name
            out.append(info)
    return sorted(out, key=lambda i: -i["num_timesteps"])


def checkpoint_candidates(ckpt_dir: str | Path, log: Callable[[str], None] = print) -> Iterator[dict[str, Any]]:
    """Checkpoints to resume from, best first: the one ``latest.json`` names, then the others, newest first.

    A missing, truncated or out-of-folder ``latest.json`` is reported through ``log`` and the
    folder is scanned instead, so an older complete checkpoint is never ignored (and overwritten).
    """
    info, problem = read_latest_pointer(ckpt_dir)
    if problem is not None and ((Path(ckpt_dir) / "latest.json").exists() or scan_checkpoints(ckpt_dir)):
        log(f"warning: {problem}; scanning {ckpt_dir} for checkpoints")
    seen = set()
    if info is not None:
        seen.add(info["model"])
        yield info
    for c in scan_checkpoints(ckpt_dir):
        if c["model"] not in seen:
            yield c


def latest_checkpoint(ckpt_dir: str | Path) -> dict[str, Any] | None:
    """The newest checkpoint whose files exist (``latest.json`` first; ``None`` if there is none)."""
    return next(checkpoint_candidates(ckpt_dir, log=lambda m: None), None)


class AtomicCheckpointCallback(BaseCallback):
    """Save model (+ VecNormalize stats, + SAC replay buffer) every ``save_freq`` timesteps.

    Saves happen at the start of a rollout, i.e. after the previous rollout *and* its gradient
    update, so a checkpoint is a consistent state for both PPO and SAC and a resumed run hits the
    same final step count as an uninterrupted one. Counting ``num_timesteps`` (not calls) makes the
    frequency independent of ``n_envs`` and survives resumes.
    """

    def __init__(self, save_freq: int, ckpt_dir: str | Path, save_replay_buffer: bool = False, keep: int = 0,
                 verbose: int = 0, save_interval_s: float = 0.0, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(verbose)
        self.save_freq = int(save_freq)
        self.save_interval_s = float(save_interval_s)
        self.clock = clock
        self.ckpt_dir = Path(ckpt_dir)
        self.save_rb = save_replay_buffer
        self.keep = keep
        self._last_saved_bucket: int | None = None
        self._last_save_time = clock()

    def _init_callback(self) -> None:
        self.ckpt_dir.mkdir(parents=True, exist_ok=True)
        self._last_saved_bucket = self.model.num_timesteps // self.save_freq if self.save_freq > 0 else None
        self._last_save_time = self.clock()

    def _on_rollout_start(self) -> None:
        # by steps (save_freq) and by wall time (save_interval_s): a crash loses at most the shorter of both
        due_steps = self.save_freq > 0 and self.model.num_timesteps // self.save_freq != self._last_saved_bucket
        due_time = (self.save_interval_s > 0 and self.model.num_timesteps > 0
                    and self.clock() - self._last_save_time >= self.save_interval_s)
        if due_steps or due_time:
            self.save()

    def _on_step(self) -> bool:
        return True

    def save(self) -> dict[str, Any]:
        n = int(self.model.num_timesteps)
        files: dict[str, Any] = {"num_timesteps": n, "model": f"model_{n}_steps.zip"}
        save_model(self.model, self.ckpt_dir / files["model"])
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            files["vecnormalize"] = f"vecnormalize_{n}_steps.npz"
            save_vecnormalize(vn, self.ckpt_dir / files["vecnormalize"])
        if self.save_rb and hasattr(self.model, "replay_buffer"):
            files["replay_buffer"] = f"replay_buffer_{n}_steps.pkl"
            save_replay_buffer(self.model, self.ckpt_dir / files["replay_buffer"])
        atomic_write_json(self.ckpt_dir / "latest.json", files)
        if self.save_freq > 0:
            self._last_saved_bucket = n // self.save_freq
        self._last_save_time = self.clock()
        self._prune(n)
        if self.verbose:
            print(f"checkpoint at {n} steps -> {self.ckpt_dir}")
        return files

    def _prune(self, current: int) -> None:
        # replay buffers are large: keep only the latest one; model zips are kept unless keep > 0
        for p in self.ckpt_dir.glob("replay_buffer_*_steps.pkl"):
            if p.name != f"replay_buffer_{current}_steps.pkl":
                p.unlink(missing_ok=True)
        if self.keep > 0:
            steps = sorted(int(m.group(1)) for p in self.ckpt_dir.iterdir() if (m := CKPT_RE.match(p.name)))
            for s in steps[:-self.keep]:
                for name in (f"model_{s}_steps.zip", f"vecnormalize_{s}_steps.npz"):
                    (self.ckpt_dir / name).unlink(missing_ok=True)


# ---------------------------------------------------------------------- evaluation
class ValidationEvalCallback(EvalCallback):
    """``EvalCallback`` on the validation env, also measuring the per-episode RMS tracking error.

    Differences from SB3's: evaluations.npz and the best model are written atomically; the best
    model is saved *with* the VecNormalize statistics it was evaluated with; history and best
    score are reloaded on ``--resume`` so a resumed run extends the same learning curve.
    """

    def __init__(self, eval_env: VecEnv, eval_dir: str | Path, n_eval_episodes: int, eval_freq: int,
                 verbose: int = 0) -> None:
        """``eval_freq`` in *timesteps* (all envs together): validation runs when the global step count
        crosses a multiple of it, so a resumed run keeps the schedule of an uninterrupted one."""
        super().__init__(eval_env, n_eval_episodes=n_eval_episodes, eval_freq=eval_freq, log_path=None,
                         best_model_save_path=None, deterministic=True, verbose=verbose, warn=False)
        self._last_bucket = 0
        self.eval_dir = Path(eval_dir)
        self.evaluations_rms: list[list[float]] = []
        self._rms_buffer: list[float] = []
        npz = self.eval_dir / "evaluations.npz"
        if npz.exists():  # resume: keep the curve so far
            with np.load(npz, allow_pickle=False) as z:
                self.evaluations_timesteps = [int(t) for t in z["timesteps"]]
                self.evaluations_results = [[float(x) for x in r if np.isfinite(x)] for r in z["results"]]
                self.evaluations_length = [[int(x) for x in r if np.isfinite(x)] for r in z["ep_lengths"]]
                if "rms_tracking_error" in z:
                    self.evaluations_rms = [[float(x) for x in r if np.isfinite(x)]
                                            for r in z["rms_tracking_error"]]
        best = self.eval_dir / "best.json"
        if best.exists():
            self.best_mean_reward = float(json.loads(best.read_text())["mean_reward"])

    def _init_callback(self) -> None:
        self.eval_dir.mkdir(parents=True, exist_ok=True)
        now = int(self.model.num_timesteps)
        self._last_bucket = now // self.eval_freq if self.eval_freq > 0 else 0
        # evaluations after the resumed checkpoint belong to a lost future: they are redone at the same steps
        keep = [i for i, t in enumerate(self.evaluations_timesteps) if t <= now]
        if len(keep) < len(self.evaluations_timesteps):
            self.evaluations_timesteps = [self.evaluations_timesteps[i] for i in keep]
            self.evaluations_results = [self.evaluations_results[i] for i in keep]
            self.evaluations_length = [self.evaluations_length[i] for i in keep]
            self.evaluations_rms = [self.evaluations_rms[i] for i in keep if i < len(self.evaluations_rms)]
        last = self.evaluations_rms[-1] if self.evaluations_rms else []
        self.last_mean_rms = float(np.mean(last)) if last else float("nan")  # for progress lines of a resumed run

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        if locals_["done"]:
            rms = locals_["info"].get("rms_tracking_error")
            if rms is not None:
                self._rms_buffer.append(float(rms))

    def _on_step(self) -> bool:
        if self.eval_freq <= 0:
            return True
        bucket = int(self.num_timesteps) // self.eval_freq
        if bucket == self._last_bucket:
            return True
        self._last_bucket = bucket
        if self.model.get_vec_normalize_env() is not None:
            sync_envs_normalization(self.training_env, self.eval_env)
        self._rms_buffer = []
        rewards, lengths = evaluate_policy(self.model, self.eval_env, n_eval_episodes=self.n_eval_episodes,
                                           deterministic=True, return_episode_rewards=True, warn=False,
                                           callback=self._log_success_callback)
        assert isinstance(rewards, list) and isinstance(lengths, list)
        self.evaluations_timesteps.append(int(self.num_timesteps))
        self.evaluations_results.append([float(r) for r in rewards])
        self.evaluations_length.append([int(n) for n in lengths])
        self.evaluations_rms.append(list(self._rms_buffer))
        self._write_npz()
        mean_reward = float(np.mean(rewards))
        mean_rms = float(np.mean(self._rms_buffer)) if self._rms_buffer else float("nan")
        self.last_mean_reward = mean_reward
        self.last_mean_rms = mean_rms
        if self.verbose:
            print(f"eval at {self.num_timesteps}: reward {mean_reward:.1f} +/- {np.std(rewards):.1f}, "
                  f"RMS tracking error {mean_rms:.2f} m, length {np.mean(lengths):.0f}")
        self.logger.record("eval/mean_reward", mean_reward)
        self.logger.record("eval/mean_ep_length", float(np.mean(lengths)))
        self.logger.record("eval/rms_tracking_error", mean_rms)
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(self.num_timesteps)
        if mean_reward > self.best_mean_reward:
            self.best_mean_reward = mean_reward
            save_model(self.model, self.eval_dir / "best_model.zip")
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                save_vecnormalize(vn, self.eval_dir / "best_vecnormalize.npz")
            atomic_write_json(self.eval_dir / "best.json", {"num_timesteps": int(self.num_timesteps),
                                                            "mean_reward": mean_reward,
                                                            "rms_tracking_error": mean_rms})
        return True

    def _write_npz(self) -> None:
        # ragged lists (episode counts can differ after a config change) are padded with NaN
        def arr(rows: list[list[float]]) -> np.ndarray:
            width = max((len(r) for r in rows), default=0)
            out = np.full((len(rows), width), np.nan)
            for i, r in enumerate(rows):
                out[i, :len(r)] = r
            return out

        data = {"timesteps": np.array(self.evaluations_timesteps, dtype=np.int64),
                "results": arr(self.evaluations_results), "ep_lengths": arr(self.evaluations_length),
                "rms_tracking_error": arr(self.evaluations_rms)}

        def write(p: Path) -> None:
            with open(p, "wb") as f:
                np.savez(f, **data)

        atomic_write(self.eval_dir / "evaluations.npz", write)


class EpisodeMetricsCallback(BaseCallback):
    """Log the mean RMS tracking error of recent training episodes (``rollout/ep_rms_tracking_error``)."""

    def __init__(self, window: int = 100) -> None:
        super().__init__()
        self.buf: deque[float] = deque(maxlen=window)

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            rms = info.get("rms_tracking_error")
            if rms is not None:
                self.buf.append(rms)
        return True

    def _on_rollout_end(self) -> None:
        if self.buf:
            self.logger.record("rollout/ep_rms_tracking_error", float(np.mean(self.buf)))


class ProgressLogCallback(BaseCallback):
    """A progress line every ``interval_s`` of wall time (for logs: stdout that is not a terminal).

    Shows the *global* step count against the global target (rounded up to whole rollouts,
    since SB3 only stops between rollouts), the speed since the last line and the latest
    validation RMS tracking error.
    """

    def __init__(self, target: int, final: int, rollout: int | None, interval_s: float,
                 eval_cb: ValidationEvalCallback | None = None, stream: Any = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__()
        self.target, self.final, self.rollout = target, final, rollout
        self.interval_s = float(interval_s)
        self.eval_cb = eval_cb
        self.stream = stream
        self.clock = clock
        self._t0 = self._t_last = clock()
        self._n_last = 0

    def _init_callback(self) -> None:
        self._t0 = self._t_last = self.clock()
        self._n_last = int(self.model.num_timesteps)
        note = (f" (n_timesteps {self.target:,} rounded up to whole rollouts of {self.rollout:,} steps)"
                if self.final != self.target and self.rollout else "")
        self._print(f"training from {self._n_last:,} to {self.final:,} steps{note}")

    def _print(self, msg: str) -> None:
        print(msg, file=self.stream or sys.stdout, flush=True)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        now = self.clock()
        if now - self._t_last >= self.interval_s:
            self.line(now)

    def _on_training_end(self) -> None:
        if int(self.model.num_timesteps) != self._n_last:
            self.line(self.clock())

    def line(self, now: float) -> None:
        n = int(self.model.num_timesteps)
        rate = (n - self._n_last) / max(now - self._t_last, 1e-9)
        rms = getattr(self.eval_cb, "last_mean_rms", None)
        rms_txt = f"{rms:.2f} m" if rms is not None and np.isfinite(rms) else "-"
        self._print(f"steps {n:,}/{self.final:,} ({100.0 * n / self.final:.0f} %), {rate:,.0f} steps/s, "
                    f"latest validation RMS tracking error {rms_txt}")
        self._t_last, self._n_last = now, n


class GlobalProgressBarCallback(BaseCallback):
    """SB3's progress bar on the global step count: ``initial`` = resumed steps, ``total`` = final steps."""

    def __init__(self, final: int) -> None:
        super().__init__()
        self.final = final
        self.pbar: Any = None

    def _on_training_start(self) -> None:
        import warnings

        from tqdm import TqdmExperimentalWarning
        from tqdm.rich import tqdm

        with warnings.catch_warnings():  # tqdm.rich is "experimental"; SB3's own bar uses it too
            warnings.simplefilter("ignore", TqdmExperimentalWarning)
            self.pbar = tqdm(total=self.final, initial=int(self.model.num_timesteps), unit="steps")

    def _on_step(self) -> bool:
        self.pbar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self.pbar.refresh()
        self.pbar.close()
