"""KayakParams: validation and the derived hydrostatics / speeds against docs/sources.md sec. 2."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest

from asv_gym.physics import KayakParams
from asv_gym.physics.params import GRAVITY_M_S2, N_PARAMS, RHO_WATER_KG_M3, pack_params, params_for_env_version


@pytest.mark.parametrize("name,value", [("mass_kg", -52.0), ("roll_viscous_damping_ratio", -0.1),
                                        ("surge_time_constant_s", -1.0), ("max_thrust_n", -150.0)])
def test_negative_value_raises_naming_the_field(name, value):
    with pytest.raises(ValueError, match=name):
        KayakParams(**{name: value})


@pytest.mark.parametrize("name", ["mass_kg", "roll_viscous_damping_ratio", "thruster_x_m", "max_pitch_rad"])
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
    assert d.pop("hydro_database") is None  # the shipped database
    assert d.pop("max_roll_rad") is None  # capsize at the GZ curve's vanishing angle
    # the model switches: v1's choices by default (params.ENV_VERSION_PARAMS)
    assert {k: d.pop(k) for k in ("coriolis_rotation", "radiation_model", "heave_viscous_velocity",
                                  "wave_phase_position", "water_velocity_at")} == {
        "coriolis_rotation": "body", "radiation_model": "natural", "heave_viscous_velocity": "relative",
        "wave_phase_position": "hull", "water_velocity_at": "cg"}
    assert all(math.isfinite(v) for v in d.values())
    assert pack_params(KayakParams()).shape == (N_PARAMS,)


def test_model_switches_are_checked():
    for name in ("coriolis_rotation", "radiation_model", "heave_viscous_velocity", "wave_phase_position",
                 "water_velocity_at"):
        with pytest.raises(ValueError, match=name):
            KayakParams(**{name: "other"})
    with pytest.raises(ValueError, match="radiation_max_order"):
        KayakParams(radiation_max_order=9)
    with pytest.raises(ValueError, match="unknown env version"):
        params_for_env_version(7)


def test_hydrostatics_come_from_the_database(params):
    """Unmanned 52 kg load case: the database floats exactly the configured mass, at a draft of
    4.5-5 cm (docs/sources.md's Otter-style estimate: ~4.8 cm)."""
    assert params.displacement_m3 * RHO_WATER_KG_M3 == pytest.approx(52.0, rel=1e-3)
    assert params.draft_m == pytest.approx(0.048, abs=0.004)
    assert params.inertia_kg_m2[0] == pytest.approx(52.0 * 0.248**2)
    assert params.restoring_n[0] == pytest.approx(RHO_WATER_KG_M3 * GRAVITY_M_S2 * params.waterplane_area_m2,
                                                   rel=1e-6)


def test_a_mass_that_does_not_float_the_database_hull_is_refused():
    with pytest.raises(ValueError, match="mass_kg = 80.0 does not float the hull"):
        KayakParams(mass_kg=80.0)
    with pytest.raises(TypeError, match="hydro_database"):
        KayakParams(hydro_database=3)


def test_natural_periods_use_the_added_mass_at_the_natural_frequency(params):
    """T_i = 2 pi sqrt((M_RB,ii + A_ii(w_n)) / C_ii) with w_n = 2 pi / T_i: the fixed point is
    consistent with the database's A(w) (recomputed here with numpy), and the radiation damping
    is the database's B(w_n). Heave, roll and pitch periods lie in 0.7-1.1 s (docs/sources.md's
    Otter-style estimates, 0.54 / 0.66 / 0.41 s, had no frequency-dependent added mass)."""
    import numpy as np

    p = params
    db = p.hydro
    rigid = [p.mass_kg, p.inertia_kg_m2[0], p.inertia_kg_m2[1]]
    for j, (i, t) in enumerate(zip((2, 3, 4), p.natural_periods_s, strict=True)):
        wn = 2 * math.pi / t
        a = float(np.interp(wn, db.omega_rad_s, db.added_mass[:, i, i]))
        b = float(np.interp(wn, db.omega_rad_s, db.radiation_damping[:, i, i]))
        assert p.mass_matrix_diag[i] == pytest.approx(rigid[j] + a, rel=1e-6)
        assert t == pytest.approx(2 * math.pi * math.sqrt((rigid[j] + a) / db.restoring[i, i]), rel=1e-9)
        assert p.radiation_damping_diag[i] == pytest.approx(b, rel=1e-6)
        assert 0.7 <= t <= 1.1
    # manoeuvring DOFs: the lowest tabulated frequency, no radiation damping
    for i in (0, 1, 5):
        assert p.added_mass_diag[i] == pytest.approx(db.added_mass[0, i, i])
        assert p.radiation_damping_diag[i] == 0.0
    assert KayakParams(added_mass_scale=0.0).added_mass_diag.tolist() == [0.0] * 6


def test_steady_speed_and_thrust_match_the_documented_top_speed(params):
    """Full thrust: 2.19 m/s (docs/sources.md, Torqeedo Ultralight on a kayak), where the delivered
    thrust is ~80 N; half thrust is slower but more than half as fast (quadratic drag)."""
    assert params.steady_speed_m_s(1.0) == pytest.approx(2.19, rel=0.01)
    assert params.thrust_n(1.0, 2.19) == pytest.approx(80.0, rel=0.03)
    assert params.thrust_n(1.0, 0.0) == 150.0
    u_half = params.steady_speed_m_s(0.5)
    assert 0.5 * 2.19 < u_half < 2.19
    assert params.steady_speed_m_s(0.0) == 0.0


def test_capsize_angle_is_the_gz_curves_vanishing_angle(params):
    """By default a capsize is flagged where the hull's GZ curve falls back to zero (the angle
    of vanishing stability, here found by numpy on the database's curve), not at an arbitrary
    limit; an explicit max_roll_rad overrides it."""
    import numpy as np

    db = params.hydro
    after = np.nonzero((db.gz_heel_rad > 0.1) & (db.gz_m <= 0.0))[0][0]
    assert db.gz_heel_rad[after - 1] <= params.capsize_roll_rad <= db.gz_heel_rad[after]
    assert math.radians(60) < params.capsize_roll_rad < math.radians(100)
    assert KayakParams(max_roll_rad=1.0).capsize_roll_rad == 1.0


def test_numpy_scalars_are_accepted_as_python_numbers_and_absurd_values_refused():
    """Hardening round 2: np.float32 was refused as 'not a number'; added_mass_scale=1e300 loaded."""
    import numpy as np

    p = KayakParams(mass_kg=np.float32(52.0), added_mass_scale=np.float64(0.5))
    assert type(p.mass_kg) is float and p.mass_kg == 52.0 and type(p.added_mass_scale) is float
    with pytest.raises(ValueError, match=r"KayakParams.added_mass_scale = 1e\+300 must be in \[-1000, 1000\]"):
        KayakParams(added_mass_scale=1e300)
    with pytest.raises(TypeError, match="KayakParams.mass_kg = array.* must be a number, not ndarray"):
        KayakParams(mass_kg=np.array([52.0]))
