"""The env's arguments, declared once (``ARGUMENTS``), their validation and presets.

Each ``Argument`` gives the user-facing name, type, default, a one-line description and the
valid values; the envs' signatures, ``make_config`` and ``TrackingConfig`` (the frozen, resolved
values) are built from the tuple, and ``ASVTrackingEnv``'s Arguments table is generated from it.
Where the resolved value differs from the argument (``reference_timing=None`` resolves by
``action_mode``, ``sensors="ideal"`` to None, a ``current_m_s`` speed to a (low, high) range,
``wave_spreading_s=None`` to inf), ``stored`` gives the config field's type and default;
``conditions`` is applied by ``make_config`` and not stored.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field, make_dataclass
from typing import Any

import numpy as np

from ..observation import OBSERVATION_MEMORIES
from ..physics.params import KayakParams
from ..physics.sea.layout import WAVE_MODELS
from ..physics.sea.spectra import DEFAULT_SPREADING_S
from ..physics.sea.states import get_sea_state
from ..trajectories import check_trajectory_name
from .reward import RewardWeights

ACTION_MODES = ("rudder", "rudder_thrust")
REFERENCE_TIMINGS = ("hull", "clock")
SAME = object()  # Argument.stored: the config field has the argument's type and default


@dataclass(frozen=True)
class Argument:
    """One env argument. ``stored``: SAME, None (not stored) or the config field's (type, default);
    a callable default (``KayakParams``) is a default factory."""

    name: str
    type: str
    default: Any
    description: str
    valid: str
    stored: Any = SAME


ARGUMENTS: tuple[Argument, ...] = (
    Argument("sea_state", "int | str | list", 3, "sea state; a list draws one per episode",
             "WMO code 0-6 (int, integral float or digit string), 'paper', 'paper_consistent'",
             ("tuple[int | str, ...]", (3,))),
    Argument("trajectory", "str | list", "line", "reference path; a list draws one per episode",
             "'line', 'circle', 'lawnmower', 'figure8', 'random', 'hover'", ("tuple[str, ...]", ("line",))),
    Argument("action_mode", "str", "rudder", "steering only (fixed cruise thrust) or steering and thrust",
             "'rudder', 'rudder_thrust'"),
    Argument("control_dt", "float", 0.1, "control step (s)", "[0.001, 1]"),
    Argument("physics_dt", "float", 0.05, "RK4 sub-step (s), at most control_dt", "(0, 0.05]"),
    Argument("episode_s", "float", 120.0, "episode length (s) before truncation", "[1, 3600]"),
    Argument("cruise_thrust", "float", 0.5, "thrust fraction of the reference speed (0.5: 1.68 m/s)", "[0.05, 1]"),
    Argument("max_distance_m", "float", 50.0, "tracking error (m) that terminates the episode", "[1, 1000]"),
    Argument("n_preview", "int", 5, "future reference points in the observation", "integer in [0, 20]"),
    Argument("preview_dt_s", "float", 2.0, "time (s) between preview points", "[0.1, 30]"),
    Argument("wave_direction_rad", "float | None", None, "direction the waves travel toward (rad)",
             "finite; None: drawn per episode"),
    Argument("params", "KayakParams | None", None, "hull, actuator and hydrodynamic parameters",
             "a KayakParams; None: the default hull", ("KayakParams", KayakParams)),
    Argument("reward", "RewardWeights | None", None, "reward weights", "a RewardWeights; None: the defaults",
             ("RewardWeights", RewardWeights)),
    Argument("reference_timing", "str | None", None, "reference point timing law (see Reference timing)",
             "'hull', 'clock'; None: 'hull' for 'rudder', else 'clock'", ("str", "hull")),
    Argument("wave_model", "str", "spectral", "directional spectral sea or the paper's eq. 10",
             "'spectral', 'filter'"),
    Argument("n_wave_components", "int", 32, "harmonic components of the spectral sea", "integer in [1, 512]"),
    Argument("wave_spreading_s", "float | None", DEFAULT_SPREADING_S, "cos-2s spreading exponent",
             ">= 1; None: long-crested", ("float", DEFAULT_SPREADING_S)),
    Argument("current_m_s", "float | tuple", 0.0, "current speed (m/s), or a (low, high) range drawn per episode",
             "[0, 3]", ("tuple[float, float]", (0.0, 0.0))),
    Argument("current_direction_rad", "float | None", None, "direction the current flows toward (rad)",
             "finite; None: drawn per episode"),
    Argument("wind_m_s", "float | tuple | str", 0.0, "wind speed (m/s), a (low, high) range, or that of the sea",
             "[0, 30], 'sea'", ("tuple[float, float]", (0.0, 0.0))),
    Argument("wind_direction_rad", "float | None", None, "direction the wind comes from (rad)",
             "finite; None: drawn per episode"),
    Argument("actuator_faults", "dict | None", None, "faults, each a value or a (low, high) range per episode",
             "steering_offset_rad [-0.2, 0.2], deadband_rad [0, 0.1], thrust_loss [0, 0.9]",
             ("tuple[tuple[str, tuple[float, float]], ...]", ())),
    Argument("sensors", "str | SensorConfig", "ideal", "what the observation is built from",
             "'ideal' (exact state), 'paper', 'rtk' or a SensorConfig", ("Any", None)),
    Argument("conditions", "str | None", None, "preset of sensors, current and wind left at their defaults",
             "'ideal', 'paper_platform'", None),
    Argument("observation_memory", "str | None", None, "extra observation entry",
             "None, 'integral' (leaky cross-track error integral)"),
)
ARGUMENT_NAMES: tuple[str, ...] = tuple(a.name for a in ARGUMENTS)


def _config_field(a: Argument) -> tuple[str, str, Any]:
    kind, default = (a.type, a.default) if a.stored is SAME else a.stored
    return a.name, kind, field(default_factory=default) if callable(default) else field(default=default)


def _episode_steps(self) -> int:
    return int(round(self.episode_s / self.control_dt))


def _reference_speed_m_s(self) -> float:
    """Calm-water straight-line speed of the hull at the cruise thrust."""
    return self.params.steady_speed_m_s(self.cruise_thrust)


# the resolved arguments, plus ``wind_from_sea``: wind speed and direction follow each episode's sea
TrackingConfig = make_dataclass(
    "TrackingConfig", [_config_field(a) for a in ARGUMENTS if a.stored is not None]
    + [("wind_from_sea", "bool", field(default=False))], frozen=True,
    namespace={"__doc__": "Resolved constructor arguments of the env (see ``ASVTrackingEnv``, ``ARGUMENTS``).",
               "episode_steps": property(_episode_steps), "reference_speed_m_s": property(_reference_speed_m_s)})
TrackingConfig.__module__ = __name__  # pickle finds it here (make_dataclass would name its caller's module)


def signature_parameters(overrides: dict[str, tuple[str, Any]] | None = None) -> list[inspect.Parameter]:
    """The schema as keyword-only parameters; ``overrides``: {name: (type, default)} of an env's own."""
    overrides = overrides or {}
    return [inspect.Parameter(a.name, inspect.Parameter.KEYWORD_ONLY, annotation=t, default=d)
            for a in ARGUMENTS for t, d in [overrides.get(a.name, (a.type, a.default))]]


