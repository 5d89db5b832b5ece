"""First-order wave loads, elevation and water velocity at the hull, in the compiled kernel.

Both wave models share the hydrodynamic database's excitation X_i(w, beta) (``hull.database``;
body frame x forward, y starboard, z down, about the CG; per unit amplitude, with the elevation
at the CG zeta = a cos(theta) the load is a Re(X_i e^{i theta})).

**Spectral model** (``wave_model="spectral"``; Fossen 2021 sec. 10.2, MSS ``waveForceRAO.m``):
a sum of N harmonic components (``spectra.py`` draws them), each with its own frequency w_k,
direction mu_k, amplitude a_k and phase eps_k:

    theta_k(t, x, y) = w_k t - k_k (x cos mu_k + y sin mu_k) + eps_k
    zeta     = sum_k a_k cos theta_k                                   elevation at the CG (m)
    tau_i    = sum_k a_k (Re X_i(w_k, beta_k) cos theta_k - Im X_i(w_k, beta_k) sin theta_k)
    u_water  = sum_k w_k a_k e^{-k_k T/2} cos theta_k [cos mu_k, sin mu_k],
    w_water  = sum_k w_k a_k e^{-k_k T/2} sin theta_k                  (NED, down)

and the same water velocity averaged over the waterline length L (``waterline_mean_factor``):
each component's times its mean over x in [-L/2, L/2] along the hull, sin(z_k) / z_k with
z_k = k_k L cos(beta_k) / 2 (the strips' orbital velocity with each strip's phase, at the CG's
depth factor): 1 in long waves and in beam seas, ~0 where a wave is as short as the hull.

with beta_k = mu_k - psi. The phase is taken at the hull's position, so forward speed gives the
encounter frequency by itself, following seas included. X is interpolated bilinearly in
(w, beta) from the database when the heading has changed by more than 1 deg; the phases are
evaluated at every physics sub-step.

**Roll.** The Froude-Krylov part of the roll moment is the hydrostatic pressure of the
sloping surface: linear theory writes it as C44 phi_w, phi_w the wave's effective roll slope,
which grows without bound with the slope, while the hull's real righting moment saturates
(its GZ curve). So it is kept apart (``W_KFK``) and the dynamics take the roll righting moment
about the wave slope, -rho g V GZ(phi - phi_w) with phi_w = K_FK / C44 (``dynamics.py``): the
same as the linear loads at small angles, and a capsize happens when the hull's roll *relative to
the water* passes the GZ curve's vanishing angle.

**Filter model** (``wave_model="filter"``): eq. 10 (``filter.py``), loads from its low-passed
elevation with X at the peak frequency (row 0 of the component table).
"""

from __future__ import annotations

import math

from numba import njit

from ..kinematics import wrap_angle_rad
from ..params import P_LWL, P_WATER_LMEAN
from .drift import facing_length_m
from .layout import (
    CP_A,
    CP_AC,
    CP_AS,
    CP_CMU,
    CP_DECAY,
    CP_DRIFT,
    CP_EPS,
    CP_FW,
    CP_J,
    CP_K,
    CP_LMEAN,
    CP_MU,
    CP_SMU,
    CP_W,
    CP_X,
    S_W0,
    W_DFX,
    W_DFY,
    W_KFK,
    W_KFKL,
    W_LP1,
    W_LP2,
    W_PSI_X,
    W_UE,
    W_UEL,
    W_UN,
    W_UNL,
    W_WD,
    W_WDL,
    W_Z1,
    W_Z2,
)

TWO_PI = 2.0 * math.pi
HEADING_TOLERANCE_RAD = math.radians(1.0)
# Cody-Waite split of pi/2 for the argument reduction of ``fast_sincos``
_PIO2_HI = 1.5707963267341256
_PIO2_LO = 6.077100506506192e-11
_TWO_OVER_PI = 0.6366197723675814


