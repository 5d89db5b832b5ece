"""Radiation memory of the hull: the Cummins equation's convolution as fitted state-space models.

Cummins (1962), in body axes with the CG as origin (Fossen 2021 sec. 5.4, eqs. 5.40-5.47):

    (M_RB + A(inf)) nu_dot + int_0^t K(t - s) nu(s) ds + ... = tau,
    K(t) = (2 / pi) int_0^inf B(w) cos(w t) dw                                   (Ogilvie 1964)

and in the frequency domain K(jw) = B(w) + j w (A(w) - A(inf)). Each entry K_ij of the
retardation kernel is approximated by a strictly proper rational transfer function

    K_ij(s) ~ P(s) / Q(s) = s (p_0 + ... + p_{n-2} s^(n-2)) / (s^n + q_{n-1} s^(n-1) + ... + q_0)

(relative degree 1 and a zero at s = 0: K(t) is finite at t = 0 and the memory passes no steady
force, B(0) = 0), identified in the frequency domain as Perez & Fossen (2009) do: the
Sanathanan-Koerner iteration of Levy's linearised least squares on the database grid, poles
reflected into the left half plane after every iteration, then the numerator refitted to the
stable denominator. The order is the lowest from 2 to ``max_order`` whose relative RMS error of
K_ij(jw) over the grid is at most ``tolerance`` (else the best). The kernel realises each fit in
controllable canonical form (``dynamics.radiation_memory``): x' = A_c x + e_n nu_j, mu_i = c^T x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .database import HydroDatabase

# (i, j) DOF pairs (0 surge .. 5 yaw) with a memory: the diagonal and the couplings the BEM gives
# for a port-starboard symmetric hull (surge-heave-pitch, sway-roll-yaw)
RADIATION_PAIRS: tuple[tuple[int, int], ...] = (
    (0, 0), (1, 1), (2, 2), (3, 3), (4, 4), (5, 5),
    (0, 4), (4, 0), (2, 4), (4, 2), (1, 3), (3, 1), (1, 5), (5, 1), (3, 5), (5, 3),
)
FREQUENCY_SCALE_RAD_S = 5.0  # s / w_s keeps the least-squares columns of comparable size
SK_ITERATIONS = 30


def retardation_frequency_response(db: HydroDatabase, i: int, j: int) -> np.ndarray:
    """K_ij(jw) = B_ij(w) + j w (A_ij(w) - A_ij(inf)) on the database grid (Fossen 2021 eq. 5.47)."""
    w = db.omega_rad_s
    return db.radiation_damping[:, i, j] + 1j * w * (db.added_mass[:, i, j] - db.added_mass_inf[i, j])


def _stable(den: np.ndarray) -> np.ndarray:
    """The monic polynomial with the roots of ``den``, those in the right half plane reflected."""
    r = np.roots(den)
    r = np.where(r.real > 0.0, -r.conj(), r)
    return np.real(np.poly(r))


def _lstsq_ri(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Real least squares of the complex system a x = b (real and imaginary parts stacked)."""
    x, *_ = np.linalg.lstsq(np.vstack([a.real, a.imag]), np.concatenate([b.real, b.imag]), rcond=None)
    return x


