"""Calm-water manoeuvres (sea state 0) of the simulated kayak.

Measured with the default KayakParams (printed by the tests, ``pytest -n 0 -s``):

* full thrust, steering centred: steady surge 2.187 m/s (documented top speed 2.19 m/s);
* coast-down from top speed: 0.25 m/s after 10 s, 0.05 m/s after 30 s, then the linear
  surge damping's 20 s time constant;
* free decays (damped periods, zero crossings, vs the analytic
  2 pi sqrt(M_ii / G_ii) / sqrt(1 - zeta^2)): heave 0.504 s (0.504), roll 0.675 s (0.675),
  pitch 0.556 s (0.556);
* steady turning circle at thrust 0.5 and the full 35 deg steering: diameter 12.86 m
  (3.2 hull lengths), yaw rate -0.2356 rad/s, speed 1.515 m/s; at full thrust 12.71 m; at
  thrust 0.5 and 0.2 rad steering 25.67 m.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator

TOP_SPEED_M_S = 2.19  # docs/sources.md sec. 2 (Torqeedo Ultralight on a kayak)


def _run(sim: BatchSimulator, command: np.ndarray, steps: int) -> np.ndarray:
    """Step ``steps`` times with a fixed command; returns the (steps, N, 12) trajectory."""
    out = np.empty((steps, sim.n, 12))
    cmd = np.ascontiguousarray(np.broadcast_to(command, (sim.n, 2)), dtype=float)
    for k in range(steps):
        sim.step(cmd)
        out[k] = sim.state
    return out


@pytest.fixture(scope="module")
def top_speed_run(params, calm):
    """Four hulls at different headings, full thrust, steering centred, 90 s."""
    headings = np.array([0.0, 1.0, -2.0, 3.0])
    sim = BatchSimulator(len(headings), params)
    for i, psi in enumerate(headings):
        x = np.zeros(12)
        x[5] = psi
        sim.reset_vehicle(i, calm, x)
    traj = _run(sim, np.array([0.0, 1.0]), 900)
    return sim, headings, traj


def test_full_thrust_reaches_the_documented_top_speed(top_speed_run, params):
    sim, headings, traj = top_speed_run
    u = traj[:, :, 6]
    print(f"\nsteady surge speed at full thrust: {u[-1, 0]:.4f} m/s (documented {TOP_SPEED_M_S})")
    assert np.all(np.abs(u[-1] / TOP_SPEED_M_S - 1) < 0.10)
    assert u[-1] == pytest.approx(params.steady_speed_m_s(1.0), rel=0.005)  # thrust = resistance
    assert np.all(np.abs(u[-1] - u[-300]) < 1e-6)  # steady after 60 s
    assert np.all(np.diff(u[:, 0]) >= -1e-12)  # accelerates monotonically from rest
    # straight ahead: no sway, heave, roll, pitch or yaw, heading held
    assert np.abs(traj[-1, :, [2, 3, 4, 7, 8, 9, 10, 11]]).max() < 1e-9
    np.testing.assert_allclose(traj[-1, :, 5], headings, atol=1e-12)


def test_straight_run_moves_along_the_heading(top_speed_run):
    """At any heading the NED displacement over the last 10 s is u t (cos psi, sin psi)."""
    sim, headings, traj = top_speed_run
    d = traj[-1, :, 0:2] - traj[-101, :, 0:2]
    expected = 10.0 * traj[-1, :, 6:7] * np.column_stack([np.cos(headings), np.sin(headings)])
    np.testing.assert_allclose(d, expected, atol=1e-6)


def test_thrust_off_coasts_to_rest(params, calm):
    sim = BatchSimulator(1, params)
    x = np.zeros(12)
    x[6] = params.steady_speed_m_s(1.0)
    sim.reset_vehicle(0, calm, x, thrust_fraction=1.0)
    traj = _run(sim, np.array([0.0, 0.0]), 1500)
    speed = np.hypot(traj[:, 0, 6], traj[:, 0, 7])
    print(f"\ncoast-down speed at 10/30/60/120 s: {speed[99]:.3f} {speed[299]:.4f} {speed[599]:.5f} "
          f"{speed[1199]:.2e} m/s")
    assert np.all(np.diff(speed) <= 0)  # monotonic decay
    assert speed[599] < 0.02 and speed[1199] < 1e-3  # near rest
    # at low speed the linear term dominates: exponential decay, time constant T_surge
    tau = -30.0 / math.log(speed[1499] / speed[1199])
    assert tau == pytest.approx(params.surge_time_constant_s, rel=0.02)
    assert traj[-1, 0, 0] > 0 and abs(traj[-1, 0, 1]) < 1e-12  # coasted straight ahead


@pytest.fixture(scope="module")
def free_decays(params, calm):
    """Heave 3 cm, roll 0.05 rad (below the chine's emergence: the linear part of the GZ
    curve), pitch 0.03 rad released from rest; 6 s at 5 ms steps."""
    dt = 0.005
    sim = BatchSimulator(3, params, physics_dt=dt, control_dt=dt)
    for i, (k, v) in enumerate(((2, 0.03), (3, 0.05), (4, 0.03))):
        x = np.zeros(12)
        x[k] = v
        sim.reset_vehicle(i, calm, x)
    traj = _run(sim, np.zeros(2), int(6.0 / dt))
    t = dt * np.arange(1, traj.shape[0] + 1)
    return t, traj


@pytest.mark.parametrize("mode,vehicle,index,zeta_name", [
    ("heave", 0, 2, "heave_viscous_damping_ratio"), ("roll", 1, 3, "roll_viscous_damping_ratio"),
    ("pitch", 2, 4, "pitch_viscous_damping_ratio")])
def test_free_decay_period_and_damping(free_decays, params, mode, vehicle, index, zeta_name):
    """Released heave/roll/pitch decays as a damped oscillator: the zero-crossing period
    equals 2 pi sqrt(M/C) / sqrt(1 - zeta^2) and the log decrement gives back zeta, the viscous
    ratio plus the database's radiation damping at the natural frequency, B / (2 sqrt(C M)),
    recomputed here from the database; the periods lie in 0.7-1.1 s."""
    t, traj = free_decays
    y = traj[:, vehicle, index]
    y0 = {2: 0.03, 3: 0.05, 4: 0.03}[index]
    db = params.hydro
    tn = params.natural_periods_s[index - 2]
    M = params.mass_matrix_diag[index]
    b = float(np.interp(2 * math.pi / tn, db.omega_rad_s, db.radiation_damping[:, index, index]))
    zeta = getattr(params, zeta_name) + b / (2 * math.sqrt(db.restoring[index, index] * M))
    td_analytic = tn / math.sqrt(1 - zeta**2)

    s = np.sign(y)
    c = np.nonzero(s[:-1] * s[1:] < 0)[0][:6]  # the first crossings, well above round-off
    tc = t[c] - y[c] * (t[c + 1] - t[c]) / (y[c + 1] - y[c])
    td = 2 * float(np.mean(np.diff(tc)))
    # half-cycle extrema -> log decrement per half period = pi zeta / sqrt(1 - zeta^2)
    peaks = np.array([np.abs(y[c[j]:c[j + 1] + 1]).max() for j in range(3)])
    delta = float(np.mean(np.log(peaks[:-1] / peaks[1:])))
    zeta_meas = delta / math.sqrt(math.pi**2 + delta**2)
    print(f"\n{mode}: damped period {td:.4f} s (analytic {td_analytic:.4f} s, undamped {tn:.4f} s), "
          f"damping ratio {zeta_meas:.3f} (param {zeta})")
    assert len(c) == 6
    assert td == pytest.approx(td_analytic, rel=0.03)
    assert 0.7 <= td <= 1.2 and 0.7 <= tn <= 1.1
    assert zeta_meas == pytest.approx(zeta, rel=0.10)
    assert abs(y[-1]) < 1e-3 * y0  # decayed
    assert np.abs(y).max() <= y0 * (1 + 1e-9)  # released from rest: never exceeds the release
    # roll is decoupled (port-starboard symmetry); heave and pitch couple through C35 (2.5 % of
    # sqrt(C33 C55) for this hull: the waterplane's centre is not at the CG)
    others = [k for k in (2, 3, 4) if k != index]
    coupled = {2: 4, 4: 2}.get(index)
    for k in others:
        scale = {2: 0.03, 3: 0.05, 4: 0.03}[k]
        bound = 0.05 * scale if k == coupled else 1e-12
        assert np.abs(traj[:, vehicle, k]).max() < bound


@pytest.fixture(scope="module")
def turning_runs(params, calm):
    """Constant commands from rest for 300 s: [steering, thrust] per vehicle."""
    amax = params.max_steering_angle_rad
    cmds = np.array([[amax, 0.5], [-amax, 0.5], [0.2, 0.5], [amax, 1.0]])
    sim = BatchSimulator(len(cmds), params)
    for i in range(len(cmds)):
        sim.reset_vehicle(i, calm)
    traj = np.empty((3000, len(cmds), 12))
    for k in range(3000):
        sim.step(cmds)
        traj[k] = sim.state
    return cmds, traj


def _circle(traj_i: np.ndarray):
    xy = traj_i[-1500:, 0:2]  # last 150 s: several laps
    centre = 0.5 * (xy.max(0) + xy.min(0))
    radius = np.hypot(*(xy - centre).T)
    return xy, radius


def test_constant_steering_gives_a_steady_turn(turning_runs, params):
    cmds, traj = turning_runs
    diam = []
    for i in range(len(cmds)):
        r = traj[:, i, 11]
        xy, radius = _circle(traj[:, i])
        d = float(2 * radius.mean())
        speed = float(np.hypot(traj[-1, i, 6], traj[-1, i, 7]))
        diam.append(d)
        print(f"\nsteering {cmds[i, 0]:+.3f} rad, thrust {cmds[i, 1]:.1f}: turning diameter {d:.2f} m, "
              f"yaw rate {r[-1]:+.4f} rad/s, speed {speed:.3f} m/s, drift angle "
              f"{math.degrees(math.atan2(traj[-1, i, 7], traj[-1, i, 6])):+.1f} deg")
        assert abs(r[-1] - r[-500]) < 1e-6 * abs(r[-1])  # yaw rate has converged
        assert radius.std() < 1e-3 * radius.mean()  # the track is a circle
        assert d == pytest.approx(2 * speed / abs(r[-1]), rel=1e-3)  # D = 2 U / r
        assert 5.0 < d < 60.0
        assert abs(traj[-1, i, 3]) < 1e-12  # thrust and hull loads act at the CG height: no heel
    amax_half, _, small_half, amax_full = diam
    # Measured diameters, pinned to 1 %: the calm-water run is deterministic, so only a model
    # change moves them. yaw_quadratic_factor x1.1 (x0.9) moves them by +3.7 % (-3.8 %):
    # 13.34 / 26.47 / 13.20 m (12.37 / 24.83 / 12.21 m), well outside the margin.
    assert amax_half == pytest.approx(12.86, rel=0.01)
    assert small_half == pytest.approx(25.67, rel=0.01)
    assert amax_full == pytest.approx(12.71, rel=0.01)
    assert diam[0] == pytest.approx(diam[1], rel=1e-9)  # port and starboard turns mirror
    assert small_half > 1.5 * amax_half  # less steering, wider circle
    assert 2 * params.length_m < amax_half < 8 * params.length_m
    assert amax_full < 1.2 * amax_half  # the diameter barely depends on speed


def test_steering_sign_convention(turning_runs):
    """Positive steering angle -> port turn (negative yaw rate), because the thruster is aft
    (x_p < 0, dynamics.thrust_force_and_moment); the heading decreases."""
    cmds, traj = turning_runs
    for i in range(len(cmds)):
        r = traj[-1, i, 11]
        assert np.sign(r) == -np.sign(cmds[i, 0])
        assert np.sign(traj[20, i, 11]) == -np.sign(cmds[i, 0])  # from the start of the manoeuvre
    assert traj[-1, 0, 11] == -traj[-1, 1, 11]
    # port turn: the bow points inside the circle, the hull slides outward (v > 0 to starboard)
    assert traj[-1, 0, 7] > 0 and traj[-1, 1, 7] < 0