@njit(cache=True, inline="always", error_model="numpy")
def fast_sincos(x: float):
    """(sin x, cos x) in plain arithmetic: reduction to |r| <= pi/4 by a two-part pi/2, then
    the Taylor series to r^13 / r^14 (truncation error < 3e-14), the quadrant applied without
    branches. Several times cheaper than two libm calls, vectorisable by LLVM over a loop of
    components, and, being plain IEEE arithmetic (no fast-math), the same bits in every SIMD lane
    and on every machine; accurate to ~1e-12 absolute for |x| < 1e5 rad (a 6 rad/s component
    after 4.6 hours)."""
    n = math.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - n * _PIO2_HI) - n * _PIO2_LO
    r2 = r * r
    s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (
        1.0 / 362880.0 + r2 * (-1.0 / 39916800.0 + r2 * (1.0 / 6227020800.0)))))))
    c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 + r2 * (
        -1.0 / 3628800.0 + r2 * (1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0)))))))
    q = int(n) & 3
    q0 = q & 1
    q1 = q >> 1
    # quadrant q: sin x = [s, c, -s, -c][q], cos x = [c, -s, -c, s][q]
    sin_x = (c if q0 else s) * (1.0 - 2.0 * q1)
    cos_x = (s if q0 else c) * (1.0 - 2.0 * (q0 ^ q1))
    return sin_x, cos_x


@njit(cache=True, inline="always", error_model="numpy")
def mod_two_pi(beta_rad: float) -> float:
    """``beta_rad % TWO_PI`` (Python's floored modulo, in [0, 2 pi)) bit for bit, without ``fmod``:
    for |beta| < 4 pi the one subtraction of 2 pi is exact (Sterbenz's lemma: fmod's own result),
    the sign fix-up is Python's (r + 2 pi for r < 0, +0.0 for a zero); larger or non-finite angles
    fall back to ``%``. The heading lookup calls it for every component at every refresh: with it
    ``refresh_components`` measured 0.85 us against 1.41 us with ``%`` (``fmod``), 32 components."""
    r = beta_rad
    a = abs(r)
    if not a < 2.0 * TWO_PI:
        return r % TWO_PI
    if a >= TWO_PI:
        r = r - TWO_PI if r > 0.0 else r + TWO_PI
    return r + TWO_PI if r < 0.0 else r + 0.0


@njit(cache=True, inline="always", error_model="numpy")
def interpolate_excitation(hx, cv, k: int, beta: float) -> None:
    """Bilinear interpolation of the database's X in (w, beta) into cv[CP_X:CP_X + 14, k].

    ``hx`` (n_w, n_beta, 14): real then imaginary parts of X for the 6 DOF (roll without its
    Froude-Krylov part), then the Froude-Krylov roll moment's, on a frequency grid and a
    uniform heading grid over [0, 2 pi); ``cv`` is the vehicle's component table with
    component k's frequency index CP_J and weight CP_FW (computed at reset).
    """
    nw, nb = hx.shape[0], hx.shape[1]
    b = mod_two_pi(beta) * (nb / TWO_PI)
    ib = int(b)
    fb = b - ib
    if ib >= nb:
        ib, fb = 0, 0.0
    ib1 = ib + 1 if ib + 1 < nb else 0
    j = int(cv[CP_J, k])
    j1 = j + 1 if j + 1 < nw else j
    fw = cv[CP_FW, k]
    for c in range(14):
        lo = (1.0 - fb) * hx[j, ib, c] + fb * hx[j, ib1, c]
        hi = (1.0 - fb) * hx[j1, ib, c] + fb * hx[j1, ib1, c]
        cv[CP_X + c, k] = (1.0 - fw) * lo + fw * hi


@njit(cache=True, inline="always", error_model="numpy")
def waterline_mean_factor(k_rad_m: float, cos_beta: float, length_m: float) -> float:
    """The mean of e^{-i k x cos beta} over x in [-L/2, L/2]: sin(z) / z, z = k L cos(beta) / 2.
    Strip theory's length average of a wave's orbital velocity (Faltinsen 1990 sec. 5, the
    Froude-Krylov length integral) over the strips of the cross-flow drag: ``waterline_length_m``,
    centred on the CG. An approximation: the database's waterline runs from -1.74 to +1.98 m about
    the CG, so the exact mean has a phase e^{-i k c cos beta}, c = 0.12 m, left out (0.31 rad in
    head seas at 5 rad/s, where the factor is ~0.2), and the factor is refreshed with the
    excitation, when the heading has moved by more than 1 deg (up to 0.03-0.09 of it at 5-8 rad/s
    in between)."""
    z = 0.5 * k_rad_m * length_m * cos_beta
    if abs(z) < 1e-6:
        return 1.0 - z * z / 6.0
    return math.sin(z) / z


