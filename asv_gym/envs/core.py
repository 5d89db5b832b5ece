"""Env logic shared by the single env and the native vector env (N vehicles at once).

``TrackingCore`` owns one ``BatchSimulator`` and the per-vehicle references, and turns
the simulator's state into observations, rewards, terminations and infos with one
compiled call (``_observe_kernel``), so the single env (N = 1) and the vector env share
every line of it and the hot path has no Python loop over vehicles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, prange

from ..observation import (
    INTEGRAL_BOUND_M_S,
    INTEGRAL_TIME_CONSTANT_S,
    N_BASE_OBS,
    O_ALONG,
    O_ALPHA,
    O_CROSS,
    O_HEADING,
    O_P,
    O_PITCH,
    O_Q,
    O_R,
    O_REF_KAPPA,
    O_REF_SPEED,
    O_ROLL,
    O_THRUST,
    O_U,
    O_V,
    O_W,
    OBSERVATION_MEMORIES,
    PREVIEW_BOUND_M,
    observation_bounds,
    observation_size,
)
from ..physics.kinematics import rotation_body_to_ned, wrap_angle_rad
from ..physics.params import N_PARAMS, KayakParams
from ..physics.sea.layout import W_Z2, WAVE_MODELS
from ..physics.sea.spectra import DEFAULT_SPREADING_S
from ..physics.sea.states import SeaRealisation, get_sea_state, sample_sea
from ..physics.sea.wind import wind_of_the_sea
from ..physics.simulator import (
    C_ACT,
    C_CMD,
    C_STATE,
    C_WAVE,
    SIM_COLUMNS,
    BatchSimulator,
    advance_vehicle,
    compile_twice,
)
from ..threads import parallel_kernel_useful
from ..trajectories import (
    DS_M,
    HOVER_SPEED_M_S,
    R_PSI,
    R_X,
    R_Y,
    SEEDED_TRAJECTORIES,
    check_trajectory_name,
    make_trajectory,
)

ACTION_MODES = ("rudder", "rudder_thrust")
REFERENCE_TIMINGS = ("hull", "clock")
SCENARIOS = ("paper",)
INFO_KEYS: tuple[str, ...] = ("tracking_error", "cross_track_error", "along_track_error", "heading_error",
                              "rudder_angle", "wave_elevation", "speed", "thrust_fraction")
(I_TRACK, I_CROSS, I_ALONG, I_HEAD, I_ALPHA, I_ELEV, I_SPEED, I_THRUST,
 I_X, I_Y, I_Z, I_PHI, I_THETA, I_PSI, I_REFX, I_REFY, I_TIME, I_STATUS, N_INFO) = range(19)
INITIAL_STATE_KEYS = ("along_track_m", "cross_track_m", "heading_error_rad", "speed_m_s")


@dataclass(frozen=True)
class RewardWeights:
    """r = precision * exp(-e / scale_m) + distance * (1 - min(e, max_distance) / max_distance)
    - effort * (alpha / alpha_max)^2 - rate * (d_alpha / (rate_max dt))^2, e = tracking error (m).

    Two tracking terms, so the reward keeps a slope at every error: the exponential one is
    steep at centimetre to decimetre errors (precision once converged: slope precision / scale_m
    per m at e = 0), the linear one keeps a constant slope over the whole convergence phase, up
    to ``max_distance`` (a Gaussian alone is flat beyond ~3x its scale). The tracking part is in
    [0, precision + distance]; with the default weights the whole reward stays positive while
    e < ~43 m (the penalties are at most 0.07), so ending an episode early does not pay there.
    Chosen (0.3.0) so that returns rank the classical controllers as their RMS errors do
    (``tests/asv_gym/test_reward_ranking.py``; the numbers are in the README).
    """

    precision: float = 0.5
    scale_m: float = 0.5
    distance: float = 0.5
    effort: float = 0.02
    rate: float = 0.05

    def __post_init__(self) -> None:
        for name in ("precision", "scale_m", "distance", "effort", "rate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0.0 \
                    or (name == "scale_m" and v == 0.0):
                raise ValueError(f"RewardWeights.{name} = {v!r} must be a finite number "
                                 f"{'> 0' if name == 'scale_m' else '>= 0'}")


@dataclass(frozen=True)
class TrackingConfig:
    """Resolved constructor arguments of the env (see ``ASVTrackingEnv``)."""

    sea_state: tuple[int | str, ...] = (3,)
    trajectory: tuple[str, ...] = ("line",)
    action_mode: str = "rudder"
    control_dt: float = 0.1
    physics_dt: float = 0.05
    episode_s: float = 120.0
    cruise_thrust: float = 0.5
    max_distance_m: float = 50.0
    n_preview: int = 5
    preview_dt_s: float = 2.0
    wave_direction_rad: float | None = None
    reference_timing: str = "hull"
    wave_model: str = "spectral"
    n_wave_components: int = 32
    wave_spreading_s: float = DEFAULT_SPREADING_S
    current_m_s: tuple[float, float] = (0.0, 0.0)
    current_direction_rad: float | None = None
    wind_m_s: tuple[float, float] = (0.0, 0.0)
    wind_direction_rad: float | None = None
    actuator_faults: tuple[tuple[str, tuple[float, float]], ...] = ()
    sensors: Any = None  # a SensorConfig, or None for the ideal (exact-state) observation
    observation_memory: str | None = None  # None or "integral" (observation.py)
    wind_from_sea: bool = False  # wind speed and direction follow each episode's sea (conditions)
    params: KayakParams = field(default_factory=KayakParams)
    reward: RewardWeights = field(default_factory=RewardWeights)

    @property
    def episode_steps(self) -> int:
        return int(round(self.episode_s / self.control_dt))

    @property
    def reference_speed_m_s(self) -> float:
        """Calm-water straight-line speed of the hull at the cruise thrust."""
        return self.params.steady_speed_m_s(self.cruise_thrust)


def _as_tuple(x: Any) -> tuple:
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


MAX_PHYSICS_DT_S = 0.05  # RK4 stability and wave sampling (asv_gym/physics/simulator.py)
# initial_state ranges: offsets within max_distance_m (checked separately); a heading error is
# an angle; the speed from rest to about twice the full-thrust calm-water speed (2.19 m/s)
INITIAL_HEADING_RANGE_RAD = (-math.pi, math.pi)
INITIAL_SPEED_RANGE_M_S = (0.0, 5.0)


def check_real(name: str, v: Any) -> float:
    """``v`` as a float; bools, strings and other non-numbers raise TypeError naming ``name``."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} = {v!r} must be a real number, not {type(v).__name__}")
    return float(v)