def argument_table(extra: tuple[Argument, ...] = ()) -> str:
    """The gymnasium-style Markdown table of the arguments (and ``extra`` ones of an env)."""
    rows = ["| Parameter | Type | Default | Description |", "|---|---|---|---|"]
    rows += [f"| `{a.name}` | `{a.type.replace('|', chr(92) + '|')}` | `{a.default!r}` | {a.description}; "
             f"valid: {a.valid} |" for a in (*ARGUMENTS, *extra)]  # a | inside a cell is escaped
    return "\n".join(rows)


def _as_tuple(x: Any) -> tuple:
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


MAX_PHYSICS_DT_S = 0.05  # RK4 stability and wave sampling (asv_gym/physics/simulator.py)
MAX_CURRENT_M_S = 3.0  # beyond the kayak's 2.2 m/s top speed: it could not hold any path
MAX_WIND_M_S = 30.0  # storm force; the windage model is for a hull that is still afloat
# initial_state ranges: offsets within max_distance_m (checked separately); a heading error is
# an angle; the speed from rest to about twice the full-thrust calm-water speed (2.19 m/s)
INITIAL_STATE_KEYS = ("along_track_m", "cross_track_m", "heading_error_rad", "speed_m_s")
INITIAL_HEADING_RANGE_RAD = (-math.pi, math.pi)
INITIAL_SPEED_RANGE_M_S = (0.0, 5.0)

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


