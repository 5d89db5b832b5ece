"""``ASVTrackingVectorEnv``: N kayaks stepped by one call of the shared compiled kernel."""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import kernel
from .config import ARGUMENTS, check_real, make_config, signature_parameters
from .core import TrackingCore, validate_actions
from .fused import vector_outputs, vector_step, write_actions

DEFAULTS = {a.name: a.default for a in ARGUMENTS}
_NO_ROWS = np.empty(0, dtype=np.intp)  # read only, never written
_NO_ROWS.flags.writeable = False
_F4, _F8 = np.dtype(np.float32), np.dtype(np.float64)  # the action dtypes the compiled fast path takes


def _check_count(name: str, v: Any) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name} = {v!r} must be an integer >= 1, not {type(v).__name__}")
    if v < 1:
        raise ValueError(f"{name} = {v!r} must be an integer >= 1")
    return int(v)


def _seed_list(seed: Any, n: int) -> list[int | None]:
    """``reset(seed=...)``: an int s (sub-env i gets s + i) or a list of N ints / None, each >= 0."""
    def ok(s: Any) -> bool:
        return isinstance(s, (int, np.integer)) and not isinstance(s, (bool, np.bool_))

    if ok(seed):
        seeds: list[Any] = [int(seed) + i for i in range(n)]
    elif isinstance(seed, (list, tuple, np.ndarray)):
        seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(f"got {len(seeds)} seeds for {n} envs")
    else:
        raise TypeError(f"seed = {seed!r} must be None, a non-negative int or a list of {n} ints / None, "
                        f"not {type(seed).__name__}")
    for s in seeds:
        if s is not None and not ok(s):
            raise TypeError(f"seed {s!r} must be a non-negative int or None, not {type(s).__name__}")
        if s is not None and s < 0:
            raise ValueError(f"seed {s!r} must be a non-negative int")
    return seeds