@njit(cache=True, error_model="numpy")
def refresh_components(cv, n: int, wave, psi: float, hx, P) -> None:
    """X of each component at its angle beta_k = mu_k - psi to the heading, and the mean drift
    force in body axes sum_k F_k L_f(beta_k) [cos beta_k, sin beta_k] (N; ``drift.py``) into
    wave[W_DFX], wave[W_DFY].

    Done only when the heading has moved more than HEADING_TOLERANCE_RAD (1 deg) since the
    last refresh: against the database's 15 deg heading grid that changes X by < 2 %, and on a
    straight leg it saves the interpolation (most of the spectral model's cost) at every step.
    With ``water_velocity_at="waterline_mean"`` also each component's ``waterline_mean_factor``.
    """
    last = wave[W_PSI_X]
    if last == last:  # not NaN
        d = psi - last
        d = wrap_angle_rad(d)
        if abs(d) <= HEADING_TOLERANCE_RAD:
            return
    wave[W_PSI_X] = psi
    cp, sp = math.cos(psi), math.sin(psi)
    fx = 0.0
    fy = 0.0
    lmean = P[P_WATER_LMEAN] > 0.0
    for k in range(n):
        cb = cv[CP_CMU, k] * cp + cv[CP_SMU, k] * sp  # cos(mu - psi)
        sb = cv[CP_SMU, k] * cp - cv[CP_CMU, k] * sp  # sin(mu - psi)
        interpolate_excitation(hx, cv, k, cv[CP_MU, k] - psi)
        if lmean:
            cv[CP_LMEAN, k] = waterline_mean_factor(cv[CP_K, k], cb, P[P_LWL])
        d = cv[CP_DRIFT, k] * facing_length_m(cb, sb, P)
        fx += d * cb
        fy += d * sb
    wave[W_DFX] = fx
    wave[W_DFY] = fy


@njit(cache=True, error_model="numpy")
def spectral_sample(cv, n: int, wave, t: float, x: float, y: float, tau) -> None:
    """Elevation, first-order loads (added to ``tau``) and water velocity at time t and
    horizontal position (x, y) of the CG from the N harmonic components (module docstring), and
    the water velocity's waterline mean (zero unless the factors CP_LMEAN are set).

    Two passes: the components' a cos(theta), a sin(theta) (element-wise, so LLVM vectorises
    it), then the sums (sequential, in component order: the same bits as a scalar loop)."""
    w, kk, cm, sm, eps, amp = cv[CP_W], cv[CP_K], cv[CP_CMU], cv[CP_SMU], cv[CP_EPS], cv[CP_A]
    ac, asn = cv[CP_AC], cv[CP_AS]
    for k in range(n):
        sn, cs = fast_sincos(w[k] * t - kk[k] * (x * cm[k] + y * sm[k]) + eps[k])
        ac[k] = amp[k] * cs
        asn[k] = amp[k] * sn
    eta = 0.0
    etaq = 0.0
    un = 0.0
    ue = 0.0
    wd = 0.0
    unl = 0.0
    uel = 0.0
    wdl = 0.0
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    t3 = 0.0
    t4 = 0.0
    t5 = 0.0
    kfk = 0.0
    x0, x1, x2, x3, x4, x5 = cv[CP_X], cv[CP_X + 1], cv[CP_X + 2], cv[CP_X + 3], cv[CP_X + 4], cv[CP_X + 5]
    y0, y1, y2, y3, y4, y5 = cv[CP_X + 6], cv[CP_X + 7], cv[CP_X + 8], cv[CP_X + 9], cv[CP_X + 10], cv[CP_X + 11]
    fr, fi = cv[CP_X + 12], cv[CP_X + 13]
    decay = cv[CP_DECAY]
    lm = cv[CP_LMEAN]
    for k in range(n):
        c = ac[k]
        s = asn[k]
        eta += c
        etaq += s
        t0 += x0[k] * c - y0[k] * s
        t1 += x1[k] * c - y1[k] * s
        t2 += x2[k] * c - y2[k] * s
        t3 += x3[k] * c - y3[k] * s
        t4 += x4[k] * c - y4[k] * s
        t5 += x5[k] * c - y5[k] * s
        kfk += fr[k] * c - fi[k] * s
        vo = w[k] * decay[k]
        uh = vo * c
        un += uh * cm[k]
        ue += uh * sm[k]
        wd += vo * s
        vl = vo * lm[k]
        ul = vl * c
        unl += ul * cm[k]
        uel += ul * sm[k]
        wdl += vl * s
    tau[0] += t0
    tau[1] += t1
    tau[2] += t2
    tau[3] += t3
    tau[4] += t4
    tau[5] += t5
    wave[W_Z1] = etaq
    wave[W_Z2] = eta
    wave[W_UN] = un
    wave[W_UE] = ue
    wave[W_WD] = wd
    wave[W_KFK] = kfk
    wave[W_UNL] = unl
    wave[W_UEL] = uel
    wave[W_WDL] = wdl
    wave[W_KFKL] = kfk