def check_choice(name: str, v: Any, valid: tuple, quote: bool = True) -> Any:
    """``v`` if it is one of ``valid`` (strings, and None where valid holds it; a numpy string is
    returned as a plain ``str``). A numpy array or another non-string raises TypeError, an
    unknown string ValueError, each naming the value and the valid ones."""
    shown = ", ".join(map(repr, valid)) if quote else ", ".join(map(str, valid))
    if v is None and None in valid:
        return None
    if not isinstance(v, str):
        raise TypeError(f"{name} = {v!r} must be one of {shown}, not {type(v).__name__}")
    if v not in valid:
        raise ValueError(f"unknown {name} {v!r}; valid: {shown}")
    return str(v)


def make_config(**kwargs: Any) -> TrackingConfig:
    """Validate the env's keyword arguments (``ARGUMENTS``; the unnamed take their defaults):
    a bad value raises ValueError naming it, a wrong type (a bool or string for a number, a dict
    for ``params``) or an unknown name TypeError.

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
    unknown = [k for k in kwargs if k not in ARGUMENT_NAMES]
    if unknown:
        raise TypeError(f"unexpected keyword argument {unknown[0]!r}; valid: {', '.join(ARGUMENT_NAMES)}")
    a = {**{x.name: x.default for x in ARGUMENTS}, **kwargs}
    action_mode, control_dt, episode_s, sensors = a["action_mode"], a["control_dt"], a["episode_s"], a["sensors"]
    current_m_s, wind_m_s, n_preview, params, reward = (a["current_m_s"], a["wind_m_s"], a["n_preview"],
                                                        a["params"], a["reward"])
    observation_memory, conditions, wave_model = a["observation_memory"], a["conditions"], a["wave_model"]
    n_wave_components, wave_spreading_s = a["n_wave_components"], a["wave_spreading_s"]
    observation_memory = check_choice("observation_memory", observation_memory, OBSERVATION_MEMORIES)
    if conditions is not None:
        conditions = check_choice("conditions", conditions, tuple(CONDITIONS))
        preset = CONDITIONS[conditions]
        if isinstance(sensors, str) and sensors == "ideal":
            sensors = preset.get("sensors", sensors)
        if not isinstance(current_m_s, (list, tuple)) and current_m_s == 0.0:
            current_m_s = preset.get("current_m_s", current_m_s)
        if not isinstance(wind_m_s, (list, tuple)) and wind_m_s == 0.0:
            wind_m_s = preset.get("wind_m_s", wind_m_s)
    seas = _as_tuple(a["sea_state"])
    if not seas:
        raise ValueError("sea_state: empty list; give a WMO code 0-6, 'paper' or 'paper_consistent'")
    seas = tuple(canonical_sea_state(s) for s in seas)
    trajs = _as_tuple(a["trajectory"])
    if not trajs:
        raise ValueError("trajectory: empty list")
    for t in trajs:
        if not isinstance(t, str):
            raise TypeError(f"trajectory {t!r} must be a name (str), not {type(t).__name__}")
        check_trajectory_name(t)
    action_mode = check_choice("action_mode", action_mode, ACTION_MODES, quote=False)
    for name, lo, hi in (("control_dt", 1e-3, 1.0), ("episode_s", 1.0, 3600.0), ("cruise_thrust", 0.05, 1.0),
                         ("max_distance_m", 1.0, 1e3), ("preview_dt_s", 0.1, 30.0)):
        check_range(name, a[name], lo, hi)
    if isinstance(n_preview, (bool, np.bool_)) or not isinstance(n_preview, (int, np.integer, float, np.floating)):
        raise TypeError(f"n_preview = {n_preview!r} must be an integer in [0, 20], not {type(n_preview).__name__}")
    if not (isinstance(n_preview, (int, np.integer)) and 0 <= n_preview <= 20):
        raise ValueError(f"n_preview = {n_preview!r} must be an integer in [0, 20]")
    h = check_real("physics_dt", a["physics_dt"])
    if not (math.isfinite(h) and 0.0 < h <= MAX_PHYSICS_DT_S):
        raise ValueError(f"physics_dt = {a['physics_dt']!r} s must be in (0, {MAX_PHYSICS_DT_S}]")
    wave_direction_rad = check_wave_direction(a["wave_direction_rad"])
    if params is not None and not isinstance(params, KayakParams):
        raise TypeError(f"params must be a KayakParams, got {type(params).__name__}")
    if reward is not None and not isinstance(reward, RewardWeights):
        raise TypeError(f"reward must be a RewardWeights, got {type(reward).__name__}")
    reference_timing = a["reference_timing"]
    if reference_timing is None:
        reference_timing = "hull" if action_mode == "rudder" else "clock"
    reference_timing = check_choice("reference_timing", reference_timing, REFERENCE_TIMINGS, quote=False)
    wave_model = check_choice("wave_model", wave_model, WAVE_MODELS)
    if isinstance(n_wave_components, (bool, np.bool_)) or not isinstance(n_wave_components, (int, np.integer)) \
            or not 1 <= n_wave_components <= 512:
        raise ValueError(f"n_wave_components = {n_wave_components!r} must be an integer in [1, 512]")
    spreading = math.inf if wave_spreading_s is None else wave_spreading_s
    if isinstance(spreading, (bool, np.bool_)) or not isinstance(spreading, (int, float)) or not spreading >= 1.0:
        raise ValueError(f"wave_spreading_s = {wave_spreading_s!r} must be a number >= 1 (cos-2s exponent) "
                         "or None (long-crested)")
    current = check_speed_range("current_m_s", current_m_s, MAX_CURRENT_M_S)
    wind = (0.0, 0.0) if isinstance(wind_m_s, str) else check_speed_range("wind_m_s", wind_m_s, MAX_WIND_M_S)
    current_direction_rad = check_wave_direction(a["current_direction_rad"], "current_direction_rad")
    wind_direction_rad = check_wave_direction(a["wind_direction_rad"], "wind_direction_rad")
    faults = check_actuator_faults(a["actuator_faults"])
    wind_from_sea = isinstance(wind_m_s, str)
    if wind_from_sea and wind_m_s != "sea":
        raise ValueError(f"wind_m_s = {wind_m_s!r}: a speed, a (low, high) range or 'sea' (from the sea state)")
    from ..sensors import SENSOR_PRESETS, get_sensor_config

    sensor_cfg = get_sensor_config(sensors)
    sensor_cfg = None if sensor_cfg == SENSOR_PRESETS["ideal"] else sensor_cfg
    physics_dt = min(h, float(control_dt))  # a physics step never longer than the control step
    return TrackingConfig(
        sea_state=seas, trajectory=trajs, action_mode=action_mode, control_dt=float(control_dt),
        physics_dt=float(physics_dt), episode_s=float(episode_s), cruise_thrust=float(a["cruise_thrust"]),
        max_distance_m=float(a["max_distance_m"]), n_preview=int(n_preview), preview_dt_s=float(a["preview_dt_s"]),
        wave_direction_rad=wave_direction_rad, reference_timing=reference_timing, wave_model=wave_model,
        n_wave_components=int(n_wave_components), wave_spreading_s=float(spreading), current_m_s=current,
        current_direction_rad=current_direction_rad, wind_m_s=wind, wind_direction_rad=wind_direction_rad,
        actuator_faults=faults, sensors=sensor_cfg, wind_from_sea=wind_from_sea,
        observation_memory=observation_memory,
        params=params if params is not None else KayakParams(),
        reward=reward if reward is not None else RewardWeights())


make_config.__signature__ = inspect.Signature(signature_parameters(), return_annotation="TrackingConfig")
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


def _check_keys(name: str, v: Any, keys: Any, alternative: str = "") -> None:
    """``v`` a dict whose keys are among ``keys`` (TypeError, or ValueError naming the unknown ones)."""
    if not isinstance(v, dict):
        raise TypeError(f"{name} must be a dict with keys {', '.join(keys)}{alternative}, not {type(v).__name__}")
    bad = set(v) - set(keys)
    if bad:
        raise ValueError(f"unknown {name} key(s) {sorted(bad, key=str)}; valid: {', '.join(keys)}")


def check_actuator_faults(v: Any) -> tuple[tuple[str, tuple[float, float]], ...]:
    """None or {name: value or (low, high)} with names of ACTUATOR_FAULTS, each within its range."""
    if v is None:
        return ()
    _check_keys("actuator_faults", v, ACTUATOR_FAULTS, " or None")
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
    _check_keys("initial_state", user, INITIAL_STATE_KEYS)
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
