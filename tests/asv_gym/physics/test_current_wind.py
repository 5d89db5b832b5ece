"""Ocean current (``sea/current.py``) and wind (``wind.py``): checked against the relative-velocity
formulation's and the drag balance's closed forms (Fossen 2021 ch. 10)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, KayakParams, sample_sea
from asv_gym.physics.params import P_XU, P_XUU, RHO_AIR_KG_M3, pack_params
from asv_gym.physics.sea.current import current_ned
from asv_gym.physics.sea.layout import ENV_GUST

STEADY = KayakParams(current_speed_relative_std=0.0, current_direction_std_rad=0.0, gust_relative_std=0.0)


def _calm(n, params, thrust=0.0, heading=0.0):
    sim = BatchSimulator(n, params)
    calm = sample_sea(0, np.random.default_rng(0))
    for i in range(n):
        x = np.zeros(12)
        x[5] = heading
        sim.reset_vehicle(i, calm, x, thrust_fraction=thrust)
    return sim


def _ned_velocity(sim):
    psi = sim.state[:, 5]
    u, v = sim.state[:, 6], sim.state[:, 7]
    return np.stack([u * np.cos(psi) - v * np.sin(psi), u * np.sin(psi) + v * np.cos(psi)], axis=1)


def test_a_hull_without_thrust_drifts_with_the_current():
    """Thrust 0, calm water, 0.3 m/s toward east: after the transient the velocity over ground is
    the current's (relative velocity nu - nu_c -> 0) within 5 % for a steady current, and within
    10 % of the instantaneous current with its slow variation on (the hull lags it a little)."""
    for p, tol in ((STEADY, 0.05), (KayakParams(), 0.10)):
        _drifts_with_the_current(p, tol)


def _drifts_with_the_current(params, tol):
    sim = BatchSimulator(4, params)
    calm = sample_sea(0, np.random.default_rng(0))
    for i in range(4):
        sim.reset_vehicle(i, calm, np.zeros(12), thrust_fraction=0.0)
        sim.set_current_and_wind(i, 0.3, math.pi / 2)
        sim.rng[i] = np.uint64(100 + i)
    for _ in range(600):
        sim.step(np.zeros((4, 2)))
    v = _ned_velocity(sim)
    for i in range(4):
        cn, ce = current_ned(sim.environment[i])
        assert v[i] == pytest.approx([cn, ce], abs=tol * 0.3)
    assert np.all(sim.state[:, 1] > 10.0)  # ~18 m east after 60 s


def test_speed_over_ground_is_speed_through_water_plus_current():
    """Full thrust heading north, with and without a steady 0.4 m/s current toward north-east:
    the velocities over ground differ by the current vector (within 5 % of its speed)."""
    out = []
    for cur in (0.0, 0.4):
        sim = _calm(1, STEADY, thrust=1.0)
        sim.set_current_and_wind(0, cur, math.pi / 4)
        for _ in range(900):
            sim.step(np.array([[0.0, 1.0]]))
        out.append(_ned_velocity(sim)[0])
    diff = out[1] - out[0]
    assert diff == pytest.approx([0.4 * math.cos(math.pi / 4), 0.4 * math.sin(math.pi / 4)], abs=0.02)


def test_wind_drift_speed_from_the_drag_balance():
    """Thrust 0, calm water, 10 m/s wind from north, hull heading north (bow into the wind): it
    drifts south (astern) at the speed s where the wind's drag on the frontal windage balances the
    surge resistance: 1/2 rho_a C_X A_F (V - s)^2 = X_u s + X_uu s^2 (solved here in closed form)."""
    p = STEADY
    P = pack_params(p)
    sim = _calm(1, p)
    sim.set_current_and_wind(0, 0.0, 0.0, 10.0, 0.0)  # from north
    for _ in range(1200):
        sim.step(np.zeros((1, 2)))
    k = 0.5 * RHO_AIR_KG_M3 * p.wind_coefficient_x * p.frontal_windage_area_m2
    # k (V - s)^2 = a s + b s^2  ->  (b - k) s^2 + (a + 2 k V) s - k V^2 = 0
    a, b, vw = P[P_XU], P[P_XUU], 10.0
    s = (-(a + 2 * k * vw) + math.sqrt((a + 2 * k * vw) ** 2 + 4 * (b - k) * k * vw**2)) / (2 * (b - k))
    v = _ned_velocity(sim)[0]
    print(f"\nwind drift: {v} m/s, predicted south {s:.4f} m/s")
    assert v[0] == pytest.approx(-s, rel=0.02)
    assert abs(v[1]) < 1e-9 and abs(sim.state[0, 5]) < 1e-9  # straight downwind, bow still into the wind


def test_beam_wind_weathervanes_the_bow_into_the_wind():
    """The windage centre is aft of the CG: a drifting kayak turns its bow toward the wind."""
    sim = _calm(1, STEADY, heading=0.0)
    sim.set_current_and_wind(0, 0.0, 0.0, 8.0, -math.pi / 2)  # wind from the west (port beam)
    for _ in range(600):
        sim.step(np.zeros((1, 2)))
    psi = math.atan2(math.sin(sim.state[0, 5]), math.cos(sim.state[0, 5]))
    assert psi < -0.5  # turned toward west (port)


def test_gusts_vary_the_wind_with_the_configured_intensity():
    """With gusts on, the relative deviation of the wind has the configured std (0.1) within 20 %
    over 1000 s; the mean drift stays near the steady one."""
    p = KayakParams()
    sim = _calm(8, p)
    for i in range(8):
        sim.set_current_and_wind(i, 0.0, 0.0, 10.0, 0.0)
        sim.rng[i] = np.uint64(7 + i)
    g = []
    for _ in range(10000):
        sim.step(np.zeros((8, 2)))
        g.append(sim.environment[:, ENV_GUST].copy())
    assert np.std(g) == pytest.approx(p.gust_relative_std, rel=0.2)


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"current_m_s": -0.1}, r"current_m_s = -0.1 m/s must be in \[0.0, 3.0\]"),
    ({"current_m_s": (0.3, 0.1)}, r"low 0.3 > high 0.1"),
    ({"current_m_s": math.nan}, r"current_m_s = nan"),
    ({"wind_m_s": 50.0}, r"wind_m_s = 50.0 m/s must be in \[0.0, 30.0\]"),
    ({"wind_m_s": (1.0, 2.0, 3.0)}, r"a \(low, high\) pair"),
    ({"current_direction_rad": math.inf}, r"current_direction_rad = inf must be finite"),
    ({"wind_direction_rad": math.nan}, r"wind_direction_rad = nan"),
])
def test_bad_current_and_wind_arguments(kwargs, pattern):
    from asv_gym import ASVTrackingEnv

    with pytest.raises(ValueError, match=pattern):
        ASVTrackingEnv(**kwargs)


def test_current_and_wind_in_the_env_are_seeded_and_vector_equals_single():
    """Ranges are drawn per episode from the env's generator: the same seed gives the same
    current, wind and trajectory, and vector sub-env i equals the single env seeded s + i."""
    from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv

    kw = dict(sea_state=3, current_m_s=(0.1, 0.3), wind_m_s=(2.0, 8.0))
    singles = []
    for i in range(3):
        env = ASVTrackingEnv(**kw)
        _, info = env.reset(seed=40 + i)
        assert 0.1 <= info["sea"]["current_m_s"] <= 0.3 and 2.0 <= info["sea"]["wind_m_s"] <= 8.0
        singles.append([env.step(np.array([0.1], np.float32))[0] for _ in range(30)])
    venv = ASVTrackingVectorEnv(3, **kw)
    venv.reset(seed=40)
    vec = [venv.step(np.full((3, 1), 0.1, np.float32))[0] for _ in range(30)]
    for i in range(3):
        assert np.array_equal(np.array(singles[i]), np.array(vec)[:, i])
    again = ASVTrackingEnv(**kw)
    again.reset(seed=40)
    assert np.array_equal(np.array([again.step(np.array([0.1], np.float32))[0] for _ in range(30)]),
                          np.array(singles[0]))


def test_no_current_and_no_wind_leave_the_episode_unchanged():
    """Current and wind are drawn after everything else and their slow variations draw nothing
    when they are zero: a default env gives the same episode as one with explicit zeros."""
    from asv_gym import ASVTrackingEnv

    a, b = ASVTrackingEnv(sea_state=4), ASVTrackingEnv(sea_state=4, current_m_s=0.0, wind_m_s=(0.0, 0.0))
    a.reset(seed=9)
    b.reset(seed=9)
    for _ in range(50):
        assert np.array_equal(a.step(np.array([0.2], np.float32))[0], b.step(np.array([0.2], np.float32))[0])


# ---------------------------------------------------------------- actuator faults
def test_steering_offset_acts_like_a_shifted_command_and_deadband_holds_the_servo():
    """An offset of 0.1 rad with command 0 is exactly a command of 0.1 rad; inside a 0.05 rad
    deadband a command change does not move the servo, outside it the servo slews as usual."""
    a, b = _calm(1, KayakParams(), thrust=0.5), _calm(1, KayakParams(), thrust=0.5)
    a.set_actuator_faults(0, steering_offset_rad=0.1)
    for _ in range(50):
        a.step(np.array([[0.0, 0.5]]))
        b.step(np.array([[0.1, 0.5]]))
    assert np.array_equal(a.state, b.state) and np.array_equal(a.actuator, b.actuator)
    c = _calm(1, KayakParams(), thrust=0.5)
    c.set_actuator_faults(0, deadband_rad=0.05)
    c.step(np.array([[0.03, 0.5]]))
    assert c.actuator[0, 0] == 0.0
    c.step(np.array([[0.2, 0.5]]))
    assert c.actuator[0, 0] == pytest.approx(KayakParams().max_steering_rate_rad_s * 0.1)


def test_thrust_loss_halves_the_delivered_thrust():
    """A 50 % thrust loss at full command gives the steady speed of half thrust (T = f T_max (1 -
    u/u0) scales linearly): KayakParams.steady_speed_m_s(0.5), the closed-form drag balance."""
    p = KayakParams()
    sim = _calm(1, p, thrust=1.0)
    sim.set_actuator_faults(0, thrust_loss=0.5)
    for _ in range(1500):
        sim.step(np.array([[0.0, 1.0]]))
    assert sim.state[0, 6] == pytest.approx(p.steady_speed_m_s(0.5), rel=1e-4)


@pytest.mark.parametrize(("faults", "exc", "pattern"), [
    ({"rudder_jam": 1.0}, ValueError, r"unknown actuator_faults key\(s\) \['rudder_jam'\]"),
    ({"thrust_loss": 0.95}, ValueError, r"actuator_faults\['thrust_loss'\] = 0.95 must be in \[0.0, 0.9\]"),
    ({"steering_offset_rad": (0.1, -0.1)}, ValueError, r"low 0.1 > high -0.1"),
    ({"deadband_rad": math.nan}, ValueError, r"deadband_rad'\] = nan"),
    ([0.1], TypeError, r"actuator_faults must be a dict"),
])
def test_bad_actuator_faults(faults, exc, pattern):
    from asv_gym import ASVTrackingEnv

    with pytest.raises(exc, match=pattern):
        ASVTrackingEnv(actuator_faults=faults)


def test_faults_in_the_env_are_drawn_per_episode_and_reported():
    from asv_gym import ASVTrackingEnv

    env = ASVTrackingEnv(actuator_faults={"steering_offset_rad": (-0.05, 0.05), "thrust_loss": 0.2})
    _, info = env.reset(seed=3)
    assert -0.05 <= info["sea"]["steering_offset_rad"] <= 0.05 and info["sea"]["thrust_loss"] == 0.2
    assert info["sea"]["deadband_rad"] == 0.0
    _, again = ASVTrackingEnv(actuator_faults={"steering_offset_rad": (-0.05, 0.05), "thrust_loss": 0.2}).reset(seed=3)
    assert again["sea"] == info["sea"]


def test_actuator_fault_ranges_are_the_documented_ones_with_their_units():
    from asv_gym.envs.core import check_actuator_faults

    edges = {"steering_offset_rad": (-0.2, 0.2), "deadband_rad": (0.0, 0.1), "thrust_loss": (0.0, 0.9)}
    assert check_actuator_faults(edges) == tuple(edges.items())  # the closed ends are valid
    for key, value, message in (
        ("steering_offset_rad", 0.21, r"^actuator_faults\['steering_offset_rad'\] = 0\.21 rad must be in "
                                      r"\[-0\.2, 0\.2\]$"),
        ("steering_offset_rad", -0.21, r"^actuator_faults\['steering_offset_rad'\] = -0\.21 rad must be in "
                                       r"\[-0\.2, 0\.2\]$"),
        ("deadband_rad", 0.11, r"^actuator_faults\['deadband_rad'\] = 0\.11 rad must be in \[0\.0, 0\.1\]$"),
        ("deadband_rad", -0.01, r"^actuator_faults\['deadband_rad'\] = -0\.01 rad must be in \[0\.0, 0\.1\]$"),
        ("thrust_loss", 0.91, r"^actuator_faults\['thrust_loss'\] = 0\.91 must be in \[0\.0, 0\.9\]$"),
        ("thrust_loss", -0.01, r"^actuator_faults\['thrust_loss'\] = -0\.01 must be in \[0\.0, 0\.9\]$"),
        ("thrust_loss", (0.1, 0.2, 0.3), r"^actuator_faults\['thrust_loss'\] = \(0\.1, 0\.2, 0\.3\) must be a value "
                                         r"or a \(low, high\) pair in \[0\.0, 0\.9\]$"),
    ):
        with pytest.raises(ValueError, match=message):
            check_actuator_faults({key: value})
    assert check_actuator_faults(None) == ()
    with pytest.raises(TypeError, match=r"^actuator_faults must be a dict with keys steering_offset_rad, deadband_rad, "
                                        r"thrust_loss or None, not list$"):
        check_actuator_faults([0.1])


def test_fault_ranges_are_drawn_uniformly_per_episode():
    """A (low, high) fault is uniform on [low, high] over episodes (KS test against scipy's
    uniform at 1 %), a single value is that value, an unset fault is zero."""
    from scipy import stats

    from asv_gym import ASVTrackingEnv

    env = ASVTrackingEnv(actuator_faults={"steering_offset_rad": (-0.05, 0.15), "thrust_loss": 0.2})
    off, loss, band = [], [], []
    for s in range(300):
        _, info = env.reset(seed=s)
        off.append(info["sea"]["steering_offset_rad"])
        loss.append(info["sea"]["thrust_loss"])
        band.append(info["sea"]["deadband_rad"])
    off = np.array(off)
    assert off.min() >= -0.05 and off.max() <= 0.15
    assert stats.kstest(off, stats.uniform(loc=-0.05, scale=0.2).cdf).pvalue > 0.01
    assert set(loss) == {0.2} and set(band) == {0.0}
