"""Sampling-based MPC on the env's own batched simulator: a clairvoyant bound per task (``oracle``)
and its realisable variant (``mppi``).

Algorithm: model predictive path integral control (MPPI; G. Williams, P. Drews, B. Goldfain,
J. M. Rehg, E. A. Theodorou, "Information theoretic MPC for model-based reinforcement learning",
ICRA 2017). Each control step, for each real vehicle:

1. its full episode state is copied (``asv_gym.planning.copy_vehicle``) into K vehicles of a
   planner ``TrackingCore`` (one core of K N vehicles for N real ones, the same config without
   sensors: the planner scores the truth);
2. K action sequences of H control steps are sampled around the mean sequence U, with noise
   that is smoothed along the horizon (AR(1), coefficient ``smoothing``: a kayak's rudder cannot
   use white noise) and clipped to [-1, 1]; sample 0 is U itself;
3. all K N sequences are rolled through the env's compiled step kernel (``set_actions`` +
   ``advance``, the very dynamics, sea and reference the env uses) and scored with the task's
   headline error and the reward's effort terms,
   S = sum_t  w_e e_t^2 + effort (alpha_t / alpha_max)^2 + rate ((alpha_t - alpha_{t-1}) / (rate_max dt))^2
   (e the tracking error in m, ``effort`` / ``rate`` the env's ``RewardWeights``), plus
   ``failure_cost`` per step of a capsized or frozen hull, plus a terminal cost: the error
   extrapolated ``terminal_s`` beyond the horizon at its current rate (``_terminal_cost``);
4. U <- sum_k w_k V_k, w_k proportional to exp(-(S_k - min S) / (temperature (max S - min S))):
   the information-theoretic update with the cost range as its scale, so that one
   ``temperature`` fits calm water and sea state 6 alike (the control-cost term of the paper is
   left out: the effort terms are in S already);
5. the first action of U is applied and U is shifted one step (receding horizon, warm start).

``oracle`` is clairvoyant: the copy carries the episode's exact future (the sea's component
table and noise generator, the current, wind and gust processes, the actuator faults, the
truth where the env has sensors), so its planner predicts the env exactly. It is a reference
for what tracking is achievable on a task, an upper bound for learned and classical
controllers, not a deployable controller. ``mppi`` is the same planner without that knowledge:
its planner vehicles get a sea redrawn every step from another generator of the same sea state
(statistics known, realisation not; mean current, mean wind and fault parameters, which are
episode parameters, stay known; their slow variations restart from zero) and, where the env has
sensors, start from the navigation filter's estimate instead of the true state.

Unlike the observation-only baselines, these policies read the state of the env they were made
with (``make("oracle", env)``): ``predict`` must be called with that env's current observation.
The mean sequences are kept in the object (reset where ``episode_start`` is True); the returned
policy state is None. ``timings`` holds (wall s, vehicles) per call.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from asv_gym.planning import copy_vehicle

from .common import BasePolicy, decode, reference_frame_velocity


def _check(name: str, v: Any, lo: float, hi: float, integer: bool = False, open_lo: bool = False) -> None:
    ok_type = isinstance(v, (int, np.integer)) if integer else isinstance(v, (int, float, np.integer, np.floating))
    if isinstance(v, (bool, np.bool_)) or not ok_type:
        raise ValueError(f"OracleConfig.{name} = {v!r} must be {'an integer' if integer else 'a number'} "
                         f"in {'(' if open_lo else '['}{lo}, {hi}]")
    if not (math.isfinite(v) and (lo < v if open_lo else lo <= v) and v <= hi):
        raise ValueError(f"OracleConfig.{name} = {v!r} must be in {'(' if open_lo else '['}{lo}, {hi}]")


@dataclass(frozen=True)
class OracleConfig:
    """MPPI settings (module docstring). Noise standard deviations are in action units ([-1, 1]).

    The horizon matters more than the sample count: on ``line`` in sea state 3 (2 episodes,
    tracking-error RMS after 15 s) K = 32, 64, 128 gave the same RMS within 10 % at each H, while
    H = 20 gave ~0.43 m, H = 40 ~0.13 m, and H = 10 (1 s, shorter than the hull's inverse response
    to the rudder) lost the line. Hence K = 32, H = 40: the cost of K = 64, H = 20. The study is
    ``python -m eval.oracle_study`` (docs/results.md, "The bound"): at H = 40 doubling K changes
    the bound by < 3 %; H = 80 is 20-30 % worse than H = 40, so H = 40 is a minimum, not a plateau.
    """

    samples: int = 32  # K
    horizon: int = 40  # H, control steps (4 s at the default control_dt)
    temperature: float = 0.02  # of the cost range
    noise_std: float = 0.25  # steering
    thrust_noise_std: float = 0.3  # rudder_thrust mode
    smoothing: float = 0.8  # AR(1) coefficient of the noise along the horizon
    tracking_weight: float = 1.0  # per m^2 of tracking error
    failure_cost: float = 1e4  # per step of a capsized (frozen) planner hull
    terminal_s: float = 1.5  # look-ahead of the terminal cost (0: none)
    seed: int = 0

    def __post_init__(self) -> None:
        _check("samples", self.samples, 2, 4096, integer=True)
        _check("horizon", self.horizon, 1, 400, integer=True)
        _check("temperature", self.temperature, 0.0, 10.0, open_lo=True)
        _check("noise_std", self.noise_std, 0.0, 2.0, open_lo=True)
        _check("thrust_noise_std", self.thrust_noise_std, 0.0, 2.0)
        _check("smoothing", self.smoothing, 0.0, 0.999)
        _check("tracking_weight", self.tracking_weight, 0.0, 1e6)
        _check("failure_cost", self.failure_cost, 0.0, 1e9)
        _check("terminal_s", self.terminal_s, 0.0, 60.0)
        _check("seed", self.seed, 0, 2**63 - 1, integer=True)


def resolve_core(env: Any) -> Any:
    """The ``TrackingCore`` of a single env (wrapped or not) or of the vector env."""
    unwrapped = getattr(env, "unwrapped", None)
    found = [getattr(env, "core", None), getattr(unwrapped, "core", None)]  # wrappers: via unwrapped
    core = next((c for c in found if hasattr(c, "advance") and hasattr(c, "sim")), None)
    if core is None:
        raise TypeError(f"{type(env).__name__} is not an ASVTracking env (no TrackingCore at .core)")
    return core


class OraclePlanner(BasePolicy):
    """Clairvoyant MPPI (module docstring): ``OraclePlanner(env, config=None, **fields)``, fields of
    ``OracleConfig`` given directly override ``config``'s."""

    clairvoyant = True

    def __init__(self, env: Any, config: OracleConfig | None = None, **fields: Any) -> None:
        super().__init__(env)
        bad = set(fields) - {f.name for f in dataclasses.fields(OracleConfig)}
        if bad:
            raise TypeError(f"unknown OracleConfig field(s) {sorted(bad)}")
        self.cfg = dataclasses.replace(config or OracleConfig(), **fields)
        self.core = resolve_core(env)
        self.rng = np.random.default_rng(self.cfg.seed)
        p = self.config.params
        self._amax = p.max_steering_angle_rad
        self._rate_step = p.max_steering_rate_rad_s * self.dt
        w = self.config.reward
        self._w = (float(self.cfg.tracking_weight), float(w.effort), float(w.rate))
        # the nominal action: straight rudder, the cruise thrust
        self._nominal = np.zeros(self.act_dim)
        if self.act_dim == 2:
            self._nominal[1] = 2.0 * self.config.cruise_thrust - 1.0
        self._std = np.array([self.cfg.noise_std, self.cfg.thrust_noise_std][:self.act_dim])
        self._planner: Any = None
        self.mean: np.ndarray | None = None  # (N, H, act_dim) warm-started mean sequences
        self.timings: list[tuple[float, int]] = []

    # ------------------------------------------------------------------ planner core
    def _planner_core(self) -> Any:
        n, k = self.core.n, self.cfg.samples
        if self._planner is None or self._planner.n != n * k:
            cfg = dataclasses.replace(self.config, sensors=None)  # the planner scores the truth
            self._planner = type(self.core)(n * k, cfg)
        return self._planner

    def _load(self, planner: Any) -> None:
        """Every real vehicle i into planner vehicles i K ... (i + 1) K - 1."""
        k = self.cfg.samples
        for i in range(self.core.n):
            copy_vehicle(self.core, i, np.arange(i * k, (i + 1) * k), planner, strict=False)

    # ------------------------------------------------------------------ MPPI
    def _noise(self, n: int) -> np.ndarray:
        k, h, a = self.cfg.samples, self.cfg.horizon, self.act_dim
        white = self.rng.standard_normal((n, k, h, a)) * self._std
        beta = self.cfg.smoothing
        eps = np.empty_like(white)
        eps[:, :, 0] = white[:, :, 0]
        gain = math.sqrt(1.0 - beta * beta)  # keeps the stationary std at noise_std
        for t in range(1, h):
            eps[:, :, t] = beta * eps[:, :, t - 1] + gain * white[:, :, t]
        eps[:, 0] = 0.0  # sample 0: the mean sequence itself
        return eps

    def plan(self) -> np.ndarray:
        """One MPPI iteration for every real vehicle from its current state: the (N, act_dim)
        actions to apply now (the mean sequences are updated and shifted)."""
        n, k, h = self.core.n, self.cfg.samples, self.cfg.horizon
        if self.mean is None or self.mean.shape[0] != n:
            self.mean = np.broadcast_to(self._nominal, (n, h, self.act_dim)).copy()
        planner = self._planner_core()
        self._load(planner)
        seqs = np.clip(self.mean[:, None] + self._noise(n), -1.0, 1.0)  # (N, K, H, A)
        flat = seqs.reshape(n * k, h, self.act_dim)
        w_e, w_effort, w_rate = self._w
        cost = np.zeros(n * k)
        prev = planner.batch_info()["rudder_angle"]
        for t in range(h):
            planner.set_actions(flat[:, t])
            planner.advance()
            info = planner.batch_info()
            e, alpha = info["tracking_error"], info["rudder_angle"]
            cost += (w_e * e * e + w_effort * (alpha / self._amax) ** 2
                     + w_rate * ((alpha - prev) / self._rate_step) ** 2)
            cost[info["status"] != 0] += self.cfg.failure_cost
            prev = alpha
        if self.cfg.terminal_s > 0.0:
            cost += self._terminal_cost(planner)
        s = cost.reshape(n, k)
        lo = s.min(axis=1, keepdims=True)
        spread = np.maximum(s.max(axis=1, keepdims=True) - lo, 1e-12)
        wts = np.exp(-(s - lo) / (self.cfg.temperature * spread))
        wts /= wts.sum(axis=1, keepdims=True)
        new = np.einsum("nk,nkha->nha", wts, seqs)
        act = new[:, 0].copy()
        self.mean[:, :-1] = new[:, 1:]  # receding horizon: shift, repeat the last action
        self.mean[:, -1] = new[:, -1]
        return act

    def _terminal_cost(self, planner: Any) -> np.ndarray:
        """What the horizon cannot see: the error at the end of the horizon extrapolated over
        ``terminal_s`` at its current rate (reference-frame kinematics of the planner's own
        observation), counted for every control step of ``terminal_s``. Without it a 2 s horizon
        steers the wrong way: the stern thruster's side force first pushes the hull toward the
        path when it turns away from it (non-minimum phase), and the turn shows only later."""
        d, _ = decode(planner.obs)
        along_dot, cross_dot = reference_frame_velocity(d)
        tau = self.cfg.terminal_s
        e2 = (d["along_track_error"] + tau * along_dot) ** 2 + (d["cross_track_error"] + tau * cross_dot) ** 2
        return self._w[0] * (tau / self.dt) * e2

    def reset_plan(self, mask: Any = None) -> None:
        """Forget the warm start of the vehicles in ``mask`` (all by default)."""
        if self.mean is None:
            return
        m = np.ones(self.mean.shape[0], dtype=bool) if mask is None else np.asarray(mask, dtype=bool).reshape(-1)
        self.mean[np.broadcast_to(m, (self.mean.shape[0],))] = self._nominal

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """Actions for the current state of the env this policy was made with; ``observation``
        (its current observation, (d,) or (N, d)) only fixes the batch shape."""
        t0 = time.perf_counter()
        o = np.asarray(observation)
        n = self.core.n
        single = o.ndim == 1
        if (single and n != 1) or (not single and o.shape[0] != n):
            raise ValueError(f"{type(self).__name__} plans for the env it was made with ({n} vehicle(s)); "
                             f"got observations of shape {o.shape}")
        if episode_start is not None:
            self.reset_plan(episode_start)
        act = self.plan().astype(np.float32)
        self.timings.append((time.perf_counter() - t0, n))
        return (act[0] if single else act), None