def check_range(name: str, v: Any, lo: float, hi: float, unit: str = "") -> float:
    """``check_real`` and finite within [lo, hi] (ValueError naming the value given and the range)."""
    x = check_real(name, v)
    if not (math.isfinite(x) and lo <= x <= hi):
        raise ValueError(f"{name} = {v!r}{unit} must be in [{lo}, {hi}]")
    return x


def canonical_sea_state(sea_state: Any) -> int | str:
    """The one rule for ``sea_state`` values: a WMO code 0-6 as an int (numpy ints too), as an
    integral float (``3.0``, as YAML or JSON may give it) or as its string (``"3"``, as a CLI
    gives it), or a preset name (``"paper"``, ``"paper_consistent"``). Returns the int code or
    the name; anything else raises ValueError (bools, ``3.5``, unknown names) or TypeError."""
    if isinstance(sea_state, (float, np.floating)):
        if not (math.isfinite(sea_state) and float(sea_state).is_integer()):
            raise ValueError(f"unknown sea state {sea_state!r}; valid: WMO codes 0-6 (integral floats too) or "
                             "'paper', 'paper_consistent'")
        sea_state = int(sea_state)
    if not isinstance(sea_state, (int, np.integer, str, bool, np.bool_)):
        raise TypeError(f"sea_state {sea_state!r} must be a WMO code 0-6 or a preset name, "
                        f"not {type(sea_state).__name__}")
    get_sea_state(sea_state)  # bools and unknown codes or names: ValueError
    if isinstance(sea_state, str):
        return int(sea_state) if sea_state.isdigit() else sea_state
    return int(sea_state)


