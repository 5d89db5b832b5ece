"""Env state shared by the single env and the native vector env (N vehicles at once).

``TrackingCore`` owns one ``BatchSimulator``, the per-vehicle references and the buffers the
compiled kernels (``kernel.py``) fill: the observation, and the reward, info and clock columns of
the simulator's buffer (``layout.py``), read here through named views. The single env (N = 1)
and the vector env share every line of it and the hot path has no Python loop over vehicles.
The arguments are ``config.py``'s, the reset draws ``episode.py``'s, the reward ``reward.py``'s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..observation import (
    INTEGRAL_BOUND_M_S,
    INTEGRAL_TIME_CONSTANT_S,
    O_CROSS,
    PREVIEW_BOUND_M,
    observation_bounds,
    observation_size,
)
from ..physics.sea.states import SeaRealisation
from ..physics.simulator import C_CMD, C_STATE, BatchSimulator
from ..threads import parallel_kernel_useful
from ..trajectories import DS_M, HOVER_SPEED_M_S
from . import kernel
from .config import (
    ACTION_MODES,
    ACTUATOR_FAULTS,
    CONDITIONS,
    TrackingConfig,
    canonical_sea_state,
    check_actuator_faults,
    check_initial_state,
    check_range,
    check_real,
    check_speed_range,
    check_wave_direction,
    make_config,
)
from .episode import EpisodeSampler
from .fused import OUT_SIZE, SINGLE_SPEC, c_single_step, single_step, single_table
from .fused_sensors import SENSOR_SPEC, c_single_sensor_step, single_sensor_step
from .layout import CONSTS, ENV, ENV_COLUMNS, INFO, INFO_KEYS, OUT_SENSOR_SIZE, SENSOR_INFO, row_info, row_info_sensors
from .reward import RewardWeights

# per-vehicle reset values beside the sea's own (``SeaRealisation.info``), as the reset info["sea"] reports them
_SEA_ARRAY_TYPES: dict[str, Any] = {
    "name": object, "code": np.int64, "spectrum": object, "hs_m": float, "tp_s": float, "w0_rad_s": float,
    "direction_rad": float, "wave_model": object, "spreading_s": float, "n_components": np.int64,
    "current_m_s": float, "current_direction_rad": float, "wind_m_s": float, "wind_direction_rad": float,
    **{k: float for k in ACTUATOR_FAULTS}}
_DRAWN_KEYS = ("current_m_s", "current_direction_rad", "wind_m_s", "wind_direction_rad", *ACTUATOR_FAULTS)


# the sensor infos taken from the measurements (the other two are the navigation estimate's)
MEASURED_INFO_KEYS = ("gps_position", "compass_heading", "gyro_rate")


class TrackingCore:
    """N vehicles with their seas, references and episode clocks.

    Per-vehicle floats live in the simulator's buffer (``layout.ENV`` columns); ``info``,
    ``reward``, ``t``, ``arc``, ``ref_speed`` are views into it, ``info_field(name)`` one info field.
    """

    def __init__(self, num_vehicles: int, config: TrackingConfig) -> None:
        self.cfg = config
        self.n = int(num_vehicles)
        p = config.params
        self.sim = BatchSimulator(self.n, p, config.physics_dt, config.control_dt, extra_columns=ENV_COLUMNS,
                                  n_components=config.n_wave_components)
        self.obs_dim = observation_size(config.n_preview, config.observation_memory)
        self.obs_low, self.obs_high = observation_bounds(config.max_distance_m, p.max_steering_angle_rad,
                                                         config.n_preview, config.observation_memory)
        self._integral = config.observation_memory == "integral"
        self._integral_decay = math.exp(-config.control_dt / INTEGRAL_TIME_CONSTANT_S)
        self.act_dim = 1 if config.action_mode == "rudder" else 2
        u_ref = config.reference_speed_m_s
        self.horizon_s = config.episode_s + config.n_preview * config.preview_dt_s + 10.0
        self.ref_len = int(math.ceil(max(u_ref, HOVER_SPEED_M_S) * self.horizon_s / DS_M)) + 2
        self.episodes = EpisodeSampler(config, u_ref, self.horizon_s, self.ref_len)
        self.ref = np.zeros((self.n, self.ref_len, 4))
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self.terminated = np.zeros(self.n, dtype=np.bool_)
        w = config.reward
        env_consts = CONSTS.pack({
            "ds": DS_M, "n_preview": config.n_preview, "preview_dt": config.preview_dt_s,
            "max_distance": config.max_distance_m, "alpha_max": p.max_steering_angle_rad,
            "rate_step": p.max_steering_rate_rad_s * config.control_dt, "w_scale": w.scale_m,
            "w_distance": w.distance, "w_effort": w.effort, "w_rate": w.rate, "dt": config.control_dt,
            "h": self.sim.physics_dt, "n_sub": self.sim.n_sub, "hull_timing": float(config.reference_timing == "hull"),
            "w_precision": w.precision})
        self.consts = np.concatenate([self.sim.packed, env_consts, self.obs_low.astype(np.float64),
                                      self.obs_high.astype(np.float64)])
        parallel = self.sim.parallel and parallel_kernel_useful()  # serial when numba has one thread
        self._step_kernel = kernel._env_step_parallel if parallel else kernel._env_step_serial
        self._observe_kernel = kernel._observe_parallel if parallel else kernel._observe_serial
        self._amax = p.max_steering_angle_rad
        # (info key, first column, end column, Python type of a scalar) for the info dicts
        self._info_fields = [(f.name, *INFO.slices[f.name], f.width == 1 and f.kind) for f in INFO.fields]
        self.seas: list[SeaRealisation | None] = [None] * self.n
        self.sea_arrays: dict[str, np.ndarray] = {
            k: (np.full(self.n, "", dtype=object) if t is object else np.zeros(self.n, dtype=t))
            for k, t in _SEA_ARRAY_TYPES.items()}
        self.trajectory_names: list[str] = [""] * self.n
        self.suite = self.nav = None
        self._sensor_args: tuple | None = None
        self._sensor_kernel = None  # kernel._sensor_pass_parallel where the step kernel is parallel
        self._measurements: dict[str, np.ndarray] | None = None
        self._estimate: dict[str, np.ndarray] | None = None
        self._sensors_pending = False  # a sensor step ran: the two dicts are built from its buffers when read
        self._sensor_block = np.zeros((self.n, SENSOR_INFO.size))
        if config.sensors is not None:
            from ..sensors import NavigationFilter, SensorSuite, estimated_state
            from ..sensors.suite import measurement_dict

            self._estimated_state = estimated_state
            self._measurement_dict = measurement_dict
            self.suite = SensorSuite(self.n, config.sensors, config.control_dt)
            self.nav = NavigationFilter(self.n, self.suite.config, config.control_dt)
            # the sensor infos of every vehicle (``layout.SENSOR_INFO`` rows: the kernels write them), kept per
            # row so that a reset row says its own episode's values (no sample yet: NaN; the filter's initial
            # estimate) in the single and vector envs alike; sensor_values names them (views)
            for k in MEASURED_INFO_KEYS:
                SENSOR_INFO.view(self._sensor_block, k)[:] = np.nan
            if self.suite.config.perfect:  # the truth itself: the suite's and the filter's Python paths
                self._shadow = np.zeros_like(self.sim.buf)
                self._shadow_terminated = np.zeros(self.n, dtype=np.bool_)
            else:  # compiled: kernel.env_sensor_step (serial), or the two sweeps of its parallel kernels
                self._sensor_kernel = kernel._sensor_pass_parallel if parallel else None
                self._sensor_truth = np.zeros((self.n, 12))
                self._sensor_time = np.zeros(self.n)
        self._bind_views()

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        d["c_step"] = None  # a ctypes function (not picklable): rebound with the views
        d["row_info"] = None  # generated code (layout.py), likewise
        return d

    def __setstate__(self, state: dict[str, Any]) -> None:
        # pickle (and deepcopy) turn every view into the simulator's buffer into an
        # independent copy: rebind them, or the unpickled env would ignore its actions and
        # report stale rewards and infos
        # (the simulator rebinds its own views in BatchSimulator.__setstate__)
        self.__dict__.update(state)
        self._bind_views()

    def _bind_views(self) -> None:
        sim = self.sim
        buf = sim.buf
        self.ref_speed = ENV.view(buf, "ref_speed")
        self.t = ENV.view(buf, "time")
        self.arc = ENV.view(buf, "arc")
        self.reward = ENV.view(buf, "reward")
        self.info = ENV.view(buf, "info")
        self._rows = list(buf) if self.n <= 16 else []  # row views for the single-env fast path
        self._step_args = (buf, sim.comp, sim.hx, sim.rng, sim.status, self.steps, self.terminated, self.obs,
                           self.ref, sim.work, self.consts)
        self.sensor_values: dict[str, np.ndarray] = {} if self.suite is None else {
            f.name: SENSOR_INFO.view(self._sensor_block, f.name) for f in SENSOR_INFO.fields}
        compiled = self.suite is None or not self.suite.config.perfect
        if self.suite is not None and compiled:
            su, nv = self.suite, self.nav
            self._sensor_args = (self._sensor_truth, self._sensor_time, su.hist, su.head, su.fresh, su.vs, su.rng,
                                 su.packed, su.out, su.flags, nv.x, nv.P, nv.work, nv.consts, nv.est,
                                 self._sensor_block)
            self._sensor_step_args = (*self._step_args, *self._sensor_args)
            self._sensor_pass_args = (buf, self.obs, self.ref, self.consts, *self._sensor_args)
        # the single env's fused step (``fused.single_step``, with sensors ``fused_sensors.single_sensor_step``): its
        # constants, a scratch array for the packed results, then the kernels' arguments; obs_row0 is vehicle 0's
        # observation row (a view); single_fn None: the general path (perfect sensors)
        sensors = self._sensor_args is not None
        self.packed = np.zeros(OUT_SENSOR_SIZE if sensors else OUT_SIZE)
        self.row_info = row_info_sensors if sensors else row_info
        self.single_fn = (single_sensor_step if sensors else single_step) if compiled else None
        self.single_args = ((self.act_dim == 2, self._amax, self.cfg.episode_steps, self.packed, *self._step_args,
                             *self._sensor_args) if sensors else
                            (self.act_dim == 2, self._amax, self.cfg.episode_steps, self.packed, buf, self.steps,
                             self.terminated, *self._step_args))
        self.obs_row0 = self.obs[0]
        # the same call through its C entry point (no per-call unboxing) where the arrays match its table
        self._single_par = np.array([float(self.act_dim == 2), self._amax, float(self.cfg.episode_steps)])
        arrays = (self.packed, self._single_par, *self._step_args, *(self._sensor_args if sensors else ()))
        self._single_table = (single_table(arrays, SENSOR_SPEC if sensors else SINGLE_SPEC)
                              if self.n == 1 and compiled else None)
        self.c_step = None if self._single_table is None else c_single_sensor_step() if sensors else c_single_step()
        self.c_table = 0 if self._single_table is None else self._single_table.ctypes.data

    def info_field(self, name: str) -> np.ndarray:
        """Info field ``name`` of every vehicle, a view: (N,) or (N, width) (``layout.INFO_KEYS``)."""
        return INFO.view(self.info, name)

    # ------------------------------------------------------------------ reset
    def reset_vehicle(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        """Draw vehicle i's episode from ``rng`` (``EpisodeSampler.draw``, then the sensors) and start it."""
        ep = self.episodes.draw(rng, options)
        sea = ep.sea
        self.sim.reset_vehicle(i, sea, ep.state, 0.0, self.cfg.cruise_thrust)
        self.ref[i] = ep.table
        self.ref_speed[i] = ep.speed_m_s
        self.steps[i] = 0
        self.t[i] = 0.0
        self.arc[i] = ep.arc_m
        kernel.advance_reference(i, self.sim.buf, self.ref, self.consts)
        ENV.view(self.sim.buf, "prev_alpha")[i] = 0.0
        self.seas[i] = sea
        for k, v in sea.info().items():
            self.sea_arrays[k][i] = v
        env = ep.environment
        self.sim.set_current_and_wind(i, env["current_m_s"], env["current_direction_rad"], env["wind_m_s"],
                                      env["wind_direction_rad"])
        f = ep.faults
        self.sim.set_actuator_faults(i, f["steering_offset_rad"], f["deadband_rad"], f["thrust_loss"])
        for k, v in (*env.items(), *f.items()):
            self.sea_arrays[k][i] = v
        if self.suite is not None:  # sensors draw last of all; the filter starts at the known pose
            if self._sensors_pending:  # the last step's dicts, before the reset overwrites their buffers
                self._sensor_dicts()
            self.suite.reset(i, rng)
            self.nav.reset(i, self.sim.state[i].copy())
            v, est = self.sensor_values, self.nav.est
            for k in MEASURED_INFO_KEYS:
                v[k][i] = np.nan  # no sample of this episode yet
            v["estimated_position"][i] = est[i, 0:2]  # the filter's initial estimate (its 12 state columns)
            v["estimated_heading"][i] = est[i, 5]
        self.trajectory_names[i] = ep.trajectory
        if self._integral:  # the memory starts empty (observe() keeps the last entry as it is)
            self.obs[i, -1] = 0.0

    # ------------------------------------------------------------------ step
    def set_actions(self, actions: np.ndarray) -> None:
        """Validated (N, act_dim) actions in [-1, 1] (clipped) -> actuator commands."""
        cmd = self.sim.command
        # the same operations as clip-then-scale, column by column, without the (N, act_dim) temporaries
        np.multiply(np.clip(actions[:, 0], -1.0, 1.0), self._amax, out=cmd[:, 0])
        if self.act_dim == 2:
            cmd[:, 1] = 0.5 * (np.clip(actions[:, 1], -1.0, 1.0) + 1.0)

    def set_action_row(self, i: int, a: list[float]) -> None:
        """One vehicle's validated action (a list of floats), clipped to [-1, 1]."""
        row = self._rows[i]
        row[C_CMD] = min(1.0, max(-1.0, a[0])) * self._amax
        if len(a) == 2:
            row[C_CMD + 1] = 0.5 * (min(1.0, max(-1.0, a[1])) + 1.0)

    def advance(self) -> None:
        """One control step of every vehicle in one compiled call (plus, in sensor mode, the
        measurements, the navigation filter and the observation from its estimate)."""
        if self._sensor_args is not None:
            if self._sensor_kernel is None:  # small N: one serial call
                kernel.env_sensor_step(*self._sensor_step_args)
            else:  # the truth's step, then the measurements, filter and observation: two parallel sweeps
                kernel._truth_step_parallel(*self._step_args)
                self._sensor_kernel(*self._sensor_pass_args)
            self._sensors_pending = True
        else:
            self._step_kernel(*self._step_args)
            if self.suite is not None:
                self._observe_estimate()
        if self._integral:
            self._integrate_cross_track()

    def _integrate_cross_track(self) -> None:
        """The leaky integral of the observed cross-track error (``observation.py``), kept in the
        observation's last entry (the kernel leaves it as it is) and clipped there (anti-windup)."""
        o = self.obs
        dt = self.cfg.control_dt
        np.clip(o[:, -1] * self._integral_decay + dt * o[:, O_CROSS], -INTEGRAL_BOUND_M_S, INTEGRAL_BOUND_M_S,
                out=o[:, -1])

    def _observe_estimate(self) -> None:
        """Sensor mode with the perfect sensors (else the compiled sensor kernels): the observation is rebuilt
        from the navigation filter's estimate, in the same layout (``decode_observation`` unchanged); info,
        reward and termination keep the truth from the fused kernel. The reference point is the true
        state's (hull timing)."""
        self._measurements = self.suite.measure(self.sim.state, self.t)
        self._estimate = self.nav.update(self._measurements)
        self._record_sensor_values()
        sh = self._shadow
        sh[:] = self.sim.buf
        sh[:, C_STATE:C_STATE + 12] = self._estimated_state(self.estimate)
        self._observe_kernel(sh, self.sim.status, self._shadow_terminated, self.obs, self.ref, self.consts)

    @property
    def measurements(self) -> dict[str, np.ndarray] | None:
        """The last step's measurements (as ``SensorSuite.measure`` returns them; None before the first step
        or without sensors)."""
        if self._sensors_pending:
            self._sensor_dicts()
        return self._measurements

    @property
    def estimate(self) -> dict[str, np.ndarray] | None:
        """The last step's navigation estimate (as ``NavigationFilter.update`` returns it)."""
        if self._sensors_pending:
            self._sensor_dicts()
        return self._estimate

    def _sensor_dicts(self) -> None:
        """The measurement and estimate dicts of the last compiled sensor step, from the kernels' buffers: built
        when first read (or before a reset changes the buffers), not at every step."""
        su = self.suite
        self._measurements = self._measurement_dict(su.out.copy(), su.flags.copy(), self._sensor_time.copy())
        self._estimate = self.nav.estimate()
        self._sensors_pending = False

    def _record_sensor_values(self) -> None:
        v, m, e = self.sensor_values, self._measurements, self._estimate
        for k in MEASURED_INFO_KEYS:
            v[k][:] = m[k]
        v["estimated_position"][:] = e["position"]
        v["estimated_heading"][:] = e["heading"]

    def observe(self, rows: np.ndarray | None = None) -> None:
        """Observation, info, reward and termination from the current state (after a reset).

        ``rows`` (indices): in sensor mode only these rows take the kernel's truth-based
        observation (a reset vehicle's filter starts at the true pose); the others keep the
        estimate-based observation of their last step (the kernel runs on every row).
        """
        keep = None
        if self.suite is not None and rows is not None:
            others = np.setdiff1d(np.arange(self.n), rows)
            keep = (others, self.obs[others].copy())
        self._observe_kernel(self.sim.buf, self.sim.status, self.terminated, self.obs, self.ref, self.consts)
        if keep is not None:
            self.obs[keep[0]] = keep[1]

    @property
    def truncated(self) -> np.ndarray:
        return self.steps >= self.cfg.episode_steps

    def sea_info(self, i: int) -> dict[str, Any]:
        sea = self.seas[i]
        if sea is None:
            return {}
        info = sea.info()
        for k in _DRAWN_KEYS:
            info[k] = float(self.sea_arrays[k][i])
        return info

    def step_info(self, i: int) -> dict[str, Any]:
        """Vehicle i's info (``layout.INFO_KEYS``: floats, ``status`` an int, arrays for the wider
        fields; with sensors the measurements and the estimate too)."""
        f = self.info[i].copy()
        out = row_info(f, f.tolist())
        if self.suite is not None:
            out.update(self._sensor_info(i))
        return out

    def _sensor_info(self, i: int | slice) -> dict[str, Any]:
        """The sensor infos of vehicle(s) ``i`` (copies): the last measurements (NaN before the first of
        an episode) and the navigation estimate (at reset: the filter's initial estimate)."""
        return {k: np.array(v[i]) for k, v in self.sensor_values.items()}  # np.copy's result, without its wrapper

    def batch_info(self) -> dict[str, Any]:
        """Every vehicle's info, one array per key (``status`` int64), as ``step_info``."""
        f = self.info.T.copy()  # field-major: a scalar field is one contiguous row
        out = {k: (f[lo] if kind is float else f[lo].astype(np.int64)) if kind else f[lo:hi].T
               for k, lo, hi, kind in self._info_fields}
        if self.suite is not None:
            out.update(self._sensor_info(slice(None)))
        return out


