"""Wave spectra and their sampling into components (``sea/spectra.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, stats

from asv_gym.physics.sea.spectra import (
    W_HIGH_FACTOR,
    W_LOW_FACTOR,
    cos2s_mean_resultant,
    jonswap_spectrum,
    pm_spectrum,
    sample_directions,
    sample_frequencies,
    spectrum,
)


@pytest.mark.parametrize("spec", [pm_spectrum, jonswap_spectrum])
def test_spectra_have_area_hs2_over_16_and_peak_at_w0(spec):
    hs, w0 = 1.7, 0.9
    w = np.linspace(1e-3, 40.0, 400001)
    s = spec(w, hs, w0)
    m0 = float(np.trapezoid(s, w))
    tol = 1e-3 if spec is pm_spectrum else 0.03  # JONSWAP's (1 - 0.287 ln gamma) is approximate
    assert m0 == pytest.approx(hs**2 / 16, rel=tol)
    assert w[np.argmax(s)] == pytest.approx(w0, abs=1e-3)


def test_pm_matches_mss_form():
    """Modified PM in MSS's (A, B) form: A = 487 Hs^2 / T0^4, B = 1949 / T0^4 (T0 = 2 pi / w0)."""
    hs, w0 = 2.0, 0.8
    t0 = 2 * math.pi / w0
    w = np.linspace(0.3, 4.0, 50)
    mss = 487 * hs**2 / t0**4 * w**-5 * np.exp(-1949 / t0**4 * w**-4)
    ours = pm_spectrum(w, hs, w0)
    band = ours > 0.01 * ours.max()  # MSS rounds 5/16 (2 pi)^4 to 487 and 5/4 (2 pi)^4 to 1949:
    assert np.allclose(ours[band], mss[band], rtol=5e-3)  # 1e-3 relative, amplified where exp() is tiny


@pytest.mark.parametrize("kind", ["mpm", "jonswap"])
def test_sampled_frequencies_follow_the_spectrum(kind):
    """Stratified inverse-CDF sampling: one frequency per equal-energy bin, so (i) every bin
    holds exactly one frequency and (ii) the pooled frequencies are distributed as S(w) / m0 on
    the sampled band: a Kolmogorov-Smirnov test against the spectrum's own CDF (computed here by
    scipy quadrature, independently of the module's table) does not reject at 1 %."""
    w0, n = 1.3, 32
    rng = np.random.default_rng(5)
    draws = np.concatenate([sample_frequencies(kind, w0, n, rng) for _ in range(200)])
    lo, hi = W_LOW_FACTOR * w0, W_HIGH_FACTOR * w0
    assert draws.min() >= lo and draws.max() <= hi
    total = integrate.quad(lambda w: spectrum(kind, w, 1.0, w0), lo, hi, limit=200)[0]

    def cdf(x):
        return np.array([integrate.quad(lambda w: spectrum(kind, w, 1.0, w0), lo, xi, limit=200)[0]
                         for xi in np.atleast_1d(x)]) / total

    sub = draws[::7]  # 915 draws keep quad's cost small
    assert stats.kstest(sub, cdf).pvalue > 0.01
    # one per bin: the k-th sorted frequency of one draw lies in the k-th energy quantile bin
    one = np.sort(sample_frequencies(kind, w0, n, np.random.default_rng(6)))
    q = cdf(one)
    assert np.all(np.floor(q * n - 1e-9).astype(int) == np.arange(n))


def test_frequencies_do_not_repeat_and_depend_on_the_generator():
    a = sample_frequencies("mpm", 1.0, 32, np.random.default_rng(1))
    b = sample_frequencies("mpm", 1.0, 32, np.random.default_rng(1))
    c = sample_frequencies("mpm", 1.0, 32, np.random.default_rng(2))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.unique(a).size == 32