def make_config(sea_state: Any = 3, trajectory: Any = "line", action_mode: str = "rudder",
                control_dt: float = 0.1, physics_dt: float = 0.05, episode_s: float = 120.0,
                cruise_thrust: float = 0.5, max_distance_m: float = 50.0, n_preview: int = 5,
                preview_dt_s: float = 2.0, wave_direction_rad: float | None = None,
                params: KayakParams | None = None, reward: RewardWeights | None = None,
                reference_timing: str | None = None, wave_model: str = "spectral", n_wave_components: int = 32,
                wave_spreading_s: float | None = DEFAULT_SPREADING_S, current_m_s: Any = 0.0,
                current_direction_rad: float | None = None, wind_m_s: Any = 0.0,
                wind_direction_rad: float | None = None, actuator_faults: dict | None = None,
                sensors: Any = "ideal", conditions: str | None = None,
                observation_memory: str | None = None) -> TrackingConfig:
    """Validate the env's keyword arguments: a bad value raises ValueError naming it, a wrong
    type (a bool or string for a number, a dict for ``params``) TypeError.

    ``reference_timing`` None picks "hull" for ``action_mode="rudder"`` and "clock" otherwise.
    ``wave_spreading_s`` None is a long-crested sea (s = inf). ``current_m_s`` and ``wind_m_s``:
    a speed or a (low, high) range drawn per episode; their directions None are drawn per episode.
    ``actuator_faults``: None or a dict with keys of ``ACTUATOR_FAULTS``, each a value or a
    (low, high) range drawn per episode. ``sensors``: a preset of ``asv_gym.sensors`` ("ideal",
    "paper", "rtk") or a ``SensorConfig``. ``conditions``: a preset of ``CONDITIONS``; it sets
    those of ``sensors``, ``current_m_s`` and ``wind_m_s`` that are left at their defaults.
    ``observation_memory``: None or "integral" (a leaky cross-track error integral appended to
    the observation, ``asv_gym.observation``).
    """
    if observation_memory not in OBSERVATION_MEMORIES:
        raise ValueError(f"unknown observation_memory {observation_memory!r}; valid: "
                         f"{', '.join(map(repr, OBSERVATION_MEMORIES))}")
    if conditions is not None:
        if not isinstance(conditions, str) or conditions not in CONDITIONS:
            raise ValueError(f"unknown conditions {conditions!r}; valid: {', '.join(map(repr, CONDITIONS))}")
        preset = CONDITIONS[conditions]
        if isinstance(sensors, str) and sensors == "ideal":
            sensors = preset.get("sensors", sensors)
        if not isinstance(current_m_s, (list, tuple)) and current_m_s == 0.0:
            current_m_s = preset.get("current_m_s", current_m_s)
        if not isinstance(wind_m_s, (list, tuple)) and wind_m_s == 0.0:
            wind_m_s = preset.get("wind_m_s", wind_m_s)
    seas = _as_tuple(sea_state)
    if not seas:
        raise ValueError("sea_state: empty list; give a WMO code 0-6, 'paper' or 'paper_consistent'")
    seas = tuple(canonical_sea_state(s) for s in seas)
    trajs = _as_tuple(trajectory)
    if not trajs:
        raise ValueError("trajectory: empty list")
    for t in trajs:
        if not isinstance(t, str):
            raise TypeError(f"trajectory {t!r} must be a name (str), not {type(t).__name__}")
        check_trajectory_name(t)
    if action_mode not in ACTION_MODES:
        raise ValueError(f"unknown action_mode {action_mode!r}; valid: {', '.join(ACTION_MODES)}")
    for name, v, lo, hi in (("control_dt", control_dt, 1e-3, 1.0), ("episode_s", episode_s, 1.0, 3600.0),
                            ("cruise_thrust", cruise_thrust, 0.05, 1.0), ("max_distance_m", max_distance_m, 1.0, 1e3),
                            ("preview_dt_s", preview_dt_s, 0.1, 30.0)):
        check_range(name, v, lo, hi)
    if isinstance(n_preview, (bool, np.bool_)) or not isinstance(n_preview, (int, np.integer, float, np.floating)):
        raise TypeError(f"n_preview = {n_preview!r} must be an integer in [0, 20], not {type(n_preview).__name__}")
    if not (isinstance(n_preview, (int, np.integer)) and 0 <= n_preview <= 20):
        raise ValueError(f"n_preview = {n_preview!r} must be an integer in [0, 20]")
    h = check_real("physics_dt", physics_dt)
    if not (math.isfinite(h) and 0.0 < h <= MAX_PHYSICS_DT_S):
        raise ValueError(f"physics_dt = {physics_dt!r} s must be in (0, {MAX_PHYSICS_DT_S}]")
    wave_direction_rad = check_wave_direction(wave_direction_rad)
    if params is not None and not isinstance(params, KayakParams):
        raise TypeError(f"params must be a KayakParams, got {type(params).__name__}")
    if reward is not None and not isinstance(reward, RewardWeights):
        raise TypeError(f"reward must be a RewardWeights, got {type(reward).__name__}")
    if reference_timing is None:
        reference_timing = "hull" if action_mode == "rudder" else "clock"
    if reference_timing not in REFERENCE_TIMINGS:
        raise ValueError(f"unknown reference_timing {reference_timing!r}; valid: {', '.join(REFERENCE_TIMINGS)}")
    if wave_model not in WAVE_MODELS:
        raise ValueError(f"unknown wave_model {wave_model!r}; valid: {', '.join(map(repr, WAVE_MODELS))}")
    if isinstance(n_wave_components, (bool, np.bool_)) or not isinstance(n_wave_components, (int, np.integer)) \
            or not 1 <= n_wave_components <= 512:
        raise ValueError(f"n_wave_components = {n_wave_components!r} must be an integer in [1, 512]")
    spreading = math.inf if wave_spreading_s is None else wave_spreading_s
    if isinstance(spreading, (bool, np.bool_)) or not isinstance(spreading, (int, float)) or not spreading >= 1.0:
        raise ValueError(f"wave_spreading_s = {wave_spreading_s!r} must be a number >= 1 (cos-2s exponent) "
                         "or None (long-crested)")
    current = check_speed_range("current_m_s", current_m_s, MAX_CURRENT_M_S)
    wind = (0.0, 0.0) if isinstance(wind_m_s, str) else check_speed_range("wind_m_s", wind_m_s, MAX_WIND_M_S)
    current_direction_rad = check_wave_direction(current_direction_rad, "current_direction_rad")
    wind_direction_rad = check_wave_direction(wind_direction_rad, "wind_direction_rad")
    faults = check_actuator_faults(actuator_faults)
    wind_from_sea = isinstance(wind_m_s, str)
    if wind_from_sea and wind_m_s != "sea":
        raise ValueError(f"wind_m_s = {wind_m_s!r}: a speed, a (low, high) range or 'sea' (from the sea state)")
    from ..sensors import SENSOR_PRESETS, get_sensor_config

    sensor_cfg = get_sensor_config(sensors)
    sensor_cfg = None if sensor_cfg == SENSOR_PRESETS["ideal"] else sensor_cfg
    physics_dt = min(h, float(control_dt))  # a physics step never longer than the control step
    return TrackingConfig(
        sea_state=seas, trajectory=trajs, action_mode=action_mode, control_dt=float(control_dt),
        physics_dt=float(physics_dt), episode_s=float(episode_s), cruise_thrust=float(cruise_thrust),
        max_distance_m=float(max_distance_m), n_preview=int(n_preview), preview_dt_s=float(preview_dt_s),
        wave_direction_rad=wave_direction_rad, reference_timing=reference_timing, wave_model=wave_model,
        n_wave_components=int(n_wave_components), wave_spreading_s=float(spreading), current_m_s=current,
        current_direction_rad=current_direction_rad, wind_m_s=wind, wind_direction_rad=wind_direction_rad,
        actuator_faults=faults, sensors=sensor_cfg, wind_from_sea=wind_from_sea,
        observation_memory=observation_memory,
        params=params if params is not None else KayakParams(),
        reward=reward if reward is not None else RewardWeights())


