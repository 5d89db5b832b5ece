"""The fused compiled kernels of the env: reference point, observation, info, reward, termination.

One call steps every vehicle (``_env_step_impl``: physics, clock, reference, observation) or
observes them (``_observe_impl``), each compiled serial and parallel (``compile_twice``); the
buffers' layout is ``layout.py``'s, the observation's ``observation.py``'s. Sensor mode steps the
truth without its observation (``truth_step_vehicle``), then measures, filters and observes the
estimate (``sensor_vehicle``): ``env_sensor_step`` serially, ``_truth_step_parallel`` then
``_sensor_pass_parallel`` for large N.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..observation import (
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
)
from ..physics.kinematics import rotation_body_to_ned, wrap_angle_rad
from ..physics.params import N_PARAMS
from ..physics.sea.layout import W_Z2
from ..physics.simulator import C_ACT, C_STATE, C_WAVE, advance_vehicle, compile_twice
from ..sensors.ekf import ekf_inline
from ..sensors.layout import E_STATE as EST_STATE
from ..sensors.layout import M_COMPASS, M_GPS, M_GYRO
from ..sensors.suite import measure_inline
from .layout import (
    E_ARC,
    E_INFO,
    E_PREV_ALPHA,
    E_REF_SPEED,
    E_REWARD,
    E_TIME,
    I_ALONG_TRACK_ERROR,
    I_CROSS_TRACK_ERROR,
    I_EULER,
    I_HEADING_ERROR,
    I_POSITION,
    I_REFERENCE_POSITION,
    I_REWARD_DISTANCE,
    I_REWARD_EFFORT,
    I_REWARD_PRECISION,
    I_REWARD_RATE,
    I_RUDDER_ANGLE,
    I_SPEED,
    I_STATUS,
    I_THRUST_FRACTION,
    I_TIME,
    I_TRACKING_ERROR,
    I_WAVE_ELEVATION,
    K_ALPHA_MAX,
    K_DS,
    K_DT,
    K_H,
    K_HULL_TIMING,
    K_MAX_DISTANCE,
    K_N_PREVIEW,
    K_N_SUB,
    K_PREVIEW_DT,
    K_RATE_STEP,
    K_W_DISTANCE,
    K_W_EFFORT,
    K_W_PRECISION,
    K_W_RATE,
    K_W_SCALE,
    N_INFO,
    N_K,
    S_COMPASS_HEADING,
    S_ESTIMATED_HEADING,
    S_ESTIMATED_POSITION,
    S_GPS_POSITION,
    S_GYRO_RATE,
)
from .reward import reward_terms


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


@njit(cache=True, inline="always", error_model="numpy")
def reference_errors(i, row, st, ref, consts):
    """Vehicle i's errors to its reference point from the 12 state values ``st``: (tracking, cross- and
    along-track, heading error, reference x, y, curvature)."""
    x, y, psi = st[0], st[1], st[5]
    rx, ry, rpsi, rk = _ref_at(ref, i, row[E_ARC], consts[K_DS])
    dx, dy = x - rx, y - ry
    c, sn = math.cos(rpsi), math.sin(rpsi)
    along = c * dx + sn * dy
    cross = -sn * dx + c * dy
    track = math.sqrt(dx * dx + dy * dy)
    he = wrap_angle_rad(psi - rpsi)
    return track, cross, along, he, rx, ry, rk


@njit(cache=True, error_model="numpy")
def observation_row(i, row, st, obs, ref, consts):
    """Vehicle i's observation ``obs[i]`` from the 12 state values ``st`` (the truth, or in sensor mode the
    navigation estimate) and its buffer row's actuators, reference speed and arc; returns (tracking, cross-
    and along-track, heading error, reference x, y) for the info (layout: observation.py)."""
    act = row[C_ACT:C_ACT + 2]
    ds = consts[K_DS]
    n_preview = int(consts[K_N_PREVIEW])
    x, y, psi = st[0], st[1], st[5]
    ref_speed = row[E_REF_SPEED]
    s = row[E_ARC]
    track, cross, along, he, rx, ry, rk = reference_errors(i, row, st, ref, consts)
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
        px, py, _, _ = _ref_at(ref, i, s + ref_speed * consts[K_PREVIEW_DT] * (j + 1), ds)
        ex, ey = px - x, py - y
        o[N_BASE_OBS + 2 * j] = cp * ex + sp * ey
        o[N_BASE_OBS + 2 * j + 1] = -sp * ex + cp * ey
    d = o.shape[0]
    for k in range(d):
        v = o[k]
        lo, hi = consts[N_K + k], consts[N_K + d + k]
        o[k] = min(hi, max(lo, v if math.isfinite(v) else 0.0))
    return track, cross, along, he, rx, ry


@njit(cache=True, inline="always", error_model="numpy")
def truth_info(i, buf, status, terminated, consts, track, cross, along, he, rx, ry) -> None:
    """Vehicle i's info columns, reward and termination from its true state and its errors to the reference."""
    row = buf[i]
    st = row[C_STATE:C_STATE + 12]
    act = row[C_ACT:C_ACT + 2]
    max_dist = consts[K_MAX_DISTANCE]
    x, y, psi = st[0], st[1], st[5]
    # velocity over ground: horizontal part of R_i^b v_b (eq. 2)
    R = rotation_body_to_ned(st[3], st[4], psi)
    u, v, w = st[6], st[7], st[8]
    vn = R[0][0] * u + R[0][1] * v + R[0][2] * w
    ve = R[1][0] * u + R[1][1] * v + R[1][2] * w
    f = row[E_INFO:E_INFO + N_INFO]
    f[I_TRACKING_ERROR], f[I_CROSS_TRACK_ERROR], f[I_ALONG_TRACK_ERROR], f[I_HEADING_ERROR] = track, cross, along, he
    f[I_RUDDER_ANGLE], f[I_WAVE_ELEVATION], f[I_THRUST_FRACTION] = act[0], row[C_WAVE + W_Z2], act[1]
    f[I_SPEED] = math.sqrt(vn * vn + ve * ve)
    f[I_POSITION], f[I_POSITION + 1], f[I_POSITION + 2] = x, y, st[2]
    f[I_EULER], f[I_EULER + 1], f[I_EULER + 2] = st[3], st[4], psi
    f[I_REFERENCE_POSITION], f[I_REFERENCE_POSITION + 1] = rx, ry
    f[I_TIME], f[I_STATUS] = row[E_TIME], status[i]
    precision, distance, effort, rate = reward_terms(
        track, act[0], row[E_PREV_ALPHA], consts[K_ALPHA_MAX], consts[K_RATE_STEP], max_dist,
        consts[K_W_PRECISION], consts[K_W_SCALE], consts[K_W_DISTANCE], consts[K_W_EFFORT], consts[K_W_RATE])
    f[I_REWARD_PRECISION], f[I_REWARD_DISTANCE] = precision, distance
    f[I_REWARD_EFFORT], f[I_REWARD_RATE] = effort, rate
    row[E_REWARD] = precision + distance + effort + rate
    terminated[i] = (track > max_dist) or (status[i] != 0)