def validate_actions(actions: Any, shape: Sequence[int]) -> np.ndarray:
    """Actions as float64 of exactly ``shape``; NaN/inf or a wrong shape raise ValueError, bools,
    strings and other non-numbers TypeError (``np.array([True])`` is no steering command)."""
    raw = np.asarray(actions)
    if raw.dtype.kind not in "fiu":
        raise TypeError(f"action {actions!r} must hold real numbers in [-1, 1], not {raw.dtype} values")
    a = raw.astype(np.float64, copy=False)
    if a.shape != tuple(shape):
        raise ValueError(f"action of shape {a.shape} does not match the action space shape {tuple(shape)}")
    if not np.isfinite(a).all():
        raise ValueError(f"action {a.tolist()} contains NaN or inf; valid: finite values in [-1, 1] "
                         "(out-of-range values are clipped)")
    return a


# the names other packages import from here since before the split into config, episode, kernel, reward
__all__ = ["TrackingCore", "TrackingConfig", "RewardWeights", "make_config", "validate_actions", "ACTION_MODES",
           "INFO_KEYS", "PREVIEW_BOUND_M", "CONDITIONS", "ACTUATOR_FAULTS", "canonical_sea_state", "check_real",
           "check_range", "check_speed_range", "check_actuator_faults", "check_wave_direction", "check_initial_state"]