def _with_masks(info: dict[str, Any], slots: list) -> dict[str, Any]:
    """``info`` with a placeholder beside every key (nested dicts too) for its ``_key`` mask; ``slots``
    collects (dict, mask key) for each (the keys keep gymnasium's order: ``k`` then ``_k``). A key that
    already carries its mask (``final_obs`` / ``final_info`` and the keys inside ``final_info``: the
    done mask) keeps it."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if k[0] == "_":
            out[k] = v
            continue
        out[k] = _with_masks(v, slots) if isinstance(v, dict) else v
        mk = "_" + k
        out[mk] = None
        if mk not in info:
            slots.append((out, mk))
    return out


def _step_info_builder(core: TrackingCore) -> tuple[Any, int]:
    """The step's info dict with its masks as one generated dict display (``_masked(batch_info() + sea)``
    key for key, value for value, without the walk over the keys): ``build(f, st, sens, sea, m)`` from
    the field-major info copy ``f``, the int64 ``status`` row ``st``, the sensor infos ``sens`` (or
    None), the sea arrays ``sea`` (copies, ``sea_arrays`` order) and ``m``, the mask rows (all True);
    returns (build, number of masks)."""
    items: list[str] = []
    j = 0
    for name, lo, hi, kind in core._info_fields:  # batch_info's fields
        value = f"f[{lo}]" if kind is float else "st" if kind else f"f[{lo}:{hi}].T"
        items += [f"{name!r}: {value}", f"{'_' + name!r}: m[{j}]"]
        j += 1
    if core.suite is not None:
        for k in core.sensor_values:
            items += [f"{k!r}: sens[{k!r}]", f"{'_' + k!r}: m[{j}]"]
            j += 1
    sea: list[str] = []
    for idx, k in enumerate(core.sea_arrays):
        sea += [f"{k!r}: sea[{idx}]", f"{'_' + k!r}: m[{j}]"]
        j += 1
    items += ["'sea': {" + ", ".join(sea) + "}", f"'_sea': m[{j}]"]
    namespace: dict[str, Any] = {}
    exec(f"def build(f, st, sens, sea, m):\n    return {{{', '.join(items)}}}\n", namespace)  # noqa: S102 (our text)
    return namespace["build"], j + 1


class ASVTrackingVectorEnv(VectorEnv):
    """Natively batched ``ASVTracking-v1``: ``num_envs`` (positional or keyword), then keyword
    arguments only, those of ``ASVTrackingEnv`` (``config.ARGUMENTS``; ``episode_s`` defaults to
    None: 120 s, or ``max_episode_steps`` steps where that is shorter) plus below.

    * ``num_envs``: number of vehicles.
    * ``autoreset_mode``: ``AutoresetMode.NEXT_STEP`` (default, what gymnasium's wrappers
      expect: a finished sub-env is reset on the next ``step``, which ignores its action and
      returns reward 0), ``SAME_STEP`` (reset inside the finishing step; its last
      observation and info go to ``info["final_obs"]`` / ``info["final_info"]``, as SB3
      needs) or ``DISABLED`` (call ``reset(options={"reset_mask": mask})`` yourself).
    * ``max_episode_steps``: None (default; the registration sets none) or a step limit,
      e.g. ``gym.make_vec(..., max_episode_steps=500)``: episodes then last
      ``max_episode_steps`` steps, or ``episode_s`` if that is given and shorter (as
      ``gym.make``'s TimeLimit over the single env). The env truncates by itself
      (``make_vec`` adds no TimeLimit).

    Rendering: ``render()`` returns a tuple of one frame per sub-env.

    Seeding: ``reset(seed=s)`` seeds sub-env i with ``s + i``, so it reproduces a single
    ``ASVTrackingEnv`` reset with seed ``s + i``, autoresets included. Infos are batched
    arrays with gymnasium's ``_key`` masks.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None, **kwargs: Any) -> None:
        _check_count("num_envs", num_envs)
        episode_s = kwargs.get("episode_s")
        if max_episode_steps is not None:
            _check_count("max_episode_steps", max_episode_steps)
            limit_s = max_episode_steps * check_real("control_dt", kwargs.get("control_dt", DEFAULTS["control_dt"]))
            if episode_s is None:
                episode_s = limit_s
            else:
                episode_s = min(check_real("episode_s", episode_s), limit_s)
        elif episode_s is None:
            episode_s = DEFAULTS["episode_s"]  # the single env's default
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"unknown autoreset_mode {autoreset_mode!r}; valid: "
                             f"{', '.join(m.value for m in AutoresetMode)}") from None
        if render_mode is not None and render_mode != "rgb_array":
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, 'rgb_array'")
        self.config = make_config(**{**kwargs, "episode_s": episode_s})
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode,
                         "render_fps": int(round(1.0 / self.config.control_dt))}
        self.core = TrackingCore(self.num_envs, self.config)
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.core.act_dim,), np.float32)
        self.single_observation_space = spaces.Box(self.core.obs_low, self.core.obs_high, dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._act_shape = (self.num_envs, self.core.act_dim)
        self._build_info, self._n_masks = _step_info_builder(self.core)
        core = self.core
        # the serial kernel without sensors or integral memory: vector_step's one call replaces core.advance
        self._fused = core._step_kernel is kernel._env_step_serial and core.suite is None and not core._integral
        self._episode_steps = self.config.episode_steps
        self._bind_args()
        self._status_row = next(lo for name, lo, _, kind in self.core._info_fields if kind is int)
        self._generators: list[np.random.Generator] = [np.random.default_rng() for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._any_done = False  # self._autoreset.any(), kept beside it
        self._needs_reset = True
        self._renderers: list | None = None

    def _bind_args(self) -> None:
        core = self.core
        self._write_args = (core.sim.buf, core._amax, core.act_dim == 2)
        self._step_args = (core.sim.buf, core.steps, core.terminated, *core._step_args)

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        del d["_build_info"]  # generated code: rebuilt
        return d

    def __setstate__(self, state: dict[str, Any]) -> None:
        # the core rebinds its views (TrackingCore.__setstate__); rebind the arguments that hold them
        self.__dict__.update(state)
        self._build_info, _ = _step_info_builder(self.core)
        self._bind_args()

    @property
    def np_random_seeds(self) -> list[np.random.Generator]:
        return self._generators

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every sub-env (or those in ``options["reset_mask"]``); seed s -> s + i."""
        from gymnasium.utils import seeding

        if options is not None and not isinstance(options, dict):
            raise TypeError(f"reset options = {options!r} must be a dict (the env's reset options and "
                            f"'reset_mask') or None, not {type(options).__name__}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        mask = np.ones(self.num_envs, dtype=np.bool_) if mask is None else np.asarray(mask, dtype=np.bool_)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"reset_mask of shape {mask.shape} must have shape ({self.num_envs},)")
        if seed is not None:
            seeds = _seed_list(seed, self.num_envs)
            for i, s in enumerate(seeds):
                if mask[i] and s is not None:
                    self._generators[i], _ = seeding.np_random(int(s))
        idx = np.flatnonzero(mask)
        for i in idx:
            self.core.reset_vehicle(int(i), self._generators[i], options)
        self.core.observe(idx)
        self._autoreset[idx] = False
        self._any_done = bool(self._autoreset.any())
        self._needs_reset = False
        if self._renderers is not None:
            for i in idx:
                self._renderers[i].reset(self.core, int(i))
        info = self.core.batch_info()
        info["sea"] = self._sea_info()
        info["trajectory"] = np.array(self.core.trajectory_names, dtype=object)
        return self.core.obs.copy(), self._masked(info)

    def step(self, actions):
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        core = self.core
        mode = self.autoreset_mode
        if self._any_done and mode == AutoresetMode.DISABLED:
            validate_actions(actions, self._act_shape)  # an invalid action's error comes first
            raise RuntimeError(f"sub-envs {np.flatnonzero(self._autoreset).tolist()} finished: reset them with "
                               "reset(options={'reset_mask': mask}) (autoreset_mode=DISABLED)")
        reset_now = (np.flatnonzero(self._autoreset) if self._any_done and mode == AutoresetMode.NEXT_STEP
                     else _NO_ROWS)
        n = self.num_envs
        rewards, terminated, truncated, done = np.empty(n), np.empty(n, np.bool_), np.empty(n, np.bool_), \
            np.empty(n, np.bool_)
        outputs = (rewards, terminated, truncated, done)
        # fast path (a float32/float64 array of the right shape): the compiled calls check and write the
        # commands (fused.write_actions, core.set_actions' bits); validate_actions gives the precise errors
        fast = type(actions) is np.ndarray and actions.shape == self._act_shape and (actions.dtype is _F4
                                                                                    or actions.dtype is _F8)
        if self._fused and fast:  # one call: actions, step, outputs (fused.vector_step)
            any_done = vector_step(actions, *self._write_args[1:], self._episode_steps, *outputs, *self._step_args)
            if any_done < 0:
                validate_actions(actions, self._act_shape)  # a NaN or inf: raises
        else:
            if not (fast and write_actions(actions, *self._write_args)):
                write_actions(validate_actions(actions, self._act_shape), *self._write_args)
            core.advance()
            any_done = vector_outputs(core.sim.buf, core.steps, core.terminated, self._episode_steps, *outputs)
        obs = core.obs
        if len(reset_now):
            for i in reset_now:
                core.reset_vehicle(int(i), self._generators[i])
            core.observe(reset_now)
            rewards[reset_now] = 0.0
            terminated[reset_now] = False
            truncated[reset_now] = False
            done = terminated | truncated
            any_done = bool(done.any())
        same_step = any_done and mode == AutoresetMode.SAME_STEP
        if same_step:
            info = core.batch_info()
            idx = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in idx:
                final_obs[i] = obs[i].copy()
            final_info = self._masked(info, done)
            for i in idx:
                core.reset_vehicle(int(i), self._generators[i])
            core.observe(idx)
            info = core.batch_info()
            info["final_obs"] = final_obs
            info["_final_obs"] = done.copy()
            info["final_info"] = final_info
            info["_final_info"] = done.copy()
        self._autoreset = done
        self._any_done = any_done
        if self._renderers is not None:
            restarted = set(reset_now.tolist())
            if mode == AutoresetMode.SAME_STEP:
                restarted |= set(np.flatnonzero(done).tolist())
            for i, r in enumerate(self._renderers):
                if i in restarted:
                    r.reset(core, i)
                else:
                    r.record(core, i)
        if same_step:
            info["sea"] = self._sea_info()
            return core.obs.copy(), rewards, terminated, truncated, self._masked(info)
        f = core.info.T.copy()  # field-major: a scalar field is one contiguous row (as batch_info)
        info = self._build_info(f, f[self._status_row].astype(np.int64),
                                None if core.suite is None else core._sensor_info(slice(None)),
                                [v.copy() for v in core.sea_arrays.values()],
                                list(np.ones((self._n_masks, self.num_envs), dtype=np.bool_)))
        return core.obs.copy(), rewards, terminated, truncated, info

    def _sea_info(self) -> dict[str, np.ndarray]:
        return {k: v.copy() for k, v in self.core.sea_arrays.items()}

    def _masked(self, info: dict[str, Any], mask: np.ndarray | None = None) -> dict[str, Any]:
        """``info`` with gymnasium's ``_key`` mask beside every key (nested dicts too): each mask its
        own row of one freshly filled block (one allocation per step instead of one per key)."""
        slots: list = []
        out = _with_masks(info, slots)
        block = np.ones((len(slots), self.num_envs), dtype=np.bool_)
        if mask is not None:
            block[:] = mask
        for (d, k), row in zip(slots, block, strict=True):
            d[k] = row
        return out

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One (400, 400, 3) uint8 top view per sub-env, a tuple (gymnasium's VectorEnv
        convention, as ``SyncVectorEnv``); None without ``render_mode``.

        The wakes are recorded from the first ``render`` call on (every step then records
        the position of all N sub-envs, and each call draws N frames: render a small N).
        """
        if self.render_mode is None:
            return None
        from ..rendering import TopViewRenderer
        if self._renderers is None:
            self._renderers = [TopViewRenderer() for _ in range(self.num_envs)]
            for i, r in enumerate(self._renderers):
                r.reset(self.core, i)
        return tuple(r.draw(self.core, i) for i, r in enumerate(self._renderers))

    def close_extras(self, **kwargs: Any) -> None:
        self._renderers = None


# num_envs, the schema's arguments (episode_s: None, the single env's unless max_episode_steps is shorter),
# then the vector env's own
_P = inspect.Parameter
ASVTrackingVectorEnv.__init__.__signature__ = inspect.Signature([
    _P("self", _P.POSITIONAL_OR_KEYWORD), _P("num_envs", _P.POSITIONAL_OR_KEYWORD, default=1, annotation="int"),
    *signature_parameters({"episode_s": ("float | None", None)}),
    _P("autoreset_mode", _P.KEYWORD_ONLY, default=AutoresetMode.NEXT_STEP, annotation="AutoresetMode | str"),
    _P("max_episode_steps", _P.KEYWORD_ONLY, default=None, annotation="int | None"),
    _P("render_mode", _P.KEYWORD_ONLY, default=None, annotation="str | None")], return_annotation="None")
