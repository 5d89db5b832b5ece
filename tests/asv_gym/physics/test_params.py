"""KayakParams: validation and the derived hydrostatics / speeds against physics.md sec. 2."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest

from asv_gym.physics import KayakParams
from asv_gym.physics.params import GRAVITY_M_S2, N_PARAMS, RHO_WATER_KG_M3, pack_params


@pytest.mark.parametrize("name,value", [("mass_kg", -52.0), ("gm_transverse_m", -0.1),
                                        ("surge_time_constant_s", -1.0), ("max_thrust_n", -150.0)])
def test_negative_value_raises_naming_the_field(name, value):
    with pytest.raises(ValueError, match=name):
        KayakParams(**{name: value})


@pytest.mark.parametrize("name", ["mass_kg", "roll_damping_ratio", "thruster_x_m", "max_pitch_rad"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_value_raises_naming_the_field(name, value):
    with pytest.raises(ValueError, match=name):
        KayakParams(**{name: value})


@pytest.mark.parametrize("name", ["mass_kg", "waterline_length_m", "max_thrust_n", "thrust_time_constant_s"])
def test_zero_where_a_positive_value_is_needed_raises(name):
    with pytest.raises(ValueError, match=name):
        KayakParams(**{name: 0.0})


def test_steering_limit_must_stay_below_a_right_angle():
    with pytest.raises(ValueError, match="max_steering_angle_rad"):
        KayakParams(max_steering_angle_rad=math.pi / 2)


def test_thruster_lever_arm_may_be_negative_and_defaults_are_valid():
    p = KayakParams(thruster_x_m=-1.8)
    assert p.thruster_x_m == -1.8
    d = KayakParams().to_dict()
    assert set(d) == {f.name for f in fields(KayakParams)}
    assert all(math.isfinite(v) for v in d.values())
    assert pack_params(KayakParams()).shape == (N_PARAMS,)


def test_hydrostatics_match_physics_md(params):
    """Unmanned 52 kg load case: draft ~4.8 cm, GM_T 0.68 m (physics.md sec. 2)."""
    assert params.displacement_m3 == pytest.approx(52.0 / 1025.0)
    assert params.draft_m == pytest.approx(0.048, abs=0.002)
    assert params.inertia_kg_m2[0] == pytest.approx(52.0 * 0.248**2)


def test_natural_periods_formula_and_ballpark(params):
    """T_i = 2 pi sqrt(M_ii / G_ii) with M_ii = (1 + added-mass fraction) * rigid term, G from
    the hull data; physics.md gives 0.54 / 0.66 / 0.41 s for heave / roll / pitch (estimates):
    all must lie in 0.4-0.7 s."""
    p = params
    rg = RHO_WATER_KG_M3 * GRAVITY_M_S2
    L, B, m = p.waterline_length_m, p.waterline_beam_m, p.mass_kg
    g33 = rg * p.waterplane_coefficient * L * B
    g44 = m * GRAVITY_M_S2 * p.gm_transverse_m
    g55 = rg * p.pitch_waterplane_inertia_factor * p.waterplane_coefficient * L**3 * B / 12.0
    m33 = m * (1 + p.added_mass_heave_frac)
    m44 = m * p.roll_gyration_radius_m**2 * (1 + p.added_mass_roll_frac)
    m55 = m * p.pitch_gyration_radius_m**2 * (1 + p.added_mass_pitch_frac)
    expected = [2 * math.pi * math.sqrt(mm / g) for mm, g in ((m33, g33), (m44, g44), (m55, g55))]
    assert p.natural_periods_s == pytest.approx(expected, rel=1e-12)
    for t in p.natural_periods_s:
        assert 0.4 <= t <= 0.7
    assert p.natural_periods_s[1] == pytest.approx(0.66, abs=0.02)  # roll, physics.md


def test_steady_speed_and_thrust_match_the_documented_top_speed(params):
    """Full thrust: 2.19 m/s (physics.md, Torqeedo Ultralight on a kayak), where the delivered
    thrust is ~80 N; half thrust is slower but more than half as fast (quadratic drag)."""
    assert params.steady_speed_m_s(1.0) == pytest.approx(2.19, rel=0.01)
    assert params.thrust_n(1.0, 2.19) == pytest.approx(80.0, rel=0.03)
    assert params.thrust_n(1.0, 0.0) == 150.0
    u_half = params.steady_speed_m_s(0.5)
    assert 0.5 * 2.19 < u_half < 2.19
    assert params.steady_speed_m_s(0.0) == 0.0
