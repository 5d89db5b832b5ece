"""Pickle-free loading of an exported policy: ``load_policy`` and the inference ``ExportedPolicy``.

SB3 zips are unsafe on untrusted files (``cloudpickle.loads`` on ``":serialized:"`` fields,
``torch.load(weights_only=False)``, pickled VecNormalize). ``load_policy`` parses an export
(``format.py``) with ``json`` and ``safetensors`` only (no code is ever executed from a file),
checks it, and rebuilds the actor in plain torch (no SB3 needed).

Deterministic action, as SB3's ``predict(deterministic=True)``:

* PPO: ``clip(mean(obs_n), low, high)``, ``mean`` = ``action_net(policy_net(obs_n))``;
* SAC and TQC (the same actor): ``low + (tanh(mu(latent_pi(obs_n))) + 1) / 2 * (high - low)``;
* RecurrentPPO (``ppo_lstm``): PPO's head on the actor LSTM's output, ``h_t, c_t = lstm(obs_n, h, c)``
  with ``(h, c)`` zeroed where ``episode_start`` is true (sb3-contrib's ``_process_sequence``); the
  state is returned as sb3-contrib's ``(h, c)`` pair of ``(num_layers, N, hidden)`` float32 arrays;

with ``obs_n = clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)`` (VecNormalize's
running statistics, computed in float64 and cast to float32 as SB3 does).
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.numpy import load as st_load
from torch import nn

from .format import (
    FORMAT,
    FORMAT_VERSION,
    MAX_JSON_BYTES,
    MAX_JSON_DEPTH,
    MAX_TENSOR_BYTES,
    META_NAME,
    WEIGHTS_NAME,
    PolicyFileError,
)

# "bc" (baselines/bc.py, behaviour cloning): the same MLP and clipped linear head as "ppo"; "sac" and "tqc":
# tanh-scaled head; "ppo_lstm" (RecurrentPPO): an LSTM, then PPO's MLP and clipped head
ALGOS = ("ppo", "sac", "bc", "tqc", "ppo_lstm")
TANH_HEAD = ("sac", "tqc")
MAX_LSTM_LAYERS = 4
MAX_LSTM_HIDDEN = 4096
ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU,
                                           "leaky_relu": nn.LeakyReLU, "silu": nn.SiLU, "gelu": nn.GELU}


def _resolve(path: str | Path) -> tuple[Path, Path]:
    p = Path(path)
    if p.is_dir():
        return p / META_NAME, p / WEIGHTS_NAME
    if p.suffix == ".json":
        return p, p.with_suffix(".safetensors")
    if p.suffix == ".safetensors":
        return p.with_suffix(".json"), p
    raise PolicyFileError(f"{p}: give a folder, a .json or a .safetensors file of an exported policy")


def _read(p: Path, limit: int, folder: Path | None = None) -> bytes:
    """At most ``limit`` bytes of the regular file ``p``, read with a bounded read.

    Refused: a path whose real location (symbolic links followed) leaves ``folder``, anything
    but a regular file (FIFO, device, socket: opened non-blocking so a FIFO cannot hang the
    loader), a file over the limit, and a file reporting size 0 that yields data (``/proc``,
    ``/sys``: ``st_size`` is no bound there).
    """
    if not (p.exists() or p.is_symlink()):
        raise PolicyFileError(f"policy file {p} is missing")
    if folder is not None:
        real, root = p.resolve(), folder.resolve()
        if real != root and root not in real.parents:
            raise PolicyFileError(f"policy file {p} resolves to {real}, outside the policy folder {root}; refused")
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as e:
        raise PolicyFileError(f"policy file {p} cannot be opened: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise PolicyFileError(f"policy file {p} is not a regular file (FIFO, device or socket); refused")
        if st.st_size > limit:
            raise PolicyFileError(f"policy file {p} is {st.st_size} bytes (limit {limit}): not an exported policy")
        chunks, total = [], 0
        while total <= limit:
            try:
                chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            except OSError as e:
                raise PolicyFileError(f"policy file {p} cannot be read: {e.strerror or e}") from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    finally:
        os.close(fd)
    if total > limit:
        raise PolicyFileError(f"policy file {p} holds more than {limit} bytes: not an exported policy")
    if st.st_size == 0 and total > 0:
        raise PolicyFileError(f"policy file {p} reports size 0 but has content (a /proc or /sys file?); refused")
    return b"".join(chunks)


def _json_depth_ok(x: Any, limit: int) -> bool:
    """Nesting of parsed JSON at most ``limit`` (iterative: no recursion on hostile input)."""
    stack = [(x, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict | list):
            if d > limit:
                return False
            stack.extend((c, d + 1) for c in (v.values() if isinstance(v, dict) else v))
    return True


def _find_serialized(x: Any, where: str = "") -> str | None:
    if isinstance(x, str):
        return where if x.startswith(":serialized:") or ":serialized:" in x[:64] else None
    if isinstance(x, dict):
        for k, v in x.items():
            if ":serialized:" in str(k):
                return f"{where}.{k}"
            hit = _find_serialized(v, f"{where}.{k}")
            if hit:
                return hit
    if isinstance(x, list):
        for i, v in enumerate(x):
            hit = _find_serialized(v, f"{where}[{i}]")
            if hit:
                return hit
    return None


def _space(meta: dict[str, Any], key: str, where: Path) -> tuple[tuple[int, ...], np.ndarray, np.ndarray]:
    s = meta.get(key)
    try:
        shape = tuple(int(n) for n in s["shape"])
        low = np.asarray(s["low"], dtype=np.float64)
        high = np.asarray(s["high"], dtype=np.float64)
        if low.size != int(np.prod(shape)) or high.size != low.size:
            raise ValueError("low/high do not match shape")
    except (TypeError, KeyError, ValueError) as e:
        raise PolicyFileError(f"{where}: bad {key}: {e}") from None
    return shape, low.reshape(shape), high.reshape(shape)


def env_version_of(meta: dict[str, Any], where: Any = "policy.json") -> int:
    """The env version (``ASVTracking-v<N>``'s hull model) an export was trained on, from its ``env_id``
    (an export without one predates versions: v1)."""
    from ..versions import ENV_VERSIONS

    env_id = meta.get("env_id", "ASVTracking-v1")
    for v in ENV_VERSIONS:
        if env_id == f"ASVTracking-v{v}":
            return v
    raise PolicyFileError(f"{where}: env_id {env_id!r} is not one of "
                          f"{', '.join(f'ASVTracking-v{v}' for v in ENV_VERSIONS)}")


class ExportedPolicy:
    """Deterministic inference policy rebuilt from an export (pure torch; no SB3 needed)."""

    def __init__(self, meta: dict[str, Any], tensors: dict[str, np.ndarray], where: Path) -> None:
        self.meta = meta
        self.algo: str = meta["algo"]
        self.env_version: int = env_version_of(meta, where)
        arch = meta["architecture"]
        sizes = [int(n) for n in arch["layer_sizes"]]
        act_cls = ACTIVATIONS[arch["activation"]]
        self.obs_shape, self.obs_low, self.obs_high = _space(meta, "observation_space", where)
        self.act_shape, act_low, act_high = _space(meta, "action_space", where)
        self.action_low = act_low.astype(np.float32)
        self.action_high = act_high.astype(np.float32)
        n_in = int(arch["lstm"]["input_size"]) if "lstm" in arch else sizes[0]
        if n_in != int(np.prod(self.obs_shape)) or sizes[-1] != int(np.prod(self.act_shape)):
            raise PolicyFileError(f"{where}: layer sizes {sizes} do not match the spaces "
                                  f"{self.obs_shape} -> {self.act_shape}")
        mods: list[nn.Module] = []
        for k in range(len(sizes) - 1):
            lin = nn.Linear(sizes[k], sizes[k + 1])
            w, b = tensors[f"layers.{k}.weight"], tensors[f"layers.{k}.bias"]
            with torch.no_grad():
                lin.weight.copy_(torch.from_numpy(w.astype(np.float32)))
                lin.bias.copy_(torch.from_numpy(b.astype(np.float32)))
            mods.append(lin)
            if k < len(sizes) - 2:
                mods.append(act_cls())
        self.net = nn.Sequential(*mods).eval()
        for p in self.net.parameters():
            p.requires_grad_(False)
        self.lstm: nn.LSTM | None = None
        self.recurrent = "lstm" in arch
        if self.recurrent:
            la = arch["lstm"]
            self.lstm = nn.LSTM(int(la["input_size"]), int(la["hidden_size"]), int(la["num_layers"])).eval()
            with torch.no_grad():
                for name, t in self.lstm.named_parameters():
                    t.copy_(torch.from_numpy(tensors[f"lstm.{name}"].astype(np.float32)))
                    t.requires_grad_(False)
        self.norm = bool(meta["normalization"]["obs"])
        if self.norm:
            self.obs_mean = tensors["obs_mean"].astype(np.float64)
            self.obs_var = tensors["obs_var"].astype(np.float64)
            self.clip_obs = float(tensors["obs_clip"][0])
            self.epsilon = float(tensors["obs_epsilon"][0])

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if not self.norm:
            return obs.astype(np.float32)
        z = np.clip((obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon), -self.clip_obs, self.clip_obs)
        return z.astype(np.float32)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Action(s) for one ``(d,)`` or a batch ``(N, d)`` of observations (SB3-like signature), and the
        new recurrent state (``ppo_lstm``; None otherwise).

        Only the deterministic action is exported; ``deterministic=False`` is refused.
        """
        if not deterministic:
            raise ValueError("an exported policy is deterministic only (pass deterministic=True)")
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.shape == self.obs_shape
        if not single and obs.shape[1:] != self.obs_shape:
            raise ValueError(f"observation of shape {obs.shape} does not match {self.obs_shape} "
                             f"or (N, *{self.obs_shape})")
        batch = obs.reshape(1, -1) if single else obs.reshape(obs.shape[0], -1)
        out, new_state = self.actor_outputs(self.normalize(batch), state, episode_start)
        out = out.reshape((-1, *self.act_shape))
        if self.algo in TANH_HEAD:
            out = np.tanh(out)
            out = self.action_low + 0.5 * (out + 1.0) * (self.action_high - self.action_low)
        else:
            out = np.clip(out, self.action_low, self.action_high)
        return (out[0] if single else out), new_state

    def initial_state(self, n: int) -> tuple[np.ndarray, np.ndarray] | None:
        """The recurrent state at an episode start for ``n`` envs (zeros, sb3-contrib's layout), or None."""
        if self.lstm is None:
            return None
        shape = (self.lstm.num_layers, n, self.lstm.hidden_size)
        return np.zeros(shape, np.float32), np.zeros(shape, np.float32)

    def actor_outputs(self, obs_n: np.ndarray, state: Any = None, episode_start: Any = None) -> tuple[np.ndarray, Any]:
        """The actor's raw outputs (before the head's clip or tanh) for normalised observations ``(N, d)``,
        and the new recurrent state (None for a feed-forward policy)."""
        x = torch.from_numpy(np.ascontiguousarray(obs_n, dtype=np.float32))
        with torch.no_grad():
            if self.lstm is None:
                return self.net(x).numpy(), None
            n = x.shape[0]
            if state is None:
                h, c = self.initial_state(n)
            else:
                h, c = np.asarray(state[0], np.float32), np.asarray(state[1], np.float32)
            shape = (self.lstm.num_layers, n, self.lstm.hidden_size)
            if h.shape != shape or c.shape != shape:
                raise ValueError(f"recurrent state of shapes {h.shape}, {c.shape}; expected two of {shape}")
            if episode_start is not None:  # a new episode starts from the zero state, as in training
                keep = 1.0 - np.broadcast_to(np.asarray(episode_start, np.float32).reshape(-1), (n,))
                h, c = h * keep[None, :, None], c * keep[None, :, None]
            y, (h_t, c_t) = self.lstm(x.unsqueeze(0), (torch.from_numpy(h), torch.from_numpy(c)))
            return self.net(y[0]).numpy(), (h_t.numpy(), c_t.numpy())

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        if self.recurrent:  # a call cannot carry the LSTM state: every call would start a new episode
            raise TypeError("a recurrent (ppo_lstm) policy needs its state: use predict(obs, state, episode_start)")
        return self.predict(observation)[0]

    def check_env(self, env: Any) -> None:
        """Refuse an env whose (single) observation/action spaces differ from the exported ones."""
        obs_space = getattr(env, "single_observation_space", None) or env.observation_space
        act_space = getattr(env, "single_action_space", None) or env.action_space
        for name, space, (shape, low, high) in (
                ("observation", obs_space, (self.obs_shape, self.obs_low, self.obs_high)),
                ("action", act_space, (self.act_shape, self.action_low, self.action_high))):
            ok = (tuple(space.shape) == shape and np.allclose(np.asarray(space.low, np.float64), low)
                  and np.allclose(np.asarray(space.high, np.float64), high))
            if not ok:
                raise PolicyFileError(f"policy was exported for a {name} space of shape {shape} (low {low.ravel()[:4]}"
                                      f"..., high {high.ravel()[:4]}...), not the env's {space}")


def load_policy(path: str | Path, env: Any = None) -> ExportedPolicy:
    """Load an exported policy (folder, ``policy.json`` or ``policy.safetensors``); never unpickles.

    Raises ``PolicyFileError`` for a missing, truncated, corrupt or tampered file (the JSON's
    sha256 of the tensors must match), a JSON carrying a pickled (``":serialized:"``) field,
    or, when ``env`` is given, spaces that differ from the env's.
    """
    meta_path, weights_path = _resolve(path)
    folder = Path(path) if Path(path).is_dir() else meta_path.parent
    raw = _read(meta_path, MAX_JSON_BYTES, folder)
    try:
        meta = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise PolicyFileError(f"{meta_path} is not valid JSON (corrupt or truncated?): {e}") from None
    except RecursionError:
        raise PolicyFileError(f"{meta_path}: JSON nested too deeply; not an exported policy") from None
    if not _json_depth_ok(meta, MAX_JSON_DEPTH):
        raise PolicyFileError(f"{meta_path}: JSON nested deeper than {MAX_JSON_DEPTH} levels; not an exported policy")
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise PolicyFileError(f"{meta_path} is not an {FORMAT} file (format = "
                              f"{meta.get('format') if isinstance(meta, dict) else type(meta).__name__!r})")
    hit = _find_serialized(meta)
    if hit is not None:
        raise PolicyFileError(f"{meta_path}: field {hit} holds a ':serialized:' (pickled) value; refused, "
                              "exported policies never contain code")
    if meta.get("format_version") != FORMAT_VERSION:
        raise PolicyFileError(f"{meta_path}: format_version {meta.get('format_version')!r} is not {FORMAT_VERSION}")
    if meta.get("algo") not in ALGOS:
        raise PolicyFileError(f"{meta_path}: algo {meta.get('algo')!r} is not one of {', '.join(map(repr, ALGOS))}")
    env_version_of(meta, meta_path)
    arch = meta.get("architecture")
    if not (isinstance(arch, dict) and isinstance(arch.get("layer_sizes"), list) and len(arch["layer_sizes"]) >= 2
            and all(isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 65536 for n in arch["layer_sizes"])
            and arch.get("activation") in ACTIVATIONS):
        raise PolicyFileError(f"{meta_path}: bad architecture {arch!r}")
    lstm = _check_lstm(arch, meta, meta_path)
    norm = meta.get("normalization")
    if not (isinstance(norm, dict) and isinstance(norm.get("obs"), bool)):
        raise PolicyFileError(f"{meta_path}: bad normalization {norm!r}")
    _check_residual_agrees(meta, meta_path)
    blob = _read(weights_path, MAX_TENSOR_BYTES, folder)
    digest = hashlib.sha256(blob).hexdigest()
    if digest != meta.get("tensors_sha256"):
        raise PolicyFileError(f"{weights_path} does not match the sha256 recorded in {meta_path.name} "
                              "(corrupt, truncated or replaced file); refused")
    try:
        tensors = st_load(blob)
    except Exception as e:  # safetensors raises its own SafetensorError on a bad header
        raise PolicyFileError(f"{weights_path} is not a valid safetensors file: {e}") from None
    sizes = arch["layer_sizes"]
    expected = {}
    for k in range(len(sizes) - 1):
        expected[f"layers.{k}.weight"] = (sizes[k + 1], sizes[k])
        expected[f"layers.{k}.bias"] = (sizes[k + 1],)
    n_obs = sizes[0] if lstm is None else lstm["input_size"]
    if lstm is not None:
        h = lstm["hidden_size"]
        for k in range(lstm["num_layers"]):
            inp = lstm["input_size"] if k == 0 else h
            expected.update({f"lstm.weight_ih_l{k}": (4 * h, inp), f"lstm.weight_hh_l{k}": (4 * h, h),
                             f"lstm.bias_ih_l{k}": (4 * h,), f"lstm.bias_hh_l{k}": (4 * h,)})
    if norm["obs"]:
        expected.update(obs_mean=(n_obs,), obs_var=(n_obs,), obs_clip=(1,), obs_epsilon=(1,))
    if set(tensors) != set(expected):
        raise PolicyFileError(f"{weights_path}: tensors {sorted(tensors)} do not match the architecture "
                              f"(expected {sorted(expected)})")
    for name, shape in expected.items():
        t = tensors[name]
        # layers run in float32: a float64 1e39 is finite in the file and inf after the cast
        with np.errstate(over="ignore"):
            compute = t.astype(np.float32) if name.startswith(("layers.", "lstm.")) else t.astype(np.float64)
        if t.shape != shape or t.dtype.kind != "f" or not np.isfinite(compute).all():
            raise PolicyFileError(f"{weights_path}: tensor {name} has shape {t.shape} / dtype {t.dtype} "
                                  f"(expected floats of shape {shape}, finite in the compute dtype)")
    if norm["obs"]:
        _check_normalization(tensors, weights_path)
    policy = ExportedPolicy(meta, tensors, meta_path)
    _check_outputs_finite(policy, weights_path)
    if env is not None:
        policy.check_env(env)
    return policy


def _check_lstm(arch: dict[str, Any], meta: dict[str, Any], where: Path) -> dict[str, int] | None:
    """The ``lstm`` block of a ``ppo_lstm`` export (its only algo): sizes in range, the MLP fed by the
    hidden state; None for a feed-forward export."""
    la = arch.get("lstm")
    if la is None:
        if meta["algo"] == "ppo_lstm":
            raise PolicyFileError(f"{where}: a ppo_lstm export needs architecture.lstm")
        return None
    keys = ("input_size", "hidden_size", "num_layers")
    ok = (meta["algo"] == "ppo_lstm" and isinstance(la, dict) and set(la) == set(keys)
          and all(isinstance(la[k], int) and not isinstance(la[k], bool) for k in keys)
          and 1 <= la["input_size"] <= 65536 and 1 <= la["hidden_size"] <= MAX_LSTM_HIDDEN
          and 1 <= la["num_layers"] <= MAX_LSTM_LAYERS)
    if not ok or arch["layer_sizes"][0] != la["hidden_size"]:
        raise PolicyFileError(f"{where}: bad architecture.lstm {la!r} for algo {meta['algo']!r} (sizes within "
                              f"[1, 65536] / [1, {MAX_LSTM_HIDDEN}], 1-{MAX_LSTM_LAYERS} layers, layer_sizes[0] = "
                              "hidden_size)")
    return {k: int(la[k]) for k in keys}


def _check_residual_agrees(meta: dict[str, Any], where: Path) -> None:
    """The export's ``residual`` (absent or null: an agent that steers alone) is the one its
    training config names: a residual agent run without its base, or a direct agent run as a
    correction, would act as nobody trained it."""
    from .residual import check_residual

    try:
        exported = check_residual(meta.get("residual"))
    except ValueError as e:
        raise PolicyFileError(f"{where}: {e}") from None
    training = meta.get("training")
    config = training.get("config") if isinstance(training, dict) else None
    if isinstance(config, dict):
        try:
            trained = check_residual(config.get("residual"))
        except ValueError as e:
            raise PolicyFileError(f"{where}: training.config: {e}") from None
        if trained != exported:
            raise PolicyFileError(f"{where}: residual = {meta.get('residual')!r} but the agent was trained with "
                                  f"training.config.residual = {config.get('residual')!r}; refused (tampered or "
                                  "mixed files): the agent only acts as trained on the same composition")


def _check_normalization(tensors: dict[str, np.ndarray], where: Path) -> None:
    """VecNormalize statistics must describe a valid normalisation: var >= 0, epsilon > 0, clip > 0."""
    var, eps, clip = tensors["obs_var"], float(tensors["obs_epsilon"][0]), float(tensors["obs_clip"][0])
    if (var < 0).any():
        raise PolicyFileError(f"{where}: obs_var has negative entries (min {var.min():g}); a variance is >= 0")
    if not eps > 0:
        raise PolicyFileError(f"{where}: obs_epsilon = {eps:g} must be > 0")
    if not clip > 0:
        raise PolicyFileError(f"{where}: obs_clip = {clip:g} must be > 0")


def _check_outputs_finite(policy: ExportedPolicy, where: Path) -> None:
    """Finite weights can still overflow float32 in a product: probe the corners, centre and random points
    of the observation box (fixed generator) and refuse a policy that returns a non-finite action."""
    low = np.nan_to_num(policy.obs_low.astype(np.float64), neginf=-1e6, posinf=1e6).ravel()
    high = np.nan_to_num(policy.obs_high.astype(np.float64), neginf=-1e6, posinf=1e6).ravel()
    rng = np.random.default_rng(0)
    probe = np.vstack([low, high, 0.5 * (low + high), np.zeros_like(low),
                       rng.uniform(low, high, (64, low.size))]).astype(np.float32)
    with np.errstate(all="ignore"):
        out, state = policy.actor_outputs(policy.normalize(probe))
        if state is not None:  # the recurrent weights act only on a nonzero state: probe again from it
            out = np.concatenate([out, policy.actor_outputs(policy.normalize(probe), state)[0]])
    if not np.isfinite(out).all():
        raise PolicyFileError(f"{where}: the network returns non-finite outputs on points of the observation "
                              "space (weights overflow float32); refused")

__all__ = ["ExportedPolicy", "PolicyFileError", "load_policy", "ACTIVATIONS", "TANH_HEAD", "MAX_LSTM_LAYERS",
           "MAX_LSTM_HIDDEN"]
