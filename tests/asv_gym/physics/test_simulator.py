"""BatchSimulator: determinism, batch = single runs (serial and parallel kernels), robustness
in the roughest seas, and the status mechanism (``simulator.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym.physics import (
    STATUS_CAPSIZE,
    STATUS_NAMES,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_PITCH,
    BatchSimulator,
    sample_sea,
)
from asv_gym.physics import simulator as simulator_module
from asv_gym.physics.simulator import PARALLEL_THRESHOLD

SEA_CYCLE = [0, 1, 2, 3, 4, 5, 6, "paper", "paper_consistent"]


def _commands(n: int, steps: int, seed: int, amax: float = 0.7) -> np.ndarray:
    """(steps, n, 2) random steering (beyond the limit, to exercise the clip) and thrust."""
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(-amax, amax, (steps, n)), rng.uniform(-0.1, 1.1, (steps, n))], axis=-1)


def _trajectory(sim: BatchSimulator, commands: np.ndarray) -> np.ndarray:
    """Full record (steps, n, 12 + 2 + N_WAVE) of state, actuator and wave state."""
    out = np.empty((commands.shape[0], sim.n, 14 + sim.wave.shape[1]))
    for k, cmd in enumerate(commands):
        sim.step(cmd)
        out[k] = np.concatenate([sim.state, sim.actuator, sim.wave], axis=1)
    return out


def _batch(params, seas_codes, seed0, physics_dt=0.05, control_dt=0.1) -> BatchSimulator:
    sim = BatchSimulator(len(seas_codes), params, physics_dt=physics_dt, control_dt=control_dt)
    for i, code in enumerate(seas_codes):
        sim.reset_vehicle(i, sample_sea(code, np.random.default_rng(seed0 + i), params))
    return sim


def test_constructor_validation(params):
    with pytest.raises(ValueError, match="num_vehicles"):
        BatchSimulator(0)
    with pytest.raises(ValueError, match="physics_dt"):
        BatchSimulator(1, physics_dt=0.1, control_dt=0.1)
    with pytest.raises(ValueError, match="control_dt"):
        BatchSimulator(1, physics_dt=0.05, control_dt=0.12)
    with pytest.raises(TypeError, match="KayakParams"):
        BatchSimulator(1, params={"mass_kg": 52.0})
    sim = BatchSimulator(2, params, physics_dt=0.025, control_dt=0.1)
    assert sim.n_sub == 4
    assert sim.state.shape == (2, 12) and sim.actuator.shape == (2, 2) and sim.status.shape == (2,)


def test_same_seed_gives_a_bit_identical_trajectory(params):
    codes = ["paper", 6, 3, "paper_consistent"]
    cmds = _commands(len(codes), 300, seed=4)
    a = _trajectory(_batch(params, codes, 123), cmds)
    b = _trajectory(_batch(params, codes, 123), cmds)
    assert np.array_equal(a, b)
    assert np.all(np.isfinite(a))


def test_different_seeds_give_different_seas(params):
    codes = [3] * 4
    cmds = np.zeros((200, len(codes), 2))
    a = _trajectory(_batch(params, codes, 10), cmds)
    b = _trajectory(_batch(params, codes, 20), cmds)
    elev_a, elev_b = a[:, :, 15], b[:, :, 15]
    assert not np.any(np.all(elev_a == elev_b, axis=0))
    assert np.all(np.abs(elev_a - elev_b).max(axis=0) > 0.05)  # m: genuinely different seas
    # within a batch, the vehicles' seas differ from one another
    assert np.corrcoef(elev_a.T)[np.triu_indices(len(codes), 1)].max() < 0.5


@pytest.mark.parametrize("n", [9, PARALLEL_THRESHOLD + 9])
def test_batch_equals_single_runs_bit_for_bit(params, n):
    """N vehicles reset with seeds s..s+N-1 in one batch = N single-vehicle runs, bit for
    bit, through the serial (N < 256) and the parallel (N >= 256) kernel."""
    steps, s = 120, 500
    codes = [SEA_CYCLE[i % len(SEA_CYCLE)] for i in range(n)]
    cmds = _commands(n, steps, seed=n)
    batch = _batch(params, codes, s)
    expected_kernel = simulator_module._step_parallel if n >= PARALLEL_THRESHOLD else simulator_module._step_serial
    assert batch._kernel is expected_kernel
    traj = _trajectory(batch, cmds)
    for i in range(n):
        single = BatchSimulator(1, params)
        assert single._kernel is simulator_module._step_serial
        single.reset_vehicle(0, sample_sea(codes[i], np.random.default_rng(s + i), params))
        one = _trajectory(single, cmds[:, i:i + 1])
        assert np.array_equal(one[:, 0], traj[:, i]), f"vehicle {i} ({codes[i]!r}) differs"


@pytest.mark.parametrize("sea", [6, "paper"])
def test_long_random_run_in_the_roughest_seas_stays_valid_and_bounded(params, sea):
    """10^5 control steps (100 vehicles x 1000 steps = 100 s each) with random steering and
    thrust: no NaN/inf, no status raised, and bounded motions:
    |z| <= 1.5 Hs (the hull follows the surface; 1.5 Hs is a 6-sigma elevation),
    |roll| < 1.0 rad and |pitch| < 0.8 rad (limits 1.2), speed < 6 m/s (2.2 m/s top speed plus
    the water's orbital velocity, which the hull rides: ~1 m/s spread in code 6), |r| < 2 rad/s.
    Measured maxima (this seed): printed with ``-s``."""
    n, steps = 100, 1000
    rng = np.random.default_rng(77)
    seas = [sample_sea(sea, rng, params) for _ in range(n)]
    sim = BatchSimulator(n, params)
    for i, s in enumerate(seas):
        sim.reset_vehicle(i, s)
    hs = np.array([s.hs_m for s in seas])
    cmd = np.zeros((n, 2))
    z_rel = roll = pitch = speed = yaw_rate = 0.0
    for k in range(steps):
        if k % 10 == 0:  # a new random command every second
            cmd[:, 0] = rng.uniform(-params.max_steering_angle_rad, params.max_steering_angle_rad, n)
            cmd[:, 1] = rng.uniform(0.0, 1.0, n)
        sim.step(cmd)
        x = sim.state
        assert np.all(np.isfinite(x)) and np.all(np.isfinite(sim.wave)) and np.all(np.isfinite(sim.actuator))
        z_rel = max(z_rel, float(np.max(np.abs(x[:, 2]) / hs)))
        roll = max(roll, float(np.abs(x[:, 3]).max()))
        pitch = max(pitch, float(np.abs(x[:, 4]).max()))
        speed = max(speed, float(np.hypot(x[:, 6], x[:, 7]).max()))
        yaw_rate = max(yaw_rate, float(np.abs(x[:, 11]).max()))
    print(f"\n{sea}: max |z|/Hs {z_rel:.3f}, |roll| {roll:.3f} rad, |pitch| {pitch:.3f} rad, "
          f"speed {speed:.2f} m/s, |r| {yaw_rate:.3f} rad/s")
    assert set(np.unique(sim.status)) <= set(STATUS_NAMES)
    assert np.all(sim.status == STATUS_OK)
    assert z_rel <= 1.5
    assert roll < 1.0 and pitch < 0.8
    assert speed < 6.0 and yaw_rate < 2.0
    assert np.all(np.abs(sim.state[:, 5]) <= np.pi)  # heading kept in [-pi, pi]


def test_invalid_states_get_a_status_and_are_frozen(params):
    """Vehicles reset into an invalid state (roll beyond the capsize limit, NaN velocity,
    pitch beyond the Euler-singularity guard) get the documented status at their first step
    and are then left exactly as they are, while the other vehicles of the batch run on
    exactly as they would without them."""
    codes = [3, 3, 3, 3, 3]
    sim = _batch(params, codes, 60)
    # far enough past the limits that the reset's wave-equilibrium offset (< 0.2 rad in code 3) keeps them there
    bad = {1: (3, 1.5, STATUS_CAPSIZE), 2: (7, np.nan, STATUS_NONFINITE), 3: (4, 1.45, STATUS_PITCH)}
    for i, (k, v, _) in bad.items():
        x = np.zeros(12)
        x[k] = v
        sim.reset_vehicle(i, sample_sea(codes[i], np.random.default_rng(60 + i), params), x)
    cmds = _commands(len(codes), 50, seed=8)
    before = np.concatenate([sim.state, sim.actuator, sim.wave], axis=1).copy()
    traj = _trajectory(sim, cmds)
    for i, (_, _, status) in bad.items():
        assert sim.status[i] == status and status in STATUS_NAMES and status != STATUS_OK
        assert np.array_equal(traj[:, i], np.broadcast_to(before[i], traj[:, i].shape), equal_nan=True)
    assert sim.status[0] == STATUS_OK and sim.status[4] == STATUS_OK
    # the healthy vehicles are unaffected: identical to a batch of just them
    good = [0, 4]
    ref = BatchSimulator(len(good), params)
    for j, i in enumerate(good):
        ref.reset_vehicle(j, sample_sea(codes[i], np.random.default_rng(60 + i), params))
    ref_traj = _trajectory(ref, cmds[:, good])
    assert np.array_equal(ref_traj, traj[:, good])
    assert np.abs(traj[-1, good, 0:2] - traj[0, good, 0:2]).max() > 0.1  # and they did move
    # a reset clears the status and the vehicle runs again
    sim.reset_vehicle(1, sample_sea(3, np.random.default_rng(61), params))
    sim.step(np.zeros((len(codes), 2)))
    assert sim.status[1] == STATUS_OK and np.all(np.isfinite(sim.state[1]))


def test_capsize_during_a_step_is_flagged_and_frozen(params, calm):
    """A hull rolling over fast (roll 1.0 rad, roll rate 8 rad/s) crosses the 1.2 rad limit
    within the step: STATUS_CAPSIZE, the finite state at the end of that step is kept, and
    nothing moves afterwards; a hull rolling back gently from 0.6 rad (below the GZ curve's
    maximum; the kinetic energy of 8 rad/s, 170 J, would carry it over the other side: the GZ
    curve stores only ~50 J up to 1.2 rad) rights itself and stays valid."""
    sim = BatchSimulator(2, params)
    for i, (phi, p_rate) in enumerate(((1.0, 8.0), (0.6, -1.0))):
        x = np.zeros(12)
        x[3], x[9], x[6] = phi, p_rate, 1.0
        sim.reset_vehicle(i, calm, x, thrust_fraction=1.0)
    sim.step(np.array([[0.3, 1.0], [0.3, 1.0]]))
    assert sim.status[0] == STATUS_CAPSIZE and sim.status[1] == STATUS_OK
    assert np.all(np.isfinite(sim.state[0])) and abs(sim.state[0, 3]) > params.capsize_roll_rad
    frozen = sim.state[0].copy(), sim.actuator[0].copy()
    for _ in range(40):
        sim.step(np.array([[0.3, 1.0], [0.3, 1.0]]))
    assert np.array_equal(sim.state[0], frozen[0]) and np.array_equal(sim.actuator[0], frozen[1])
    assert sim.status[1] == STATUS_OK and abs(sim.state[1, 3]) < 0.2  # the other one righted itself


def test_actuator_limits(params, calm):
    """Steering is clipped to +/- max_steering_angle_rad and slews at max_steering_rate_rad_s;
    thrust follows a first-order lag of time constant thrust_time_constant_s, clipped to [0, 1]."""
    sim = BatchSimulator(2, params)
    sim.reset_vehicle(0, calm)
    sim.reset_vehicle(1, calm)
    cmd = np.array([[2.0, 5.0], [-2.0, -1.0]])
    sim.step(cmd)
    rate_step = params.max_steering_rate_rad_s * 0.1
    np.testing.assert_allclose(sim.actuator[:, 0], [rate_step, -rate_step], rtol=1e-12)
    assert sim.actuator[1, 1] == 0.0
    assert sim.actuator[0, 1] == pytest.approx(1 - np.exp(-0.1 / params.thrust_time_constant_s), rel=1e-12)
    for _ in range(30):
        sim.step(cmd)
    np.testing.assert_allclose(sim.actuator[:, 0], [params.max_steering_angle_rad, -params.max_steering_angle_rad])
    assert sim.actuator[0, 1] == pytest.approx(1.0, abs=1e-4) and sim.actuator[0, 1] <= 1.0


def test_stored_command_is_kept_by_step_without_argument(params):
    """step(command) stores the command in ``sim.command``; step() reuses it: both paths give
    the same trajectory bit for bit."""
    codes = [3, "paper"]
    cmds = _commands(len(codes), 40, seed=9)
    a = _trajectory(_batch(params, codes, 30), cmds)
    sim = _batch(params, codes, 30)
    b = np.empty_like(a)
    for k, cmd in enumerate(cmds):
        sim.command[:] = cmd
        sim.step()
        assert np.array_equal(sim.command, cmd)
        b[k] = np.concatenate([sim.state, sim.actuator, sim.wave], axis=1)
    assert np.array_equal(a, b)


def test_a_million_random_steps_across_every_sea_state_stay_finite(params):
    """10^6 vehicle-control-steps (1000 vehicles x 1000 steps) with random steering and thrust,
    the vehicles spread over codes 0-6 and both presets: never a non-finite value; a vehicle
    may capsize in the roughest seas (a real, GZ-curve capsize), nothing else."""
    n, steps = 1000, 1000
    rng = np.random.default_rng(2024)
    sim = BatchSimulator(n, params)
    for i in range(n):
        sim.reset_vehicle(i, sample_sea(SEA_CYCLE[i % len(SEA_CYCLE)], rng, params))
    cmd = np.zeros((n, 2))
    for k in range(steps):
        if k % 10 == 0:
            cmd[:, 0] = rng.uniform(-1.0, 1.0, n) * params.max_steering_angle_rad
            cmd[:, 1] = rng.uniform(0.0, 1.0, n)
        sim.step(cmd)
    assert np.all(np.isfinite(sim.state)) and np.all(np.isfinite(sim.wave))
    assert set(np.unique(sim.status)) <= {STATUS_OK, STATUS_CAPSIZE}
    print(f"\n10^6 random steps: {int((sim.status == STATUS_CAPSIZE).sum())} capsized of {n}")
    assert (sim.status == STATUS_CAPSIZE).mean() < 0.02


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"control_dt": 0.125}, r"^control_dt = 0\.125 s must be a positive whole multiple of physics_dt = 0\.05 s$"),
    ({"control_dt": 0.0}, r"^control_dt = 0\.0 s must be a positive whole multiple of physics_dt = 0\.05 s$"),
    ({"control_dt": -0.1}, r"^control_dt = -0\.1 s must be a positive whole multiple of physics_dt = 0\.05 s$"),
    ({"physics_dt": 0.06}, r"^physics_dt = 0\.06 s must be in \(0, 0\.05\]$"),
    ({"physics_dt": 0.0}, r"^physics_dt = 0\.0 s must be in \(0, 0\.05\]$"),
])
def test_simulator_steps_must_nest(kwargs, message):
    from asv_gym.physics import BatchSimulator

    with pytest.raises(ValueError, match=message):
        BatchSimulator(1, **kwargs)
    # whole multiples within rounding are fine: 0.3 s is 6 steps of 0.05 s (0.3 / 0.05 = 5.999...)
    assert BatchSimulator(1, physics_dt=0.05, control_dt=0.3).n_sub == 6