MAX_CURRENT_M_S = 3.0  # beyond the kayak's 2.2 m/s top speed: it could not hold any path
MAX_WIND_M_S = 30.0  # storm force; the windage model is for a hull that is still afloat


def check_speed_range(name: str, v: Any, hi: float) -> tuple[float, float]:
    """A speed (m/s) or a (low, high) range, each finite in [0, hi], low <= high."""
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise ValueError(f"{name} = {v!r} must be a speed or a (low, high) pair in [0, {hi}] m/s")
        lo_, hi_ = (check_range(f"{name}[{k}]", x, 0.0, hi, " m/s") for k, x in enumerate(v))
        if lo_ > hi_:
            raise ValueError(f"{name} = {v!r}: low {lo_} > high {hi_}; give (low, high) with low <= high")
        return lo_, hi_
    x = check_range(name, v, 0.0, hi, " m/s")
    return x, x


# named conditions: env kwargs a user gets with ``conditions=NAME`` (those left at their defaults)
CONDITIONS: dict[str, dict[str, Any]] = {
    "ideal": {},
    # the paper's platform at sea (sec. II): NEO-7 GPS, HMC5883L compass, MPU-6050-class gyro, a coastal
    # current of 0.1-0.3 m/s, the wind of a fully developed sea (``wind_m_s="sea"``)
    "paper_platform": {"sensors": "paper", "current_m_s": (0.1, 0.3), "wind_m_s": "sea"},
}
# actuator faults: (valid range, unit); a steering offset of either sign, a deadband, a thrust loss
ACTUATOR_FAULTS: dict[str, tuple[float, float, str]] = {
    "steering_offset_rad": (-0.2, 0.2, " rad"), "deadband_rad": (0.0, 0.1, " rad"), "thrust_loss": (0.0, 0.9, "")}


def check_actuator_faults(v: Any) -> tuple[tuple[str, tuple[float, float]], ...]:
    """None or {name: value or (low, high)} with names of ACTUATOR_FAULTS, each within its range."""
    if v is None:
        return ()
    if not isinstance(v, dict):
        raise TypeError(f"actuator_faults must be a dict with keys {', '.join(ACTUATOR_FAULTS)} or None, "
                        f"not {type(v).__name__}")
    bad = set(v) - set(ACTUATOR_FAULTS)
    if bad:
        raise ValueError(f"unknown actuator_faults key(s) {sorted(bad, key=str)}; valid: {', '.join(ACTUATOR_FAULTS)}")
    out = []
    for k in ACTUATOR_FAULTS:
        if k not in v:
            continue
        lo, hi, unit = ACTUATOR_FAULTS[k]
        x = v[k]
        pair = tuple(x) if isinstance(x, (list, tuple)) else (x, x)
        if len(pair) != 2:
            raise ValueError(f"actuator_faults[{k!r}] = {x!r} must be a value or a (low, high) pair in [{lo}, {hi}]")
        a, b = (check_range(f"actuator_faults[{k!r}]", y, lo, hi, unit) for y in pair)
        if a > b:
            raise ValueError(f"actuator_faults[{k!r}] = {x!r}: low {a} > high {b}")
        out.append((k, (a, b)))
    return tuple(out)


def check_wave_direction(v: Any, name: str = "wave_direction_rad") -> float | None:
    """None (drawn per episode) or a finite angle in rad, as the constructor and ``reset`` take it."""
    if v is None:
        return None
    x = check_real(name, v)
    if not math.isfinite(x):
        raise ValueError(f"{name} = {v!r} must be finite or None (random)")
    return x


def check_initial_state(user: Any, max_distance_m: float) -> dict[str, float]:
    """``reset(options={"initial_state": ...})``: known keys, real numbers, each within its range."""
    if not isinstance(user, dict):
        raise TypeError(f"initial_state must be a dict with keys {', '.join(INITIAL_STATE_KEYS)}, "
                        f"not {type(user).__name__}")
    bad = set(user) - set(INITIAL_STATE_KEYS)
    if bad:
        raise ValueError(f"unknown initial_state key(s) {sorted(bad, key=str)}; valid: {', '.join(INITIAL_STATE_KEYS)}")
    out = {}
    within = f" m (must be within max_distance_m = {max_distance_m})"
    ranges = {"along_track_m": (-max_distance_m, max_distance_m, within),
              "cross_track_m": (-max_distance_m, max_distance_m, within),
              "heading_error_rad": (*INITIAL_HEADING_RANGE_RAD, " rad"),
              "speed_m_s": (*INITIAL_SPEED_RANGE_M_S, " m/s")}
    for k, v in user.items():
        x = check_real(f"initial_state[{k!r}]", v)
        if not math.isfinite(x):
            raise ValueError(f"initial_state[{k!r}] = {v!r} must be finite")
        lo, hi, unit = ranges[k]
        # offsets: strictly inside, the hull would start terminated on the boundary
        inside = lo < x < hi if k in ("along_track_m", "cross_track_m") else lo <= x <= hi
        if not inside:
            brackets = f"({lo:g}, {hi:g})" if k in ("along_track_m", "cross_track_m") else f"[{lo:g}, {hi:g}]"
            raise ValueError(f"initial_state[{k!r}] = {v!r} must be in {brackets}{unit}")
        out[k] = x
    return out