@njit(cache=True, inline="always", error_model="numpy")
def calm_sample(wave) -> None:
    """No waves: the water at the hull and its waterline mean at rest, before the current."""
    wave[W_UN] = 0.0
    wave[W_UE] = 0.0
    wave[W_UNL] = 0.0
    wave[W_UEL] = 0.0


@njit(cache=True, inline="always", error_model="numpy")
def add_current(wave, cur_n: float, cur_e: float) -> None:
    """The water moves with the waves' orbital velocity plus the current (NED, m/s): both the velocity at
    the CG and its waterline mean."""
    wave[W_UN] += cur_n
    wave[W_UE] += cur_e
    wave[W_UNL] += cur_n
    wave[W_UEL] += cur_e


@njit(cache=True, error_model="numpy")
def filter_sample(cv, wave, sea, a_lp: float, r_lp: float, tau) -> None:
    """Filter model, after eq. 10's step: low-pass the elevation (gain a_lp = 1 - e^{-w_c h}),
    add the loads Re(X (1 + i r_lp) (zeta_lp + i zeta_q,lp)) to ``tau`` and set the water
    velocity. X (1 + i w_e / w_c) = X / H(i w_e) undoes the low-pass H = 1 / (1 + i w / w_c)
    at the encounter frequency (r_lp = w_e / w_c), so the loads at the peak are the database's."""
    wave[W_LP1] += a_lp * (wave[W_Z1] - wave[W_LP1])
    wave[W_LP2] += a_lp * (wave[W_Z2] - wave[W_LP2])
    zc, zs = wave[W_LP2], wave[W_LP1]
    for j in range(6):
        xr, xi = cv[CP_X + j, 0], cv[CP_X + 6 + j, 0]
        tau[j] += (xr - xi * r_lp) * zc - (xi + xr * r_lp) * zs
    xr, xi = cv[CP_X + 12, 0], cv[CP_X + 13, 0]
    wave[W_KFK] = (xr - xi * r_lp) * zc - (xi + xr * r_lp) * zs
    vo = sea[S_W0] * cv[CP_DECAY, 0]
    wave[W_UN] = vo * zc * cv[CP_CMU, 0]
    wave[W_UE] = vo * zc * cv[CP_SMU, 0]
    wave[W_WD] = vo * zs
    vl = vo * cv[CP_LMEAN, 0]  # the peak frequency's waterline mean
    wave[W_UNL] = vl * zc * cv[CP_CMU, 0]
    wave[W_UEL] = vl * zc * cv[CP_SMU, 0]
    wave[W_WDL] = vl * zs
    wave[W_KFKL] = wave[W_KFK]


__all__ = ["fast_sincos", "mod_two_pi", "interpolate_excitation", "waterline_mean_factor", "refresh_components",
           "spectral_sample", "calm_sample", "add_current",
           "filter_sample",
           "HEADING_TOLERANCE_RAD"]