def fit_rational(w: np.ndarray, k: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Stable K(s) = P(s) / Q(s) of ``order`` (P = s P', deg P' = order - 2, Q monic) fitted to k(jw).

    Perez & Fossen (2009) sec. 3: min sum |P(jw) - k Q(jw)|^2 / |Q_prev(jw)|^2 (Sanathanan-Koerner),
    linear in the coefficients. Returns (num, den), highest power first, in s (rad/s).
    """
    s = 1j * w / FREQUENCY_SCALE_RAD_S
    weight = np.ones_like(w)
    den = np.ones(order + 1)
    for _ in range(SK_ITERATIONS):
        cols = [s ** (m + 1) for m in range(order - 1)] + [-k * s**m for m in range(order)]
        x = _lstsq_ri(np.array(cols).T / weight[:, None], k * s**order / weight)
        den = _stable(np.concatenate([[1.0], x[order - 1:][::-1]]))
        weight = np.abs(np.polyval(den, s))
    q = np.polyval(den, s)
    cols = [s ** (m + 1) for m in range(order - 1)]
    p = _lstsq_ri(np.array(cols).T / np.abs(q)[:, None], k * q / np.abs(q))
    num = np.concatenate([p[::-1], [0.0]])
    # undo the frequency scaling s_scaled = s / w_s: the coefficient of s^m, in num and den, times w_s^(order - m)
    ws = FREQUENCY_SCALE_RAD_S
    return num * ws ** np.arange(1.0, order + 1.0), den * ws ** np.arange(order + 1.0)


def evaluate(num: np.ndarray, den: np.ndarray, w: np.ndarray) -> np.ndarray:
    """K(jw) of a rational fit."""
    s = 1j * np.asarray(w, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def relative_error(k_fit: np.ndarray, k: np.ndarray) -> float:
    """Relative RMS error sqrt(sum |k_fit - k|^2 / sum |k|^2) over the grid."""
    return float(math.sqrt(np.sum(np.abs(k_fit - k) ** 2) / max(np.sum(np.abs(k) ** 2), 1e-300)))


@dataclass(frozen=True)
class RadiationFit:
    """The fitted memory of every pair in ``RADIATION_PAIRS``: order, (num, den) and fit error."""

    pairs: tuple[tuple[int, int], ...]
    orders: tuple[int, ...]
    numerators: tuple[np.ndarray, ...]  # highest power first, in s (rad/s)
    denominators: tuple[np.ndarray, ...]  # monic, highest power first
    errors: tuple[float, ...]  # relative RMS error of K_ij(jw) on the grid

    def added_mass(self, a_inf: np.ndarray, w: np.ndarray, k: int) -> np.ndarray:
        """A_ij(w) of fit k: A(inf) + Im K(jw) / w."""
        i, j = self.pairs[k]
        return a_inf[i, j] + evaluate(self.numerators[k], self.denominators[k], w).imag / w

    def damping(self, w: np.ndarray, k: int) -> np.ndarray:
        """B_ij(w) of fit k: Re K(jw)."""
        return evaluate(self.numerators[k], self.denominators[k], w).real

    def companion(self, k: int, slots: int) -> tuple[int, np.ndarray, np.ndarray]:
        """(n, a, c) of fit k in controllable canonical form padded to ``slots``: x_m' = x_{m+1}
        (m < n - 1), x_{n-1}' = u - sum_m a_m x_m, y = sum_m c_m x_m (a, c lowest power first)."""
        n = self.orders[k]
        a = np.zeros(slots)
        c = np.zeros(slots)
        a[:n] = self.denominators[k][1:][::-1]
        num = self.numerators[k]
        c[:n] = num[::-1][:n]
        return n, a, c


def fit_radiation(db: HydroDatabase, max_order: int = 4, tolerance: float = 0.05,
                  pairs: tuple[tuple[int, int], ...] = RADIATION_PAIRS) -> RadiationFit:
    """Fit every pair's K_ij(jw) (``fit_rational``), choosing the lowest order within ``tolerance``."""
    w = db.omega_rad_s
    orders, nums, dens, errs = [], [], [], []
    for i, j in pairs:
        k = retardation_frequency_response(db, i, j)
        best = None
        for n in range(2, max_order + 1):
            num, den = fit_rational(w, k, n)
            e = relative_error(evaluate(num, den, w), k)
            if best is None or e < best[3] - 1e-12:
                best = (n, num, den, e)
            if e <= tolerance:
                best = (n, num, den, e)
                break
        orders.append(best[0])
        nums.append(best[1])
        dens.append(best[2])
        errs.append(best[3])
    return RadiationFit(tuple(pairs), tuple(orders), tuple(nums), tuple(dens), tuple(errs))


def retardation_kernel(w: np.ndarray, b: np.ndarray, t: np.ndarray, dw_rad_s: float = 0.005) -> np.ndarray:
    """K(t) = (2 / pi) int_0^w_max B(w) cos(w t) dw (Ogilvie 1964), B linear between the grid points
    and B(0) = 0, by the trapezoid rule on a fine grid (the truncation at w_max is the caller's)."""
    wf = np.arange(0.0, w[-1] + 0.5 * dw_rad_s, dw_rad_s)
    bf = np.interp(wf, np.concatenate([[0.0], w]), np.concatenate([[0.0], b]))
    return (2.0 / math.pi) * np.trapezoid(bf[None, :] * np.cos(np.outer(t, wf)), wf, axis=1)


def impulse_response(num: np.ndarray, den: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The state-space model's impulse response c^T exp(A_c t) e_n (partial fractions over the poles)."""
    poles = np.roots(den)
    dden = np.polyder(den)
    out = np.zeros(np.shape(t), dtype=complex)
    for p in poles:
        out += np.polyval(num, p) / np.polyval(dden, p) * np.exp(p * np.asarray(t))
    return out.real


__all__ = ["RADIATION_PAIRS", "RadiationFit", "fit_radiation", "fit_rational", "evaluate", "relative_error",
           "retardation_frequency_response", "retardation_kernel", "impulse_response"]