@njit(cache=True, error_model="numpy")
def _ref_at(ref, i, s, ds):
    """Linear interpolation of vehicle i's reference table at arc length s.

    Before the start (s < 0, a hull that starts behind the path's origin under hull timing)
    the path continues straight back along its initial heading, so the reference point is
    the hull's projection there too; past the end it stays at the last point.
    """
    if s < 0.0:
        p0 = ref[i, 0, 2]
        return ref[i, 0, 0] + s * math.cos(p0), ref[i, 0, 1] + s * math.sin(p0), p0, 0.0
    n = ref.shape[1]
    f = s / ds
    j = int(f)
    if j >= n - 1:
        j = n - 2
        f = float(n - 1)
    if j < 0:
        j = 0
        f = 0.0
    a = f - j
    b = 1.0 - a
    return (b * ref[i, j, 0] + a * ref[i, j + 1, 0], b * ref[i, j, 1] + a * ref[i, j + 1, 1],
            b * ref[i, j, 2] + a * ref[i, j + 1, 2], b * ref[i, j, 3] + a * ref[i, j + 1, 3])


# per-vehicle env columns of the simulator buffer, after SIM_COLUMNS
E_REF_SPEED, E_TIME, E_PREV_ALPHA, E_REWARD, E_ARC = range(SIM_COLUMNS, SIM_COLUMNS + 5)
E_INFO = SIM_COLUMNS + 5
ENV_COLUMNS = 5 + N_INFO
# env constants appended to the packed physics parameters
(K_DS, K_NPREV, K_PREV_DT, K_MAXDIST, K_AMAX, K_RATE_DT, K_WSCALE, K_WDIST, K_WEFFORT, K_WRATE, K_DT, K_H,
 K_NSUB, K_TIMING, K_WPREC, N_K) = range(N_PARAMS, N_PARAMS + 16)


@njit(cache=True, error_model="numpy")
def observe_vehicle(i, buf, status, terminated, obs, ref, consts) -> None:
    """Observation, info columns, reward and termination of vehicle i (layout: observation.py)."""
    row = buf[i]
    st = row[C_STATE:C_STATE + 12]
    act = row[C_ACT:C_ACT + 2]
    ds = consts[K_DS]
    n_preview = int(consts[K_NPREV])
    max_dist = consts[K_MAXDIST]
    x, y, psi = st[0], st[1], st[5]
    ref_speed = row[E_REF_SPEED]
    s = row[E_ARC]
    rx, ry, rpsi, rk = _ref_at(ref, i, s, ds)
    dx, dy = x - rx, y - ry
    c, sn = math.cos(rpsi), math.sin(rpsi)
    along = c * dx + sn * dy
    cross = -sn * dx + c * dy
    track = math.sqrt(dx * dx + dy * dy)
    he = wrap_angle_rad(psi - rpsi)
    o = obs[i]
    o[O_ALONG] = along
    o[O_CROSS] = cross
    o[O_HEADING] = he
    o[O_U], o[O_V], o[O_W] = st[6], st[7], st[8]
    o[O_P], o[O_Q], o[O_R] = st[9], st[10], st[11]
    o[O_ROLL], o[O_PITCH] = st[3], st[4]
    o[O_ALPHA] = act[0]
    o[O_THRUST] = act[1]
    o[O_REF_SPEED] = ref_speed
    o[O_REF_KAPPA] = rk
    cp, sp = math.cos(psi), math.sin(psi)
    for j in range(n_preview):
        px, py, _, _ = _ref_at(ref, i, s + ref_speed * consts[K_PREV_DT] * (j + 1), ds)
        ex, ey = px - x, py - y
        o[N_BASE_OBS + 2 * j] = cp * ex + sp * ey
        o[N_BASE_OBS + 2 * j + 1] = -sp * ex + cp * ey
    d = o.shape[0]
    for k in range(d):
        v = o[k]
        lo, hi = consts[N_K + k], consts[N_K + d + k]
        o[k] = min(hi, max(lo, v if math.isfinite(v) else 0.0))
    # velocity over ground: horizontal part of R_i^b v_b (eq. 2)
    R = rotation_body_to_ned(st[3], st[4], psi)
    u, v, w = st[6], st[7], st[8]
    vn = R[0][0] * u + R[0][1] * v + R[0][2] * w
    ve = R[1][0] * u + R[1][1] * v + R[1][2] * w
    f = row[E_INFO:E_INFO + N_INFO]
    f[I_TRACK], f[I_CROSS], f[I_ALONG], f[I_HEAD] = track, cross, along, he
    f[I_ALPHA], f[I_ELEV], f[I_THRUST] = act[0], row[C_WAVE + W_Z2], act[1]
    f[I_SPEED] = math.sqrt(vn * vn + ve * ve)
    f[I_X], f[I_Y], f[I_Z] = x, y, st[2]
    f[I_PHI], f[I_THETA], f[I_PSI] = st[3], st[4], psi
    f[I_REFX], f[I_REFY] = rx, ry
    f[I_TIME], f[I_STATUS] = row[E_TIME], status[i]
    da = (act[0] - row[E_PREV_ALPHA]) / consts[K_RATE_DT]
    an = act[0] / consts[K_AMAX]
    row[E_REWARD] = (consts[K_WPREC] * math.exp(-track / consts[K_WSCALE])
                     + consts[K_WDIST] * (1.0 - min(track, max_dist) / max_dist)
                     - consts[K_WEFFORT] * an * an - consts[K_WRATE] * da * da)
    terminated[i] = (track > max_dist) or (status[i] != 0)