class MPPIPlanner(OraclePlanner):
    """The realisable variant (module docstring): a redrawn sea of the same sea state each step,
    and the navigation estimate as the start state where the env has sensors."""

    clairvoyant = False

    def __init__(self, env: Any, config: OracleConfig | None = None, **fields: Any) -> None:
        super().__init__(env, config, **fields)
        # the planner's seas: another generator than the env's (seeded apart from the noise's)
        self.sea_rng = np.random.default_rng([self.cfg.seed, 1])

    def _load(self, planner: Any) -> None:
        from asv_gym.physics import sample_sea

        core, k, cfg = self.core, self.cfg.samples, self.config
        est = None
        if core.estimate is not None:
            from asv_gym.sensors import estimated_state

            est = estimated_state(core.estimate)
        sim = planner.sim
        for i in range(core.n):
            j = i * k
            copy_vehicle(core, i, j, planner, strict=False)
            if est is not None:
                sim.state[j] = est[i]
            real = core.seas[i]
            if real is not None:
                sea = sample_sea(real.name, self.sea_rng, cfg.params, real.direction_rad, real.wave_model,
                                 cfg.n_wave_components, real.spreading_s)
                x, act, cmd = sim.state[j].copy(), sim.actuator[j].copy(), sim.command[j].copy()
                # the hull's own memory (v2: radiation states, the seakeeping frame) is the real vehicle's:
                # a reset would zero it, so it is put back with the state
                memory = sim.radiation_memory[j].copy(), sim.mean_position[j].copy()
                sim.reset_vehicle(j, sea, x, float(act[0]), float(act[1]))
                ep = {key: float(core.sea_arrays[key][i]) for key in (
                    "current_m_s", "current_direction_rad", "wind_m_s", "wind_direction_rad",
                    "steering_offset_rad", "deadband_rad", "thrust_loss")}
                sim.set_current_and_wind(j, ep["current_m_s"], ep["current_direction_rad"], ep["wind_m_s"],
                                         ep["wind_direction_rad"])
                sim.set_actuator_faults(j, ep["steering_offset_rad"], ep["deadband_rad"], ep["thrust_loss"])
                # those resets move the hull onto the new sea's surface: keep the known state
                sim.state[j], sim.actuator[j], sim.command[j] = x, act, cmd
                sim.radiation_memory[j], sim.mean_position[j] = memory
                planner.seas[j] = sea
            copy_vehicle(planner, j, np.arange(j + 1, j + k))


__all__ = ["OracleConfig", "OraclePlanner", "MPPIPlanner", "resolve_core"]