@njit(cache=True, error_model="numpy")
def observe_vehicle(i, buf, status, terminated, obs, ref, consts) -> None:
    """Observation, info columns, reward and termination of vehicle i from its true state."""
    row = buf[i]
    track, cross, along, he, rx, ry = observation_row(i, row, row[C_STATE:C_STATE + 12], obs, ref, consts)
    truth_info(i, buf, status, terminated, consts, track, cross, along, he, rx, ry)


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
    if consts[K_HULL_TIMING] == 0.0:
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


@njit(cache=True, error_model="numpy")
def step_vehicle(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts) -> None:
    """One control step of vehicle i: physics, clock, reference, observation, reward, termination."""
    advance_step(i, buf, comp, hx, rng, status, steps, ref, work, consts)
    observe_vehicle(i, buf, status, terminated, obs, ref, consts)


@njit(cache=True, inline="always", error_model="numpy")
def advance_step(i, buf, comp, hx, rng, status, steps, ref, work, consts) -> None:
    """Vehicle i's physics, clock and reference point over one control step."""
    buf[i, E_PREV_ALPHA] = buf[i, C_ACT]
    advance_vehicle(i, buf, comp, hx, rng, status, consts[:N_PARAMS], consts[K_H], int(consts[K_N_SUB]), work)
    steps[i] += 1
    buf[i, E_TIME] = steps[i] * consts[K_DT]
    advance_reference(i, buf, ref, consts)


def _env_step_impl(buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts):
    """One control step of every vehicle (``step_vehicle``)."""
    for i in prange(buf.shape[0]):
        step_vehicle(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)


