"""Sea waves: the paper's eq. 10 second-order wave model and the loads it puts on the hull.

Model (Fossen 2021, sec. 10.2.1; paper eq. 10)
-----------------------------------------------
The wave elevation at the hull is the output of

    h(s) = K_w s / (s^2 + 2 lambda w0 s + w0^2),   K_w = 2 lambda w0 sigma,  sigma = sqrt(max S)

driven by white noise. ``w0`` is the spectrum's peak frequency and ``lambda`` is fitted to
the spectrum shape by least squares (``fit_damping_ratio``; ~0.26 for modified
Pierson-Moskowitz, ~0.10 for JONSWAP gamma = 3.3, independent of Hs and Tp).

Choices made where the paper is silent, each tested in ``tests/asv_gym/physics``:

* **Intensity.** Eq. 10 fixes the spectral *shape*; we scale the driving noise so that the
  stationary elevation variance equals the spectrum's zeroth moment m0 = Hs^2 / 16 exactly,
  so 4 std(elevation) = Hs. (With unit-intensity noise the variance is lambda w0 sigma^2,
  which for the fitted lambda is 37 % (MPM) / 32 % (JONSWAP) of m0: the pitfall noted in
  physics.md §3.)
* **Exact discretisation.** In the normalised coordinates z = [w x1, x2] (x2 = elevation,
  x1 its integral, so z1 is the quadrature component with the same variance) the filter is
  z_dot = w [[0, 1], [-1, -2 lambda]] z + [0, K] n. Over a step h it is advanced with the
  closed-form matrix exponential Phi and the process-noise covariance
  Q = P_inf - Phi P_inf Phi^T, P_inf = m0 I, which is exact for any h: the wave statistics
  do not depend on the physics step.
* **Encounter frequency.** The filter runs at w_e = |w0 - w0^2 U cos(beta) / g| (MSS
  ``encounter.m``), beta = wave direction - heading (0 = following sea), U the surge speed,
  recomputed every control step, floored at 0.1 w0.
* **First-order loads (long-wave approximation, physics.md §3).** With the wave number
  k = w0^2 / g, the elevation zeta = z2 and the slope along the wave direction s = k z1
  (a quarter period from the elevation):  Z = -G33 f zeta,  K = -G44 f s sin(beta),
  M = G55 f s cos(beta). f = sinc(k L_p / 2) is the Froude-Krylov average of a harmonic
  wave over the hull's length L_p = L |cos beta| + B |sin beta| projected on the wave
  direction: 1 for waves much longer than the hull, ~0.5 for the paper's literal 6 m waves.
  Surge, sway and yaw first-order loads of a 4 m hull in waves longer than itself are small
  and left out; no RAO table exists for this kayak.
* **Second-order drift.** Mean drift force of a wall-sided body, Faltinsen (1990) eq. 5.27
  asymptote: F = 1/2 rho g a^2 L_f R (1 - exp(-2 k T)), with a = Hs / 2, T the draft,
  L_f = L |sin beta| + B |cos beta| the breadth of the waterline facing the waves (eq. 5.27
  integrates over the weather side: the hull's length in beam seas, its beam in head seas) and
  R the fraction reflected by a round-bilged kayak (an estimate, ``KayakParams``). Its slow
  variation is F (1 + delta), delta a first-order Gauss-Markov process (time constant and
  relative std in ``KayakParams``) clipped to [-1, 1], so the drift is bounded in
  [0, 2F]: Fossen's bounded random walk, stepped exactly once per control step (its
  20 s time constant is 200 control steps). It acts along the wave direction.

Random numbers inside the compiled kernel come from a per-vehicle SplitMix64 stream whose
seed is drawn from the caller's numpy Generator at reset: one seed, one realisation.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numba import njit
from scipy.optimize import minimize_scalar

from .params import GRAVITY_M_S2, P_BWL, P_DRIFT_STD, P_DRIFT_TC, P_G33, P_G44, P_G55, P_LWL, RHO_WATER_KG_M3

SPECTRA = ("mpm", "jonswap")
JONSWAP_GAMMA = 3.3

# Per-vehicle sea vector read by the kernel.
S_W0, S_LAMBDA, S_M0, S_DIR, S_K, S_DRIFT, N_SEA = range(7)
# Per-vehicle wave state: quadrature z1 (m), elevation z2 (m), drift modulation delta (-).
W_Z1, W_Z2, W_DELTA, N_WAVE = range(4)


# ----------------------------------------------------------------------------- spectra
def pm_spectrum(w: np.ndarray, hs_m: float, w0_rad_s: float) -> np.ndarray:
    """Modified Pierson-Moskowitz S(w) = 5/16 Hs^2 w0^4 w^-5 exp(-5/4 (w0/w)^4) (m^2 s/rad).

    Identical to MSS ``waveSpectrum.m`` type 3 (A = 487 Hs^2/T0^4, B = 1949/T0^4).
    """
    w = np.asarray(w, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 5.0 / 16.0 * hs_m**2 * w0_rad_s**4 * w**-5.0 * np.exp(-1.25 * (w0_rad_s / w) ** 4)
    return np.where(w > 0, s, 0.0)


def jonswap_spectrum(w: np.ndarray, hs_m: float, w0_rad_s: float, gamma: float = JONSWAP_GAMMA) -> np.ndarray:
    """JONSWAP (DNV-RP-C205 eq. 3.5.5): (1 - 0.287 ln gamma) S_PM gamma^exp(-(w-w0)^2 / (2 s^2 w0^2)).

    s = 0.07 below and 0.09 above the peak (m^2 s/rad).
    """
    w = np.asarray(w, dtype=float)
    sig = np.where(w <= w0_rad_s, 0.07, 0.09)
    peak = gamma ** np.exp(-((w - w0_rad_s) ** 2) / (2 * sig**2 * w0_rad_s**2))
    return (1 - 0.287 * math.log(gamma)) * pm_spectrum(w, hs_m, w0_rad_s) * peak


def spectrum(kind: str, w: np.ndarray, hs_m: float, w0_rad_s: float) -> np.ndarray:
    if kind == "mpm":
        return pm_spectrum(w, hs_m, w0_rad_s)
    if kind == "jonswap":
        return jonswap_spectrum(w, hs_m, w0_rad_s)
    raise ValueError(f"unknown spectrum {kind!r}; valid: {SPECTRA}")


def filter_psd(w: np.ndarray, w0_rad_s: float, lam: float, sigma: float) -> np.ndarray:
    """|h(jw)|^2 of eq. 10 with K_w = 2 lambda w0 sigma (peaks at sigma^2 at w = w0)."""
    kw = 2 * lam * w0_rad_s * sigma
    return (kw * w) ** 2 / ((w0_rad_s**2 - w**2) ** 2 + (2 * lam * w0_rad_s * w) ** 2)


@cache
def fit_damping_ratio(kind: str) -> float:
    """Least-squares fit of eq. 10's lambda to a spectrum (as MSS ``exLinspec.m`` does).

    The spectra are self-similar in (Hs, w0), so the fit is done once at Hs = 1 m,
    w0 = 1 rad/s over 0.2..4 w0.
    """
    w = np.linspace(0.2, 4.0, 800)
    s = spectrum(kind, w, 1.0, 1.0)
    sigma = math.sqrt(s.max())
    res = minimize_scalar(lambda lam: float(np.sum((filter_psd(w, 1.0, lam, sigma) - s) ** 2)),
                          bounds=(0.01, 1.0), method="bounded", options={"xatol": 1e-6})
    return float(res.x)


# ----------------------------------------------------------------------------- loads
def mean_drift_force_n(hs_m: float, w0_rad_s: float, draft_m: float, length_m: float,
                       reflection: float) -> float:
    """Beam-sea mean drift force amplitude 1/2 rho g (Hs/2)^2 L R (1 - exp(-2 k T)) (N)."""
    k = w0_rad_s**2 / GRAVITY_M_S2
    a = 0.5 * hs_m
    return 0.5 * RHO_WATER_KG_M3 * GRAVITY_M_S2 * a * a * length_m * reflection * (1 - math.exp(-2 * k * draft_m))


@njit(cache=True, inline="always", error_model="numpy")
def encounter_frequency(w0: float, u_m_s: float, beta_rad: float) -> float:
    """w_e = |w0 - w0^2 U cos(beta) / g|, floored at 0.1 w0 (rad/s); beta = 0 following sea."""
    we = abs(w0 - w0 * w0 * u_m_s * math.cos(beta_rad) / GRAVITY_M_S2)
    return max(we, 0.1 * w0)


@njit(cache=True, inline="always", error_model="numpy")
def splitmix64_uniform(rng, i) -> float:
    """Next uniform in (0, 1) of vehicle i's SplitMix64 stream (state rng[i], uint64)."""
    z = rng[i] + np.uint64(0x9E3779B97F4A7C15)
    rng[i] = z
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return (float(z >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always", error_model="numpy")
def normal_pair(rng, i):
    """Two independent standard normals from vehicle i's stream (Box-Muller)."""
    u1 = splitmix64_uniform(rng, i)
    u2 = splitmix64_uniform(rng, i)
    r = math.sqrt(-2.0 * math.log(u1))
    a = 2.0 * math.pi * u2
    return r * math.cos(a), r * math.sin(a)


@njit(cache=True, error_model="numpy")
def wave_filter_coefficients(sea, u_m_s, psi, h):
    """Exact one-step transition of a vehicle's eq. 10 filter at its encounter frequency.

    ``sea`` is the vehicle's sea vector (N_SEA,), ``u_m_s`` its surge speed, ``psi`` its
    heading (rad), ``h`` the step (s).

    Returns (f11, f12, f21, f22, l11, l21, l22): Phi = expm(A h) in closed form for the
    normalised state and the Cholesky factor of Q = m0 (I - Phi Phi^T). The encounter
    frequency is evaluated once per control step (the hull's speed and heading change
    little in 0.1 s) and the transition reused for its physics sub-steps.
    """
    m0 = sea[S_M0]
    w = encounter_frequency(sea[S_W0], u_m_s, sea[S_DIR] - psi)
    lam = sea[S_LAMBDA]
    sd = lam * w
    wd = w * math.sqrt(1.0 - lam * lam)
    e = math.exp(-sd * h)
    c = math.cos(wd * h)
    s = math.sin(wd * h)
    f11 = e * (c + sd / wd * s)
    f12 = e * (w / wd * s)
    f21 = -f12
    f22 = e * (c - sd / wd * s)
    q11 = m0 * (1.0 - f11 * f11 - f12 * f12)
    q21 = -m0 * (f11 * f21 + f12 * f22)
    q22 = m0 * (1.0 - f21 * f21 - f22 * f22)
    l11 = math.sqrt(max(q11, 0.0))
    l21 = q21 / l11 if l11 > 0.0 else 0.0
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return f11, f12, f21, f22, l11, l21, l22


@njit(cache=True, inline="always", error_model="numpy")
def wave_filter_advance(wave, rng, i, coef) -> None:
    """z <- Phi z + L n with n ~ N(0, I): one exact step of the filter.

    ``wave`` is the vehicle's wave state (N_WAVE,), ``rng`` the batch's stream states and
    ``i`` the vehicle's index in it."""
    f11, f12, f21, f22, l11, l21, l22 = coef
    n1, n2 = normal_pair(rng, i)
    z1, z2 = wave[W_Z1], wave[W_Z2]
    wave[W_Z1] = f11 * z1 + f12 * z2 + l11 * n1
    wave[W_Z2] = f21 * z1 + f22 * z2 + l21 * n1 + l22 * n2


@njit(cache=True, inline="always", error_model="numpy")
def drift_advance(wave, rng, i, dt, P) -> None:
    """Exact first-order Gauss-Markov step of the drift modulation over dt, clipped to [-1, 1]."""
    a = math.exp(-dt / P[P_DRIFT_TC])
    n, _ = normal_pair(rng, i)
    d = a * wave[W_DELTA] + P[P_DRIFT_STD] * math.sqrt(1.0 - a * a) * n
    wave[W_DELTA] = min(1.0, max(-1.0, d))


@njit(cache=True, inline="always", error_model="numpy")
def froude_krylov_factor(k: float, cb: float, sb: float, P) -> float:
    """f = sinc(k L_p / 2): a harmonic wave averaged over the hull's length L_p = L |cos beta|
    + B |sin beta| projected on the wave direction (1 for waves much longer than the hull)."""
    xx = 0.5 * k * (P[P_LWL] * abs(cb) + P[P_BWL] * abs(sb))
    return math.sin(xx) / xx if xx > 1e-9 else 1.0


def wave_equilibrium(wave, sea, psi: float, P) -> tuple[float, float, float]:
    """(z, phi, theta) where the first-order loads of ``wave_loads`` on the current wave
    balance the hydrostatic restoring of ``dynamics.state_derivative``: z = -f zeta,
    sin(theta) = f s cos(beta), sin(phi) cos(theta) = -f s sin(beta); zeros in calm water.

    ``wave`` (N_WAVE,) and ``sea`` (N_SEA,) are the vehicle's, ``psi`` its heading.
    """
    if sea[S_M0] <= 0.0:
        return 0.0, 0.0, 0.0
    beta = sea[S_DIR] - psi
    cb, sb = math.cos(beta), math.sin(beta)
    k = sea[S_K]
    f = froude_krylov_factor(k, cb, sb, P)
    slope = f * k * wave[W_Z1]
    theta = math.asin(min(1.0, max(-1.0, slope * cb)))
    phi = math.asin(min(1.0, max(-1.0, -slope * sb / math.cos(theta))))
    return -f * wave[W_Z2], phi, theta


@njit(cache=True, error_model="numpy")
def wave_loads(wave, sea, psi, P, tau) -> None:
    """First-order (heave, roll, pitch) and drift (surge, sway) wave loads on one vehicle.

    ``wave`` (N_WAVE,) and ``sea`` (N_SEA,) are the vehicle's; adds the body-frame loads
    to ``tau`` (6,); see the module docstring for the model.
    """
    if sea[S_M0] <= 0.0:
        return
    beta = sea[S_DIR] - psi
    cb, sb = math.cos(beta), math.sin(beta)
    k = sea[S_K]
    f = froude_krylov_factor(k, cb, sb, P)
    zeta = wave[W_Z2]
    slope = k * wave[W_Z1]
    tau[2] += -P[P_G33] * f * zeta
    tau[3] += -P[P_G44] * f * slope * sb
    tau[4] += P[P_G55] * f * slope * cb
    # S_DRIFT is the beam-sea amplitude (facing length L); scale by the facing length L_f
    lf = P[P_LWL] * abs(sb) + P[P_BWL] * abs(cb)
    drift = sea[S_DRIFT] * (1.0 + wave[W_DELTA]) * lf / P[P_LWL]
    tau[0] += drift * cb
    tau[1] += drift * sb
