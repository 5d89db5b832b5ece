"""Callbacks: atomic checkpoints, validation evaluation with the tracking-error metric, episode logging."""

from __future__ import annotations

import json
import re
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, sync_envs_normalization

from .io import atomic_write, atomic_write_json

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
def latest_checkpoint(ckpt_dir: str | Path) -> dict[str, Any] | None:
    """The last *complete* checkpoint: ``latest.json`` is written after every file of it."""
    p = Path(ckpt_dir) / "latest.json"
    if not p.exists():
        return None
    info = json.loads(p.read_text())
    if not (Path(ckpt_dir) / info["model"]).exists():
        return None
    return info


class AtomicCheckpointCallback(BaseCallback):
    """Save model (+ VecNormalize stats, + SAC replay buffer) every ``save_freq`` timesteps.

    Saves happen at the start of a rollout, i.e. after the previous rollout *and* its gradient
    update, so a checkpoint is a consistent state for both PPO and SAC and a resumed run hits the
    same final step count as an uninterrupted one. Counting ``num_timesteps`` (not calls) makes the
    frequency independent of ``n_envs`` and survives resumes.
    """

    def __init__(self, save_freq: int, ckpt_dir: str | Path, save_replay_buffer: bool = False, keep: int = 0,
                 verbose: int = 0) -> None:
        super().__init__(verbose)
        self.save_freq = int(save_freq)
        self.ckpt_dir = Path(ckpt_dir)
        self.save_rb = save_replay_buffer
        self.keep = keep
        self._last_saved_bucket: int | None = None

    def _init_callback(self) -> None:
        self.ckpt_dir.mkdir(parents=True, exist_ok=True)
        self._last_saved_bucket = self.model.num_timesteps // self.save_freq if self.save_freq > 0 else None

    def _on_rollout_start(self) -> None:
        if self.save_freq <= 0:
            return
        bucket = self.model.num_timesteps // self.save_freq
        if bucket != self._last_saved_bucket:
            self.save()
            self._last_saved_bucket = bucket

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
        super().__init__(eval_env, n_eval_episodes=n_eval_episodes, eval_freq=eval_freq, log_path=None,
                         best_model_save_path=None, deterministic=True, verbose=verbose, warn=False)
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

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        if locals_["done"]:
            rms = locals_["info"].get("rms_tracking_error")
            if rms is not None:
                self._rms_buffer.append(float(rms))

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return True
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