@pytest.mark.parametrize("s", [2.0, 10.0, 40.0])
def test_cos2s_spreading_is_recovered(s):
    """The circular mean of cos(mu - mu0) over sampled directions equals s / (s + 1) (the
    closed-form first moment of the cos-2s law), within 4 standard errors."""
    mu0 = 0.7
    mu = np.concatenate([sample_directions(mu0, s, 64, np.random.default_rng(i)) for i in range(100)])
    c = np.cos(mu - mu0)
    assert np.mean(np.sin(mu - mu0)) == pytest.approx(0.0, abs=4 * np.std(np.sin(mu - mu0)) / math.sqrt(c.size))
    assert np.mean(c) == pytest.approx(cos2s_mean_resultant(s), abs=4 * np.std(c) / math.sqrt(c.size))
    assert cos2s_mean_resultant(10.0) == pytest.approx(10 / 11)


def test_long_crested_directions_are_the_mean():
    rng = np.random.default_rng(3)
    assert np.array_equal(sample_directions(1.1, math.inf, 5, rng), np.full(5, 1.1))
    # the stream advances by the same n uniforms whatever s is
    r1, r2 = np.random.default_rng(3), np.random.default_rng(3)
    sample_directions(0.0, math.inf, 5, r1)
    sample_directions(0.0, 4.0, 5, r2)
    assert r1.uniform() == r2.uniform()


def test_jonswap_peak_value_by_hand():
    """At w = w0: S_PM(w0) = 5/16 Hs^2 / w0 e^{-5/4} = 0.0895327 m^2 s/rad (Hs = 1 m, w0 = 1 rad/s),
    and JONSWAP's S(w0) = (1 - 0.287 ln 3.3) 3.3 S_PM(w0) = 0.657345 * 3.3 * 0.0895327 = 0.194218
    (DNV-RP-C205 eq. 3.5.5, gamma = 3.3 the documented default)."""
    assert pm_spectrum(np.array([1.0]), 1.0, 1.0)[0] == pytest.approx(0.0895327, rel=1e-6)
    assert jonswap_spectrum(np.array([1.0]), 1.0, 1.0)[0] == pytest.approx(0.194218, rel=1e-5)
    assert spectrum("jonswap", np.array([1.0]), 1.0, 1.0)[0] == pytest.approx(0.194218, rel=1e-5)


def test_sampled_frequencies_stay_in_the_documented_band():
    """Components lie in [0.55, 5] w0 (W_LOW_FACTOR, W_HIGH_FACTOR); with 2000 equal-energy bins the
    outermost bins reach close to the band's ends (measured 0.628 / 4.81 w0 for mpm, seed 0):
    the PM spectrum holds 0.2 % of its energy above 5 w0, 4 bins' worth, so a wider band would
    put the top components above 5 w0."""
    for kind in ("mpm", "jonswap"):
        x = sample_frequencies(kind, 1.3, 2000, np.random.default_rng(0)) / 1.3
        assert 0.55 <= x.min() < 0.65 and 4.5 < x.max() <= 5.0, (x.min(), x.max())


def test_default_spreading_is_wind_waves():
    from asv_gym.physics.sea.spectra import DEFAULT_SPREADING_S

    assert DEFAULT_SPREADING_S == 10.0  # s_max = 10 of wind waves (Mitsuyasu et al. 1975), as README says


def test_unknown_spectrum_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"^unknown spectrum 'bretschneider'; valid: \('mpm', 'jonswap'\)$"):
        spectrum("bretschneider", np.array([1.0]), 1.0, 1.0)


def test_spectra_vanish_at_and_below_zero_frequency():
    # w^-5 exp(-5/4 (w0/w)^4) -> 0 as w -> 0+; at w = 0 the formula is inf * 0 = nan: set to 0
    w = np.array([-1.0, 0.0, 1e-3])
    for kind in ("mpm", "jonswap"):
        np.testing.assert_array_equal(spectrum(kind, w, 1.0, 1.0), [0.0, 0.0, 0.0])


def test_cos2s_mean_resultant_closed_form():
    # E[cos(mu - mu0)] = s / (s + 1): 10 / 11 for wind waves, 1 for a long-crested sea (s = inf)
    assert cos2s_mean_resultant(10.0) == pytest.approx(10.0 / 11.0, rel=1e-15)
    assert cos2s_mean_resultant(math.inf) == 1.0