def _observe_impl(buf, status, terminated, obs, ref, consts):
    for i in prange(buf.shape[0]):
        observe_vehicle(i, buf, status, terminated, obs, ref, consts)


@njit(cache=True, error_model="numpy")
def advance_reference(i, buf, ref, consts) -> None:
    """Move vehicle i's reference point along its path (arc length column E_ARC).

    "clock" timing: s = U t, the time-parameterised reference. "hull" timing: s follows
    the hull's progress: three Newton steps project the hull onto the path near the
    previous point (s <- s + along-track error), and s never decreases, so turning back
    along the path earns nothing.
    """
    row = buf[i]
    if consts[K_TIMING] == 0.0:
        row[E_ARC] = row[E_REF_SPEED] * row[E_TIME]
        return
    ds = consts[K_DS]
    s_max = (ref.shape[1] - 1) * ds
    x, y = row[C_STATE], row[C_STATE + 1]
    s0 = row[E_ARC]
    s = s0
    for _ in range(3):
        rx, ry, rpsi, _k = _ref_at(ref, i, s, ds)
        s = min(s_max, max(s0, s + math.cos(rpsi) * (x - rx) + math.sin(rpsi) * (y - ry)))
    row[E_ARC] = s


def _env_step_impl(buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts):
    """One control step of every vehicle: physics, clock, observation, reward, termination."""
    h = consts[K_H]
    n_sub = int(consts[K_NSUB])
    dt = consts[K_DT]
    P = consts[:N_PARAMS]
    for i in prange(buf.shape[0]):
        buf[i, E_PREV_ALPHA] = buf[i, C_ACT]
        advance_vehicle(i, buf, comp, hx, rng, status, P, h, n_sub, work)
        steps[i] += 1
        buf[i, E_TIME] = steps[i] * dt
        advance_reference(i, buf, ref, consts)
        observe_vehicle(i, buf, status, terminated, obs, ref, consts)


_observe_serial, _observe_parallel = compile_twice(_observe_impl)
_env_step_serial, _env_step_parallel = compile_twice(_env_step_impl)


