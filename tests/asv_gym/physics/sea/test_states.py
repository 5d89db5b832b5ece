"""Sea states: WMO codes 0-6 and the paper presets (``sea/states.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import SEA_STATES, get_sea_state, sample_sea
from asv_gym.physics.sea.filter import fit_damping_ratio
from asv_gym.physics.sea.spectra import DEFAULT_SPREADING_S

HS_RANGES = {0: (0.0, 0.0), 1: (0.0, 0.1), 2: (0.1, 0.5), 3: (0.5, 1.25), 4: (1.25, 2.5), 5: (2.5, 4.0),
             6: (4.0, 6.0)}  # docs/sources.md sec. 3


@pytest.mark.parametrize("bad", [7, -1, "7", "rough", "Paper", 3.5, True, None])
def test_unknown_sea_state_raises_naming_the_valid_ones(bad, params):
    for call in (lambda: get_sea_state(bad), lambda: sample_sea(bad, np.random.default_rng(0), params)):
        with pytest.raises(ValueError) as e:
            call()
        msg = str(e.value)
        assert "0-6" in msg and "'paper'" in msg and "'paper_consistent'" in msg, msg


@pytest.mark.parametrize("key", [3, "3", np.int64(3)])
def test_codes_look_up_by_int_or_string(key):
    assert get_sea_state(key) is SEA_STATES["3"]


@pytest.mark.parametrize("code", list(HS_RANGES))
def test_sampled_hs_lies_in_the_code_range_and_peak_follows_pm(code, params):
    lo, hi = HS_RANGES[code]
    assert get_sea_state(code).hs_range_m == (lo, hi)
    rng = np.random.default_rng(100 + code)
    seas = [sample_sea(code, rng, params) for _ in range(300)]
    hs = np.array([s.hs_m for s in seas])
    assert np.all(hs >= lo) and np.all(hs <= hi)
    if hi > lo:  # uniform over the range: the draws cover it
        assert hs.min() < lo + 0.05 * (hi - lo) and hs.max() > hi - 0.05 * (hi - lo)
    for s in seas:
        assert s.code == code and s.spectrum == "mpm"
        assert -math.pi <= s.direction_rad <= math.pi
        if s.hs_m > 0:
            # fully developed PM: w0 sqrt(Hs) = 1.25, Tp ~ 5.03 sqrt(Hs)
            assert s.w0_rad_s * math.sqrt(s.hs_m) == pytest.approx(1.25)
            assert s.tp_s == pytest.approx(5.03 * math.sqrt(s.hs_m), rel=0.01)
            assert s.damping_ratio == fit_damping_ratio("mpm")
            assert s.frequencies_rad_s.size == 32
            # equal-energy components: sum a_k^2 / 2 = m0 = Hs^2 / 16 exactly
            assert float(np.sum(s.amplitudes_m**2) / 2) == pytest.approx(s.hs_m**2 / 16, rel=1e-12)
        else:
            assert s.w0_rad_s == 0 and s.frequencies_rad_s.size == 0


def test_paper_presets(params):
    """'paper': the paper's day taken literally, Hs 0.8 m and 0.5 Hz (w0 = pi); 'paper_consistent':
    Hs 0.43 m and w0 sqrt(Hs) = 1.75; both JONSWAP (gamma 3.3)."""
    s = sample_sea("paper", np.random.default_rng(0), params)
    assert s.hs_m == 0.8 and s.w0_rad_s == math.pi and s.tp_s == pytest.approx(2.0)
    assert s.spectrum == "jonswap" and s.damping_ratio == fit_damping_ratio("jonswap")
    c = sample_sea("paper_consistent", np.random.default_rng(0), params)
    assert c.hs_m == 0.43 and c.w0_rad_s * math.sqrt(0.43) == pytest.approx(1.75)
    assert c.spectrum == "jonswap"
    # literal 0.5 Hz sea: wavelength 2 pi g / w0^2 ~ 6.2 m (docs/sources.md sec. 3)
    assert 2 * math.pi / s.wavenumber_rad_m == pytest.approx(6.24, abs=0.05)


def _same(a, b) -> bool:
    return (a.info() == b.info() and a.noise_seed == b.noise_seed
            and all(np.array_equal(getattr(a, k), getattr(b, k))
                    for k in ("frequencies_rad_s", "directions_rad", "amplitudes_m", "phases_rad")))


def test_realisation_is_a_function_of_the_generator(params):
    """Same seed -> same realisation, components included; a fixed direction leaves Hs, the
    noise seed and the component frequencies and phases unchanged (the draw order is fixed);
    different seeds -> different realisations."""
    a = sample_sea(4, np.random.default_rng(9), params)
    b = sample_sea(4, np.random.default_rng(9), params)
    assert _same(a, b)
    d = sample_sea(4, np.random.default_rng(9), params, direction_rad=1.0)
    assert d.direction_rad == 1.0 and d.hs_m == a.hs_m and d.noise_seed == a.noise_seed
    assert np.array_equal(d.frequencies_rad_s, a.frequencies_rad_s) and np.array_equal(d.phases_rad, a.phases_rad)
    c = sample_sea(4, np.random.default_rng(10), params)
    assert c.noise_seed != a.noise_seed and c.hs_m != a.hs_m
    assert not np.array_equal(c.phases_rad, a.phases_rad)


def test_wave_model_and_component_count_choices(params):
    """The filter model draws no components; the spectral model draws exactly n; an unknown
    model is a ValueError naming the valid ones."""
    f = sample_sea(3, np.random.default_rng(1), params, wave_model="filter")
    assert f.wave_model == "filter" and f.frequencies_rad_s.size == 0
    s = sample_sea(3, np.random.default_rng(1), params, n_components=7)
    assert s.frequencies_rad_s.size == 7 and s.spreading_s == DEFAULT_SPREADING_S
    with pytest.raises(ValueError, match="'filter', 'spectral'"):
        sample_sea(3, np.random.default_rng(1), params, wave_model="jonswap")


def test_peak_period_is_two_pi_over_the_peak_frequency_and_zero_in_calm_water(params):
    calm = sample_sea(0, np.random.default_rng(0), params)
    assert calm.w0_rad_s == 0.0 and calm.tp_s == 0.0
    sea = sample_sea(4, np.random.default_rng(0), params)
    assert sea.tp_s == pytest.approx(2 * math.pi / sea.w0_rad_s, rel=1e-15)