@njit(cache=True, inline="always", error_model="numpy")
def truth_step_inline(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts) -> None:
    """Sensor mode's ``step_vehicle``: physics, clock, reference, info, reward and termination from the truth,
    without the truth's observation (``sensor_vehicle`` builds the estimate's in its place)."""
    advance_step(i, buf, comp, hx, rng, status, steps, ref, work, consts)
    row = buf[i]
    track, cross, along, he, rx, ry, _ = reference_errors(i, row, row[C_STATE:C_STATE + 12], ref, consts)
    truth_info(i, buf, status, terminated, consts, track, cross, along, he, rx, ry)


@njit(cache=True, inline="always", error_model="numpy")
def sensor_inline(i, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C,
                  est, svals) -> None:
    """Sensor mode after vehicle i's ``truth_step_vehicle``: its measurements (``sensors.suite.measure_inline``
    of the true state and time, copied into ``truth`` / ``t``), the navigation filter
    (``sensors.ekf.ekf_inline``), the observation from the filter's 12 state columns in place of the truth
    and its sensor infos into ``svals[i]`` (``layout.SENSOR_INFO``: the measurements, each held between
    samples, and the estimate)."""
    row = buf[i]
    for j in range(12):
        truth[i, j] = row[C_STATE + j]
    t[i] = row[E_TIME]
    measure_inline(i, truth, t, hist, head, fresh, vs, srng, Q, meas, flags)
    ekf_inline(i, X, PP, ework, C, meas, flags, est)
    observation_row(i, row, est[i, :12], obs, ref, consts)
    sv = svals[i]
    sv[S_GPS_POSITION], sv[S_GPS_POSITION + 1] = meas[i, M_GPS], meas[i, M_GPS + 1]
    sv[S_COMPASS_HEADING] = meas[i, M_COMPASS]
    for j in range(3):
        sv[S_GYRO_RATE + j] = meas[i, M_GYRO + j]
    sv[S_ESTIMATED_POSITION], sv[S_ESTIMATED_POSITION + 1] = est[i, EST_STATE], est[i, EST_STATE + 1]
    sv[S_ESTIMATED_HEADING] = est[i, EST_STATE + 5]


# numba-inlined (``*_inline``) where a serial loop or the single env's step calls them (~6 % off the single env's
# compiled sensor step); a prange loop calls the plain functions (numba's parfor analysis rejects the inlined ones)
@njit(cache=True, error_model="numpy")
def truth_step_vehicle(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts) -> None:
    """``truth_step_inline`` as a function of its own."""
    truth_step_inline(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)


@njit(cache=True, error_model="numpy")
def sensor_vehicle(i, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C,
                   est, svals) -> None:
    """``sensor_inline`` as a function of its own."""
    sensor_inline(i, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C, est,
                  svals)


def _truth_step_impl(buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts):
    for i in prange(buf.shape[0]):
        truth_step_vehicle(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)


def _sensor_pass_impl(buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C,
                      est, svals):
    for i in prange(buf.shape[0]):
        sensor_vehicle(i, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework,
                       C, est, svals)


@njit(cache=True, error_model="numpy")
def env_sensor_step(buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts, truth, t, hist, head, fresh,
                    vs, srng, Q, meas, flags, X, PP, ework, C, est, svals) -> None:
    """Sensor mode's control step of every vehicle in one serial call: ``truth_step_vehicle`` for the batch,
    then ``sensor_vehicle`` for the batch (two sweeps measured ~5 % less CPU time than one loop doing both per
    vehicle at N = 1024); each vehicle's draws are its own stream, so the bits do not depend on the batch or
    the order. Larger N runs ``_truth_step_parallel`` then ``_sensor_pass_parallel``."""
    for i in range(buf.shape[0]):
        truth_step_inline(i, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)
    for i in range(buf.shape[0]):
        sensor_inline(i, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework,
                      C, est, svals)


_observe_serial, _observe_parallel = compile_twice(_observe_impl)
_env_step_serial, _env_step_parallel = compile_twice(_env_step_impl)
# parallel only: the serial path is env_sensor_step (one call for both sweeps)
_truth_step_parallel = compile_twice(_truth_step_impl)[1]
_sensor_pass_parallel = compile_twice(_sensor_pass_impl)[1]