class TrackingCore:
    """N vehicles with their seas, references and episode clocks.

    Per-vehicle floats live in the simulator's buffer (``E_*`` columns); ``info``,
    ``reward``, ``t``, ``ref_speed`` are views into it.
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
        self.ref = np.zeros((self.n, self.ref_len, 4))
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self.terminated = np.zeros(self.n, dtype=np.bool_)
        w = config.reward
        env_consts = np.zeros(N_K - N_PARAMS)
        env_consts[[K_DS - N_PARAMS, K_NPREV - N_PARAMS, K_PREV_DT - N_PARAMS, K_MAXDIST - N_PARAMS,
                    K_AMAX - N_PARAMS, K_RATE_DT - N_PARAMS, K_WSCALE - N_PARAMS, K_WDIST - N_PARAMS,
                    K_WEFFORT - N_PARAMS, K_WRATE - N_PARAMS, K_DT - N_PARAMS, K_H - N_PARAMS,
                    K_NSUB - N_PARAMS, K_TIMING - N_PARAMS, K_WPREC - N_PARAMS]] = (
            DS_M, config.n_preview, config.preview_dt_s, config.max_distance_m, p.max_steering_angle_rad,
            p.max_steering_rate_rad_s * config.control_dt, w.scale_m, w.distance, w.effort, w.rate,
            config.control_dt, self.sim.physics_dt, self.sim.n_sub, float(config.reference_timing == "hull"),
            w.precision)
        self.consts = np.concatenate([self.sim.packed, env_consts, self.obs_low.astype(np.float64),
                                      self.obs_high.astype(np.float64)])
        parallel = self.sim.parallel and parallel_kernel_useful()  # serial when numba has one thread
        self._step_kernel = _env_step_parallel if parallel else _env_step_serial
        self._observe_kernel = _observe_parallel if parallel else _observe_serial
        self._amax = p.max_steering_angle_rad
        self._u_ref = u_ref
        self._traj_cache: dict[str, Any] = {}
        self._bind_views()
        self.seas: list[SeaRealisation | None] = [None] * self.n
        self.sea_arrays: dict[str, np.ndarray] = {
            "name": np.full(self.n, "", dtype=object), "code": np.zeros(self.n, dtype=np.int64),
            "spectrum": np.full(self.n, "", dtype=object), "hs_m": np.zeros(self.n), "tp_s": np.zeros(self.n),
            "w0_rad_s": np.zeros(self.n), "direction_rad": np.zeros(self.n),
            "wave_model": np.full(self.n, "", dtype=object), "spreading_s": np.zeros(self.n),
            "n_components": np.zeros(self.n, dtype=np.int64), "current_m_s": np.zeros(self.n),
            "current_direction_rad": np.zeros(self.n), "wind_m_s": np.zeros(self.n),
            "wind_direction_rad": np.zeros(self.n), "steering_offset_rad": np.zeros(self.n),
            "deadband_rad": np.zeros(self.n), "thrust_loss": np.zeros(self.n)}
        self.trajectory_names: list[str] = [""] * self.n
        self.suite = self.nav = None
        self.measurements: dict[str, np.ndarray] | None = None
        self.estimate: dict[str, np.ndarray] | None = None
        if config.sensors is not None:
            from ..sensors import NavigationFilter, SensorSuite, estimated_state

            self._estimated_state = estimated_state
            self.suite = SensorSuite(self.n, config.sensors, config.control_dt)
            self.nav = NavigationFilter(self.n, self.suite.config, config.control_dt)
            self._shadow = np.zeros_like(self.sim.buf)
            self._shadow_terminated = np.zeros(self.n, dtype=np.bool_)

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
        self.ref_speed = buf[:, E_REF_SPEED]
        self.t = buf[:, E_TIME]
        self.arc = buf[:, E_ARC]
        self.reward = buf[:, E_REWARD]
        self.info = buf[:, E_INFO:E_INFO + N_INFO]
        self._rows = list(buf) if self.n <= 16 else []  # row views for the single-env fast path
        self._step_args = (buf, sim.comp, sim.hx, sim.rng, sim.status, self.steps, self.terminated, self.obs,
                           self.ref, sim.work, self.consts)

    # ------------------------------------------------------------------ reset
    def reset_vehicle(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        """Draw vehicle i's episode (sea, reference, initial condition) from ``rng``.

        Draw order (fixed, so the single and vector envs agree): sea-state choice,
        trajectory choice, sea realisation, reference, initial condition.
        """
        cfg = self.cfg
        options = dict(options or {})
        unknown = set(options) - {"sea_state", "trajectory", "initial_state", "scenario", "wave_direction_rad"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; valid: 'sea_state', 'trajectory', "
                             "'initial_state', 'scenario', 'wave_direction_rad'")
        sea_choice = (cfg.sea_state[int(rng.integers(len(cfg.sea_state)))]
                      if len(cfg.sea_state) > 1 else cfg.sea_state[0])
        traj_choice = (cfg.trajectory[int(rng.integers(len(cfg.trajectory)))]
                       if len(cfg.trajectory) > 1 else cfg.trajectory[0])
        scenario = options.get("scenario")
        if scenario is not None and scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; valid: {', '.join(SCENARIOS)}")
        sea_name = canonical_sea_state(options["sea_state"]) if "sea_state" in options else sea_choice
        traj_name = check_trajectory_name(options.get("trajectory", "line" if scenario == "paper" else traj_choice))
        direction = (check_wave_direction(options["wave_direction_rad"], 'options["wave_direction_rad"]')
                     if "wave_direction_rad" in options else cfg.wave_direction_rad)
        sea = sample_sea(sea_name, rng, cfg.params, direction, cfg.wave_model, cfg.n_wave_components,
                         cfg.wave_spreading_s)
        traj = self._traj_cache.get(traj_name)
        if traj is None:
            traj = make_trajectory(traj_name, self._u_ref, self.horizon_s, rng, n_samples=self.ref_len)
            if traj_name not in SEEDED_TRAJECTORIES:  # deterministic paths are built once
                self._traj_cache[traj_name] = traj
        draws = rng.uniform(-1.0, 1.0, size=3)
        init = {"along_track_m": 2.0 * draws[0], "cross_track_m": 5.0 * draws[1],
                "heading_error_rad": math.pi / 6 * draws[2], "speed_m_s": self._u_ref}
        if scenario == "paper":
            # paper sec. V.A: zeta(0) = [0, 0, pi/18], chi_1(0) = [0, 10, 0] off the x-axis line
            init.update(along_track_m=0.0, cross_track_m=10.0, heading_error_rad=math.pi / 18)
        user = options.get("initial_state")
        init.update(check_initial_state(user if user is not None else {}, cfg.max_distance_m))
        rx, ry, rpsi = traj.table[0, R_X], traj.table[0, R_Y], traj.table[0, R_PSI]
        c, s = math.cos(rpsi), math.sin(rpsi)
        state = np.zeros(12)
        state[0] = rx + c * init["along_track_m"] - s * init["cross_track_m"]
        state[1] = ry + s * init["along_track_m"] + c * init["cross_track_m"]
        state[5] = wrap_angle_rad(rpsi + init["heading_error_rad"])
        state[6] = init["speed_m_s"]
        self.sim.reset_vehicle(i, sea, state, 0.0, cfg.cruise_thrust)
        self.ref[i] = traj.table
        self.ref_speed[i] = traj.speed_m_s
        self.steps[i] = 0
        self.t[i] = 0.0
        # hull timing: a start behind the origin is absorbed too (the reference point starts
        # at the hull's projection on the path's straight backward extension, see _ref_at)
        self.arc[i] = min(0.0, init["along_track_m"]) if cfg.reference_timing == "hull" else 0.0
        advance_reference(i, self.sim.buf, self.ref, self.consts)
        self.sim.buf[i, E_PREV_ALPHA] = 0.0
        self.seas[i] = sea
        for k, v in sea.info().items():
            self.sea_arrays[k][i] = v
        # current and wind: drawn last, so they leave every earlier draw (and so every episode
        # without them) unchanged; always four uniforms, whatever is configured
        u = rng.uniform(0.0, 1.0, 4)
        (c_lo, c_hi), (w_lo, w_hi) = cfg.current_m_s, cfg.wind_m_s
        env_values = {"current_m_s": c_lo + (c_hi - c_lo) * u[0],
                      "current_direction_rad": (cfg.current_direction_rad if cfg.current_direction_rad is not None
                                                else math.pi * (2.0 * u[1] - 1.0)),
                      "wind_m_s": w_lo + (w_hi - w_lo) * u[2],
                      "wind_direction_rad": (cfg.wind_direction_rad if cfg.wind_direction_rad is not None
                                             else math.pi * (2.0 * u[3] - 1.0))}
        if cfg.wind_from_sea:  # the wind that raised this sea, blowing the way the waves travel
            env_values["wind_m_s"] = wind_of_the_sea(sea.hs_m)
            env_values["wind_direction_rad"] = math.atan2(-math.sin(sea.direction_rad), -math.cos(sea.direction_rad))
        self.sim.set_current_and_wind(i, env_values["current_m_s"], env_values["current_direction_rad"],
                                      env_values["wind_m_s"], env_values["wind_direction_rad"])
        for k, v in env_values.items():
            self.sea_arrays[k][i] = v
        # actuator faults: three more uniforms, last of all
        uf = rng.uniform(0.0, 1.0, 3)
        faults = dict(cfg.actuator_faults)
        drawn = {k: (faults[k][0] + (faults[k][1] - faults[k][0]) * uf[j]) if k in faults else 0.0
                 for j, k in enumerate(ACTUATOR_FAULTS)}
        self.sim.set_actuator_faults(i, drawn["steering_offset_rad"], drawn["deadband_rad"], drawn["thrust_loss"])
        for k, v in drawn.items():
            self.sea_arrays[k][i] = v
        if self.suite is not None:  # sensors draw last of all; the filter starts at the known pose
            self.suite.reset(i, rng)
            self.nav.reset(i, self.sim.state[i].copy())
        self.trajectory_names[i] = traj_name
        if self._integral:  # the memory starts empty (observe() keeps the last entry as it is)
            self.obs[i, -1] = 0.0

    # ------------------------------------------------------------------ step
    def set_actions(self, actions: np.ndarray) -> None:
        """Validated (N, act_dim) actions in [-1, 1] (clipped) -> actuator commands."""
        a = np.clip(actions, -1.0, 1.0)
        cmd = self.sim.command
        cmd[:, 0] = a[:, 0] * self._amax
        if self.act_dim == 2:
            cmd[:, 1] = 0.5 * (a[:, 1] + 1.0)

    def set_action_row(self, i: int, a: list[float]) -> None:
        """One vehicle's validated action (a list of floats), clipped to [-1, 1]."""
        row = self._rows[i]
        row[C_CMD] = min(1.0, max(-1.0, a[0])) * self._amax
        if len(a) == 2:
            row[C_CMD + 1] = 0.5 * (min(1.0, max(-1.0, a[1])) + 1.0)

    def advance(self) -> None:
        """One control step of every vehicle in one compiled call (plus, in sensor mode, the
        measurements, the navigation filter and the observation from its estimate)."""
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
        """Sensor mode: the observation is rebuilt from the navigation filter's estimate, in the
        same layout (``decode_observation`` unchanged); info, reward and termination keep the
        truth from the fused kernel. The reference point is the true state's (hull timing)."""
        self.measurements = self.suite.measure(self.sim.state, self.t)
        self.estimate = self.nav.update(self.measurements)
        sh = self._shadow
        sh[:] = self.sim.buf
        sh[:, C_STATE:C_STATE + 12] = self._estimated_state(self.estimate)
        self._observe_kernel(sh, self.sim.status, self._shadow_terminated, self.obs, self.ref, self.consts)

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
        for k in ("current_m_s", "current_direction_rad", "wind_m_s", "wind_direction_rad", *ACTUATOR_FAULTS):
            info[k] = float(self.sea_arrays[k][i])
        return info

    def step_info(self, i: int) -> dict[str, Any]:
        f = self.info[i].copy()
        v = f.tolist()
        out = {"tracking_error": v[I_TRACK], "cross_track_error": v[I_CROSS], "along_track_error": v[I_ALONG],
               "heading_error": v[I_HEAD], "rudder_angle": v[I_ALPHA], "wave_elevation": v[I_ELEV],
               "speed": v[I_SPEED], "thrust_fraction": v[I_THRUST], "position": f[I_X:I_Z + 1],
               "euler": f[I_PHI:I_PSI + 1], "reference_position": f[I_REFX:I_REFY + 1],
               "time": v[I_TIME], "status": int(v[I_STATUS])}
        if self.measurements is not None:
            out.update(self._sensor_info(i))
        return out

    def _sensor_info(self, i: int | slice) -> dict[str, Any]:
        m, e = self.measurements, self.estimate
        return {"gps_position": m["gps_position"][i].copy(), "compass_heading": np.copy(m["compass_heading"][i]),
                "gyro_rate": m["gyro_rate"][i].copy(), "estimated_position": e["position"][i].copy(),
                "estimated_heading": np.copy(e["heading"][i])}

    def batch_info(self) -> dict[str, Any]:
        f = self.info.copy()
        return {"tracking_error": f[:, I_TRACK], "cross_track_error": f[:, I_CROSS],
                "along_track_error": f[:, I_ALONG], "heading_error": f[:, I_HEAD],
                "rudder_angle": f[:, I_ALPHA], "wave_elevation": f[:, I_ELEV], "speed": f[:, I_SPEED],
                "thrust_fraction": f[:, I_THRUST], "position": f[:, I_X:I_Z + 1], "euler": f[:, I_PHI:I_PSI + 1],
                "reference_position": f[:, I_REFX:I_REFY + 1], "time": f[:, I_TIME],
                "status": self.sim.status.astype(np.int64),
                **(self._sensor_info(slice(None)) if self.measurements is not None else {})}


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


__all__ = ["TrackingCore", "TrackingConfig", "RewardWeights", "make_config", "validate_actions", "ACTION_MODES",
           "INFO_KEYS", "PREVIEW_BOUND_M"]
