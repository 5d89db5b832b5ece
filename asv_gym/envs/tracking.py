"""``ASVTracking-v1``: trajectory tracking of a 6-DOF kayak ASV under sea waves."""

from __future__ import annotations

import inspect
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .config import Argument, argument_table, make_config, signature_parameters
from .core import TrackingCore, validate_actions
from .layout import OUT_REWARD, OUT_TERMINATED, OUT_TRUNCATED


class ASVTrackingEnv(gym.Env):
    """
    ## Description

    A 4 m kayak with one vectored electric thruster (the ASV of the Laboratory of Autonomous
    Robotics, Ben-Gurion University of the Negev, in *Trajectory Controller for Autonomous
    Surface Vehicle Under Sea Waves*) must track a time-parameterised reference trajectory
    in seeded sea waves. The physics is a 6-DOF marine model (the paper's eqs. 1-9 plus added
    mass, radiation and viscous damping and hydrostatic restoring from the hull's BEM hydrodynamic database) in a seeded
    directional spectral sea whose first-order loads act on all six degrees of freedom
    (``wave_model="spectral"``, default) or in the paper's second-order wave model (eq. 10,
    ``wave_model="filter"``), compiled with numba and shared with the native vector env
    ``ASVTrackingVectorEnv``. Frame: NED, x north.

    ## Action Space

    ``action_mode="rudder"`` (default, the paper's setting): ``Box(-1, 1, (1,), float32)``,
    the steering (thruster vectoring) angle as a fraction of ``max_steering_angle_rad``
    (35 deg) at the fixed cruise thrust. ``action_mode="rudder_thrust"``:
    ``Box(-1, 1, (2,), float32)``, steering as above and thrust, where -1..1 maps linearly
    to 0..100 % of static thrust (no reverse). The steering actuator is rate limited
    (60 deg/s) and the thrust lags (0.3 s). Out-of-range values are clipped; NaN/inf or a
    wrong shape raise ``ValueError``, bool or non-numeric actions ``TypeError``. A positive
    angle turns the hull to port (the thruster is aft of the CG; paper eq. 9).

    ## Observation Space

    ``Box`` float32 of size 15 + 2 * n_preview with finite bounds (see
    ``asv_gym.observation``): along-/cross-track and heading errors in the reference
    frame, body velocities and rates, roll and pitch, current steering angle and thrust,
    reference speed and curvature, and n_preview future reference points in the hull
    frame. ``asv_gym.decode_observation`` names the fields (single or batched).

    ## Reference timing

    The reference is a path with a timing law. ``reference_timing="clock"`` (default for
    ``"rudder_thrust"``): the reference point moves at the constant reference speed,
    s = U t, a time-parameterised trajectory. ``reference_timing="hull"`` (default for
    ``"rudder"``): the reference point is the hull's projection on the path (found by
    Newton steps from the previous point, never moving backwards). In the paper's
    rudder-only setting the thrust is fixed, so the hull's progress along the path cannot
    be controlled: with clock timing the tracking error would be dominated by the
    along-track lag that waves and turns build up (RMS 4-17 m in sea states 3-5), the same
    for every policy. With hull timing the tracking error is the distance to the path, the
    quantity the rudder controls and the paper's Fig. 6 plots.

    ## Rewards

    With e the tracking error (m, distance to the reference point at time t) and alpha the
    steering angle: ``r = 0.5 exp(-e / 0.5) + 0.5 (1 - min(e, max_distance) / max_distance)
    - 0.02 (alpha / alpha_max)^2 - 0.05 (d_alpha / (rate_max dt))^2`` per step (weights in
    ``RewardWeights``). The exponential term rewards precision at centimetre-to-decimetre
    errors, the linear one keeps a slope through the convergence phase; the tracking part is
    in [0, 1] and, with the default penalties, the reward stays positive while e < ~43 m.
    Evaluation metrics use the tracking error in ``info``, never the reward.

    ## Starting State

    The hull starts at the cruise speed, near the reference's start: along-track offset
    U(-2, 2) m, cross-track U(-5, 5) m, heading error U(-30, 30) deg (with hull timing the
    along-track offset is absorbed: the reference point starts at the hull's projection on
    the path, which for a start behind the path's origin is its straight backward extension,
    so the first tracking error is the cross-track offset). ``reset`` options:
    ``sea_state``, ``trajectory``, ``wave_direction_rad`` (finite), ``initial_state`` (a dict
    with ``along_track_m`` and ``cross_track_m`` inside (-max_distance_m, max_distance_m),
    ``heading_error_rad`` in [-pi, pi], ``speed_m_s`` in [0, 5]) and
    ``scenario="paper"``: the paper's sec. V.A simulation, zeta(0) = [0, 0, pi/18] and
    chi_1(0) = [0, 10, 0] from the straight line along the x-axis (10 m to starboard,
    heading 10 deg further away). The reset ``info["sea"]`` describes the drawn sea
    (``code``, ``hs_m``, ``tp_s``, ``direction_rad``, ...).

    ## Episode End

    Truncated after ``episode_s`` (default 120 s = 1200 steps). Terminated when the tracking
    error exceeds ``max_distance_m`` (50 m) or the hull leaves the valid state domain
    (capsize |roll| > 1.2 rad, |pitch| > 1.2 rad, or a non-finite state; ``info["status"]``).

    ## Arguments

    ``gym.make("asv_gym:ASVTracking-v1", sea_state=3, trajectory="line",
    action_mode="rudder", control_dt=0.1, episode_s=120.0, render_mode=None)``; keyword
    arguments only. The table is generated from ``asv_gym.envs.config.ARGUMENTS``:

    {ARGUMENTS}

    Notes:

    * ``sea_state``: ``"paper"`` is the paper's literal 0.8 m / 0.5 Hz sea; a code may be an int
      (numpy ints too), an integral float (``3.0``) or its string (``"3"``), all the same sea
      (``config.canonical_sea_state``). Numbers such as ``control_dt`` must be real numbers (a
      bool or a string is a ``TypeError``).
    * ``wave_model="spectral"``: a sum of ``n_wave_components`` harmonic components with cos-2s
      spreading of exponent ``wave_spreading_s`` (None = long-crested); ``"filter"``: eq. 10.
    * ``current_m_s`` and ``wind_m_s``: both vary slowly (bounded Gauss-Markov current, gusts) and
      are reported in the reset ``info["sea"]``. The current acts through the velocity relative to
      the water; the wind on the hull's windage (``physics/sea/current.py``, ``physics/sea/wind.py``).
      ``wind_m_s="sea"``: the wind of a fully developed sea of the drawn Hs, blowing the way the
      waves travel.
    * ``sensors``: ``"paper"`` is the paper's platform (u-blox NEO-7 GPS 2.5 m CEP, HMC5883L compass
      with its tilt error, MPU-6050-class gyro). With sensors the observation (same layout) is built
      from a navigation filter's estimate (an EKF fusing GPS, compass and gyro); ``info`` keeps the
      *true* errors and state and adds ``gps_position``, ``compass_heading``, ``gyro_rate``,
      ``estimated_position`` and ``estimated_heading``.
    * ``conditions="paper_platform"``: the paper's sensors, a 0.1-0.3 m/s coastal current and
      ``wind_m_s="sea"``, for those of the three left at their defaults.
    * ``observation_memory="integral"``: a 26th observation entry (``asv_gym.observation``).

    ## Info

    ``step`` and ``reset`` return ``asv_gym.envs.layout.INFO_KEYS`` (floats; ``position``,
    ``euler`` and ``reference_position`` arrays; ``status`` an int). ``reward_precision``,
    ``reward_distance``, ``reward_effort`` and ``reward_rate`` are the reward's terms (penalties
    negative), as gymnasium's MuJoCo v5 envs report them: their sum is the reward.

    Named benchmark tasks (frozen kwargs + evaluation protocol) are in ``asv_gym.tasks``.

    ## Version History

    * v3 (``ASVTracking-v3``, ``asv_gym/<Task>-v3``): v2 with the water velocity of the
      relative-velocity terms (C_A, the viscous surge and sway damping, the cross-flow drag) averaged
      over the waterline length, each strip with its own phase (``water_velocity_at=
      "waterline_mean"``, strip theory), not taken at the CG: in waves as short as the hull the CG's
      orbital velocity pushed the hull by Y_v v_water, a load that the BEM's hull-integrated
      excitation does not have (quartering-sea sway 1.1-1.4x the BEM RAO at 4.5-5 rad/s in v2,
      ``docs/validation.md``); in long waves the two are the same. The hydrodynamic database's
      excitation is rebuilt with the internal lid on the free surface (``hydro_database=
      "kayak_hydro_v3"``: head-sea heave and pitch excitation within 3 % of the lid-free BEM solution,
      up to 24 % off before, ``docs/lid.md``); its radiation is v2's. Calm water, with or without a
      current, is v2's bit for bit. ``params=params_for_env_version(3)`` selects it.
    * v2 (``ASVTracking-v2``, ``asv_gym/<Task>-v2``): the hull answers waves as its BEM database
      says (``docs/validation.md``): (1) the rigid-body Coriolis term takes the manoeuvring yaw
      rate (0, 0, r) as its rotation, so the wave-frequency roll and pitch rates no longer give a
      mean yaw moment (the beam-sea yaw walk); (2) the mass matrix holds the database's full 6x6
      A(inf) (sway-roll-yaw and surge-heave-pitch couplings); (3) radiation is the Cummins
      equation's memory, state-space fits of K(s) to B(w) and A(w) for 16 DOF pairs, in place of
      constant added mass and damping taken at the natural frequencies; (4) heave viscous damping
      acts on the hull's own heave velocity, not on the velocity relative to the water at the CG;
      (5) the waves' phase is taken at the hull's mean position (the seakeeping frame), not at its
      wave-frequency excursion, which gave a mean yaw moment in oblique seas. Calm-water
      manoeuvres are v1's within 1.1 % (top speed, turning circle, 20/20 zig-zag overshoot). The
      classes built directly keep v1 physics (``asv_gym/versions.py``: why);
      ``params=params_for_env_version(2)`` selects v2.
    * v1 (asv-gym 0.3.0): the reward is redesigned (an exponential precision term plus a linear
      distance term, ``RewardWeights``; it ranks controllers as the RMS metrics do) and the
      optional ``observation_memory="integral"`` entry is added. Dynamics, observations (by
      default) and seeding are unchanged, so episodes are the same; returns are not comparable
      with 0.2.0's.
    * v1 (asv-gym 0.2.0): The sea disturbs the hull in the horizontal plane. A BEM hydrodynamic database of the
      hull (capytaine; added mass, radiation damping, 6-DOF excitation) replaces the Otter-style
      estimates; a directional spectral sea (default) drives first-order loads in all six DOF;
      eq. 10 stays as ``wave_model="filter"`` with database gains and its heave
      over-excitation fixed; added-mass Coriolis and viscous damping act on the velocity
      relative to the water; roll restoring follows the hull's GZ curve; the mean drift uses
      the irregular-sea amplitude convention; optional ocean current and gusty wind; the
      propeller's advance speed is the surge speed through the water; actuator faults; sensors
      with a navigation filter and named conditions. v0 is removed: its dynamics cannot be kept bit for
      bit beside these changes.
    * v0: Initial version (eq. 10 waves with heave, roll and pitch loads only).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, *, render_mode: str | None = None, **kwargs: Any) -> None:
        self.config = make_config(**kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, 'rgb_array', 'human'")
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.config.control_dt))}
        self.core = TrackingCore(1, self.config)
        self.action_space = spaces.Box(-1.0, 1.0, (self.core.act_dim,), np.float32)
        self.observation_space = spaces.Box(self.core.obs_low, self.core.obs_high, dtype=np.float32)
        self._act_shape = self.action_space.shape
        self._episode_steps = self.config.episode_steps
        self._fused = self.core.single_fn is not None  # the perfect sensors keep the general path (core.advance)
        self._sensing = self.core.suite is not None
        self._renderer = self._human_window() if render_mode == "human" else None
        self._needs_reset = True

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.core.reset_vehicle(0, self.np_random, options)
        self.core.observe()
        self._needs_reset = False
        if self._renderer is not None:
            if self.spec is not None and hasattr(self._renderer, "caption"):  # gym.make sets spec after __init__
                self._renderer.caption = f"asv-gym: {self.spec.id}"  # the id the user made (v1, v2, a task id)
            self._renderer.reset(self.core, 0)
        info = self.core.step_info(0)
        info["sea"] = self.core.sea_info(0)
        info["trajectory"] = self.core.trajectory_names[0]
        return self.core.obs[0].copy(), info

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        core = self.core
        # fast path for the common case (an ndarray of the right shape); validate_actions
        # produces the precise errors
        if type(action) is np.ndarray and action.shape == self._act_shape and action.dtype.kind == "f":
            a = action.tolist()
        else:
            a = validate_actions(action, self._act_shape).tolist()
        if self._fused:
            # one compiled call: action row, step (with sensors: measurements, filter, observation from the
            # estimate), info row + reward + termination (+ sensor infos) packed (fused.py, fused_sensors.py)
            c = core.c_step
            if not (c(a[0], a[-1], core.c_table) if c is not None else core.single_fn(a[0], a[-1], *core.single_args)):
                validate_actions(action, self._act_shape)  # a NaN or inf: raises
            core._sensors_pending = self._sensing  # the measurement / estimate dicts, built when read
            if core._integral:
                core._integrate_cross_track()
            f = core.packed.copy()
            v = f.tolist()
            terminated = v[OUT_TERMINATED] != 0.0
            if self._renderer is not None:
                self._renderer.record(core, 0)
            return (core.obs_row0.copy(), v[OUT_REWARD], terminated, not terminated and v[OUT_TRUNCATED] != 0.0,
                    core.row_info(f, v))
        if not all(map(math.isfinite, a)):
            validate_actions(action, self._act_shape)
        core.set_action_row(0, a)
        core.advance()
        terminated = bool(core.terminated[0])
        truncated = not terminated and int(core.steps[0]) >= self._episode_steps  # a Python bool, as check_env needs
        if self._renderer is not None:
            self._renderer.record(core, 0)
        return core.obs[0].copy(), core.reward[0].item(), terminated, truncated, core.step_info(0)

    def render(self):
        """``rgb_array``: the top view as a (400, 400, 3) uint8 frame. ``human``: the window is
        refreshed by every reset and step (the renderer's record hook) at ``render_fps``; render()
        returns None, as in gymnasium's classic-control envs."""
        if self.render_mode is None:
            gym.logger.warn("render() called with render_mode=None; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "human":
            return None
        from ..rendering import TopViewRenderer
        if self._renderer is None:
            self._renderer = TopViewRenderer()
            self._renderer.reset(self.core, 0)
        return self._renderer.draw(self.core, 0)

    def _human_window(self):
        # built eagerly: step() refreshes the window through the renderer's record hook
        from ..rendering import HumanWindow
        return HumanWindow(fps=self.metadata["render_fps"], caption="asv-gym: ASVTrackingEnv")

    def close(self) -> None:
        if self._renderer is not None and hasattr(self._renderer, "close"):
            self._renderer.close()
        super().close()

    @property
    def reference_speed_m_s(self) -> float:
        return self.config.reference_speed_m_s

    def __getstate__(self):
        # numba arrays are plain numpy; the renderer holds PIL objects: rebuild lazily
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d




# the env's own argument beside the schema's
RENDER_MODE = Argument("render_mode", "str | None", None, "frame rendering",
                       "None, 'rgb_array' (top view), 'human' (pygame window)")
ASVTrackingEnv.__init__.__signature__ = inspect.Signature([
    inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD), *signature_parameters(),
    inspect.Parameter("render_mode", inspect.Parameter.KEYWORD_ONLY, default=None, annotation=RENDER_MODE.type)],
    return_annotation="None")
ASVTrackingEnv.__doc__ = ASVTrackingEnv.__doc__.replace(
    "{ARGUMENTS}", argument_table((RENDER_MODE,)).replace("\n", "\n    "))
