"""Regular-wave validation of the time-domain model against the frequency-domain RAO of its own
BEM database.

**Frequency domain.** For a wave elevation at the body origin zeta(t) = Re(a e^{i w t}) and the
database's convention tau_j(t) = Re(a X_j(w, beta) e^{i w t}) (``hull/database.py``), the linear
equations of motion (Faltinsen 1990, eq. 3.1; Newman 1977, sec. 6.16; Fossen 2021, eq. 5.2)

    (M_RB + A(w)) xi_dd + B(w) xi_d + C xi = tau(t)

have the steady solution xi(t) = Re(a RAO(w) e^{i w t}) with the response amplitude operator

    RAO(w) = [-w^2 (M_RB + A(w)) + i w B(w) + C]^{-1} X(w)                  (6x6, complex)

M_RB from ``KayakParams`` (diagonal: the CG is the body origin, Fossen 2021 eq. 3.44 with
r_g = 0), A, B, X from the database (all couplings kept, linear interpolation in w, and
bilinear in (w, beta) for X as the kernel does), C the database's hydrostatic restoring matrix.
The reference adds the model's own linear viscous damping of the seakeeping DOFs to B
(``viscous_reference_terms``): roll K_p (the BEM's radiation roll damping alone is a few per cent
of critical and its roll resonance has no counterpart in any real hull), heave Z_w and pitch M_q
(5 % of critical each, which the time domain has at the heave and pitch resonances near 6 rad/s).
They are linear terms, so adding them is their exact linearisation; a term on the velocity
relative to the water also adds its load through the orbital velocity. Which reference is used
is stated in every output.

**Time domain.** One ``BatchSimulator`` holds every (frequency, heading) case as a vehicle: a
hull at rest in a single regular component (mean drift off, no thrust), recorded at every
physics step. The complex amplitude of each DOF at the wave frequency is the least-squares fit
of [1, t, cos(w t + phi), sin(w t + phi)] over whole wave periods at the end of the run, phi the
wave phase at the hull's mean position (``drift_phase_rad``; the constant and the trend take the
slow horizontal drift and the yaw walk out of the harmonic).

Units: translations in metres per metre of wave amplitude, rotations in radians per metre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..params import (
    GRAVITY_M_S2,
    P_HEAVE_BODY,
    P_KP,
    P_LWL,
    P_MQ,
    P_NR,
    P_WATER_LMEAN,
    P_XU,
    P_YV,
    P_ZW,
    KayakParams,
    pack_params,
)
from ..sea.states import SeaRealisation
from ..simulator import BatchSimulator

if TYPE_CHECKING:
    from ..hull.database import HydroDatabase

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
DOF_UNITS = ("m/m", "m/m", "m/m", "rad/m", "rad/m", "rad/m")
DEFAULT_OMEGAS_RAD_S = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0)
DEFAULT_HEADINGS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)
OMEGA_RANGE_RAD_S = (0.5, 10.0)
AMPLITUDE_RANGE_M = (1e-4, 0.5)
SECONDS_RANGE_S = (20.0, 1200.0)
PHYSICS_DT_S = 0.05
YAW_FLAG_DEG = 5.0  # a case whose heading moved more than this is flagged in the table


# ---------------------------------------------------------------------------------------------
# frequency domain
# ---------------------------------------------------------------------------------------------

def rigid_body_mass_matrix(params: KayakParams) -> np.ndarray:
    """M_RB (6, 6) about the CG: diag(m, m, m, Ixx, Iyy, Izz) (Fossen 2021, eq. 3.44, r_g = 0)."""
    m = params.mass_kg
    return np.diag([m, m, m, *params.inertia_kg_m2])


def interpolate_in_frequency(grid_rad_s: np.ndarray, values: np.ndarray, omega_rad_s: float) -> np.ndarray:
    """values[j] (leading axis on ``grid_rad_s``) linearly interpolated at ``omega_rad_s``, clamped
    to the grid's ends (the kernel's rule, ``BatchSimulator._frequency_index``)."""
    j = int(np.clip(np.searchsorted(grid_rad_s, omega_rad_s) - 1, 0, grid_rad_s.size - 2))
    f = float(np.clip((omega_rad_s - grid_rad_s[j]) / (grid_rad_s[j + 1] - grid_rad_s[j]), 0.0, 1.0))
    return (1.0 - f) * values[j] + f * values[j + 1]


def interpolate_in_heading(heading_grid_rad: np.ndarray, values: np.ndarray, beta_rad: float) -> np.ndarray:
    """values[:, b] (axis 1 on a uniform heading grid over [0, 2 pi)) linearly interpolated at
    ``beta_rad``, wrapping around (``sea/loads.interpolate_excitation``)."""
    nb = heading_grid_rad.size
    b = (beta_rad % (2.0 * math.pi)) * (nb / (2.0 * math.pi))
    ib = int(b) % nb
    f = b - int(b)
    return (1.0 - f) * values[:, ib] + f * values[:, (ib + 1) % nb]


def response_amplitude_operator(omega_rad_s: float, mass: np.ndarray, added_mass: np.ndarray,
                                damping: np.ndarray, restoring: np.ndarray, excitation: np.ndarray) -> np.ndarray:
    """RAO = [-w^2 (M + A) + i w B + C]^{-1} X (Faltinsen 1990, eq. 3.1, for xi = Re(RAO a e^{i w t}))."""
    w = float(omega_rad_s)
    impedance = -w * w * (mass + added_mass) + 1j * w * damping + restoring
    return np.linalg.solve(impedance, excitation)


def roll_viscous_damping_n_m_s(params: KayakParams) -> float:
    """The model's linear viscous roll damping K_p = 2 zeta_44 sqrt(C44 M44) (N m s/rad; ``pack_params``)."""
    return float(pack_params(params)[P_KP])


@dataclass(frozen=True)
class ViscousTerms:
    """The model's viscous terms that are linear in the velocity (``dynamics.py``, ``pack_params``):
    surge X_u, sway Y_v, heave Z_w, roll K_p, pitch M_q, yaw N_r (N s/m, N m s/rad), whether the heave
    term acts on the velocity relative to the water (v1) or the hull's own (v2, v3), and the waterline
    length over which the water velocity of the relative-velocity terms is averaged (v3; None: the
    water at the CG, v1 and v2)."""

    xu: float
    yv: float
    zw: float
    kp: float
    mq: float
    heave_relative: bool
    nr: float = 0.0
    waterline_mean_length_m: float | None = None

    @classmethod
    def of(cls, params: KayakParams) -> ViscousTerms:
        """The packed kernel's values, so the reference has the model's numbers bit for bit."""
        pk = pack_params(params)
        return cls(float(pk[P_XU]), float(pk[P_YV]), float(pk[P_ZW]), float(pk[P_KP]), float(pk[P_MQ]),
                   bool(pk[P_HEAVE_BODY] == 0.0), float(pk[P_NR]),
                   float(pk[P_LWL]) if pk[P_WATER_LMEAN] > 0.0 else None)


def orbital_velocity(omega_rad_s: float, beta_rad: float, draft_m: float,
                     waterline_mean_length_m: float | None = None) -> np.ndarray:
    """The water velocity the kernel takes at the CG, per metre of amplitude, as complex amplitudes
    against the elevation at the origin (body axes, heading north: u, v, w with w down):
    w e^{-k T/2} [cos beta, sin beta, -i] (``sea/loads.py``: horizontal in phase with the crest,
    the downward velocity a quarter period later); with ``waterline_mean_length_m`` L its mean over
    the waterline, times sin(z) / z, z = k L cos(beta) / 2 (``sea.loads.waterline_mean_factor``,
    written here again from the integral (1/L) int_{-L/2}^{L/2} e^{-i k x cos beta} dx)."""
    w = float(omega_rad_s)
    k = wave_slope_rad_m(w)
    s = w * math.exp(-0.5 * k * draft_m)
    if waterline_mean_length_m is not None:
        z = 0.5 * k * waterline_mean_length_m * math.cos(beta_rad)
        s *= float(np.sinc(z / math.pi))  # numpy's sinc is sin(pi x) / (pi x)
    return s * np.array([math.cos(beta_rad), math.sin(beta_rad), -1j])


def viscous_reference_terms(terms: ViscousTerms, omega_rad_s: float, beta_rad: float, draft_m: float,
                            roll: bool = True, heave_pitch: bool = True, surge_sway: bool = False,
                            orbital_load: bool = True, yaw: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(D (6, 6), X_v (6,) complex): the model's linear viscous terms as an added damping D and, for a
    term on the velocity relative to the water, D nu_r = D nu - D nu_w, the load D nu_w it exerts
    through the orbital velocity (``orbital_velocity``), per metre of amplitude.

    The terms are linear in the velocity, so this linearisation is exact and independent of the
    response amplitude: no equivalent linearisation B_eq = (8 / (3 pi)) w |xi| B_quad (Faltinsen
    1990 sec. 7; Journee & Massie 2001 ch. 6) is needed for them. The model's quadratic terms (surge
    X_|u|u, the cross-flow drag of sway and yaw, the yaw N_r|r|) are not in the reference.

    ``roll``: K_p on p; ``heave_pitch``: Z_w on w (on w - w_water where ``heave_relative``) and M_q
    on q; ``surge_sway``: X_u and Y_v on u - u_water, v - v_water, the water's velocity at the CG
    (v1, v2; in their reference a diagnostic, off by default) or its waterline mean (v3, in its
    reference by default); ``yaw``: the manoeuvring model's linear yaw damping N_r on r (v3's
    reference);
    ``orbital_load`` False keeps the damping D of the relative-velocity terms and drops their load
    D nu_w (a diagnostic: which half of the term acts)."""
    d = np.zeros((6, 6))
    x = np.zeros(6, dtype=complex)
    zero = np.zeros(3, dtype=complex)
    vel_h = orbital_velocity(omega_rad_s, beta_rad, draft_m, terms.waterline_mean_length_m) if orbital_load else zero
    if roll:
        d[3, 3] = terms.kp
    if heave_pitch:
        d[2, 2], d[4, 4] = terms.zw, terms.mq
        if terms.heave_relative:
            x[2] = terms.zw * vel_h[2]  # the kernel's water velocity: at the CG or its waterline mean
    if surge_sway:
        d[0, 0], d[1, 1] = terms.xu, terms.yv
        x[0], x[1] = terms.xu * vel_h[0], terms.yv * vel_h[1]
    if yaw:
        d[5, 5] = terms.nr
    return d, x


def linear_reference_rao(omegas_rad_s: np.ndarray, beta_rad: float, mass: np.ndarray, db: HydroDatabase,
                         added_mass_scale: float = 1.0, terms: ViscousTerms | None = None,
                         draft_m: float = 0.0, **switches: bool) -> np.ndarray:
    """RAO (n_omega, 6) at relative heading ``beta_rad`` of a hull of rigid-body mass ``mass`` (6, 6)
    with ``db``'s A(w) (times ``added_mass_scale``), B(w), C and X(w, beta) (module docstring), plus
    ``viscous_reference_terms(terms, ..., **switches)`` added to B and X (none if ``terms`` is None)."""
    x_all = interpolate_in_heading(db.heading_rad, db.excitation, beta_rad)  # (nw, 6)
    out = np.empty((len(omegas_rad_s), 6), dtype=complex)
    for n, w in enumerate(omegas_rad_s):
        a = added_mass_scale * interpolate_in_frequency(db.omega_rad_s, db.added_mass, w)
        b = interpolate_in_frequency(db.omega_rad_s, db.radiation_damping, w).copy()
        x = interpolate_in_frequency(db.omega_rad_s, x_all, w).astype(complex)
        if terms is not None:
            dv, xv = viscous_reference_terms(terms, w, beta_rad, draft_m, **switches)
            b += dv
            x += xv
        out[n] = response_amplitude_operator(w, mass, a, b, db.restoring, x)
    return out


def reference_has_manoeuvring_damping(params: KayakParams) -> bool:
    """The default of the reference's manoeuvring terms X_u, Y_v and N_r: in it for v3, whose reference
    is the whole linear model (X_u, Y_v on the velocity relative to the waterline mean of the water's);
    out of it for v1 and v2, as their published tables had it (``--surge-sway-viscous`` adds them)."""
    return params.water_velocity_at == "waterline_mean"


def bem_rao(params: KayakParams, omegas_rad_s: np.ndarray, beta_rad: float, roll_viscous: bool = True,
            heave_pitch_viscous: bool = True, surge_sway_viscous: bool | None = None,
            yaw_viscous: bool | None = None) -> np.ndarray:
    """RAO (n_omega, 6) of the database's hull at relative wave heading ``beta_rad`` (module
    docstring), the model's linear viscous terms added as ``viscous_reference_terms`` says:
    ``roll_viscous`` K_p, ``heave_pitch_viscous`` Z_w and M_q, ``surge_sway_viscous`` X_u and Y_v,
    ``yaw_viscous`` N_r (None: ``reference_has_manoeuvring_damping``)."""
    full = reference_has_manoeuvring_damping(params)
    return linear_reference_rao(omegas_rad_s, beta_rad, rigid_body_mass_matrix(params), params.hydro,
                                params.added_mass_scale, ViscousTerms.of(params), params.draft_m,
                                roll=roll_viscous, heave_pitch=heave_pitch_viscous,
                                surge_sway=full if surge_sway_viscous is None else surge_sway_viscous,
                                yaw=full if yaw_viscous is None else yaw_viscous)


# ---------------------------------------------------------------------------------------------
# time domain
# ---------------------------------------------------------------------------------------------

def regular_sea(omega_rad_s: float, amplitude_m: float, direction_rad: float, phase_rad: float = 0.0) -> SeaRealisation:
    """One harmonic component, long-crested: zeta = a cos(w t - k (x cos mu + y sin mu) + eps)."""
    return SeaRealisation("regular", 0, "regular", hs_m=4.0 * amplitude_m / math.sqrt(2.0), w0_rad_s=omega_rad_s,
                          damping_ratio=0.257, direction_rad=direction_rad, noise_seed=1, wave_model="spectral",
                          spreading_s=math.inf, frequencies_rad_s=np.array([omega_rad_s]),
                          directions_rad=np.array([direction_rad]), amplitudes_m=np.array([amplitude_m]),
                          phases_rad=np.array([phase_rad]))


def run_cases(params: KayakParams, cases: list[tuple[float, float, float]],
              seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Free hulls at rest (heading north, no thrust), one vehicle per case (w [rad/s], direction the
    waves travel toward mu [rad], amplitude a [m]) in one simulator, so the relative heading is
    beta = mu. Recorded at every physics step.

    Returns (t (steps,), eta (steps, n, 6) [x, y, z, phi, theta, psi (psi unwrapped)], status (n,))."""
    n = len(cases)
    sim = BatchSimulator(n, params, physics_dt=PHYSICS_DT_S, control_dt=PHYSICS_DT_S, n_components=1)
    for i, (w, mu, a) in enumerate(cases):
        sim.reset_vehicle(i, regular_sea(float(w), float(a), float(mu)))
    steps = int(round(seconds / PHYSICS_DT_S))
    eta = np.empty((steps, n, 6))
    zero = np.zeros((n, 2))
    for k in range(steps):
        sim.step(zero)
        eta[k] = sim.state[:, :6]
    eta[:, :, 5] = np.unwrap(eta[:, :, 5], axis=0)
    return PHYSICS_DT_S * np.arange(1, steps + 1), eta, sim.status.copy()


def run_regular_waves(params: KayakParams, omegas_rad_s: np.ndarray, headings_rad: np.ndarray, amplitude_m: float,
                      seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``run_cases`` over the grid omega x heading at one amplitude: eta (steps, n_omega, n_heading, 6),
    status (n_omega, n_heading)."""
    cases = [(w, mu, amplitude_m) for w in omegas_rad_s for mu in headings_rad]
    t, eta, status = run_cases(params, cases, seconds)
    shape = (len(omegas_rad_s), len(headings_rad))
    return t, eta.reshape(t.size, *shape, 6), status.reshape(shape)


def whole_period_window(t: np.ndarray, omega_rad_s: float, fraction: float = 0.5) -> slice:
    """The last samples of ``t`` spanning the largest whole number of periods 2 pi / w inside its
    last ``fraction`` (at least one period)."""
    period = 2.0 * math.pi / omega_rad_s
    dt = float(t[1] - t[0])
    span = max(period, fraction * (t[-1] - t[0]))
    n_periods = max(1, math.floor(span / period))
    n = min(t.size, int(round(n_periods * period / dt)))
    return slice(t.size - n, t.size)


def fit_harmonic(t: np.ndarray, y: np.ndarray, omega_rad_s: float, phase_rad: np.ndarray | float = 0.0) -> complex:
    """Complex amplitude c of y(t) ~ c0 + c1 t + Re(c e^{i (w t + phase)}) by least squares on
    [1, t, cos(w t + phase), sin(w t + phase)]: Re(c e^{i th}) = Re(c) cos th - Im(c) sin th.
    ``phase_rad`` (scalar or per sample) shifts the reference (``drift_phase_rad``)."""
    tc = t - t.mean()  # centred: a well-conditioned trend column
    th = omega_rad_s * t + phase_rad
    basis = np.column_stack([np.ones_like(t), tc, np.cos(th), np.sin(th)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(coef[2], -coef[3])


def drift_phase_rad(t: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, wavenumber_rad_m: float,
                    direction_rad: float) -> np.ndarray:
    """-k (x_bar(t) cos mu + y_bar(t) sin mu): the wave phase at the hull's slowly moving mean
    position (x_bar, y_bar the straight-line fits of x and y over ``t``), relative to the origin.

    The kernel takes each component's phase at the hull's position (``sea/loads.py``), so a hull
    that has drifted by d along the wave is excited with a phase lag k d; the BEM RAO refers to the
    elevation at the body origin, so the fit refers to the elevation there (Faltinsen 1990 sec. 2.3).
    """
    tc = t - t.mean()
    basis = np.column_stack([np.ones_like(t), tc])
    xb = basis @ np.linalg.lstsq(basis, x_m, rcond=None)[0]
    yb = basis @ np.linalg.lstsq(basis, y_m, rcond=None)[0]
    return -wavenumber_rad_m * (xb * math.cos(direction_rad) + yb * math.sin(direction_rad))


@dataclass(frozen=True)
class RaoComparison:
    """Time-domain and BEM RAOs on a grid (n_omega, n_heading, 6), complex, per metre of amplitude."""

    omegas_rad_s: np.ndarray
    headings_deg: np.ndarray
    amplitude_m: float
    seconds: float
    roll_viscous: bool
    time_domain: np.ndarray
    bem: np.ndarray
    status: np.ndarray  # (n_omega, n_heading) simulator status at the end (0 = ok)
    max_yaw_deg: np.ndarray  # (n_omega, n_heading) largest |psi| in the fit window: the heading the fit saw
    bem_peak: np.ndarray  # (n_omega, 6) largest |RAO_ref| over all the database's headings
    heave_pitch_viscous: bool = True
    surge_sway_viscous: bool = False
    drift_phase: bool = True  # the fit's phase at the hull's mean position (False: at the origin)
    yaw_viscous: bool = False
    water_velocity_at: str = "cg"  # the water velocity of X_u, Y_v and their load: at the CG or its waterline mean

    @property
    def reference(self) -> str:
        """The reference in words (``viscous_reference_terms``)."""
        uv = "X_u and Y_v (relative to the water " + ("at the CG)" if self.water_velocity_at == "cg"
                                                       else "averaged over the waterline)")
        added = [name for name, on in (("K_p", self.roll_viscous), ("Z_w and M_q", self.heave_pitch_viscous),
                                       (uv, self.surge_sway_viscous), ("N_r", self.yaw_viscous)) if on]
        return ("BEM + the model's linear viscous damping " + ", ".join(added)) if added else "BEM alone"

    def significant(self, relative: float = 1e-2) -> np.ndarray:
        """Cases where the BEM response of a DOF is above ``relative`` of that DOF's largest over all
        the database's headings at the same frequency: symmetry zeros (sway, roll, yaw in head and
        following seas, nonzero only by the mesh's asymmetry) are left out."""
        peak = self.bem_peak[:, None, :]
        return np.abs(self.bem) > relative * np.where(peak > 0, peak, np.inf)

    @property
    def ratio(self) -> np.ndarray:
        """|RAO_td| / |RAO_BEM| (NaN where not significant or the hull left the domain)."""
        r = np.abs(self.time_domain) / np.where(self.significant(), np.abs(self.bem), np.nan)
        r[self.status != 0] = np.nan
        return r

    @property
    def phase_difference_deg(self) -> np.ndarray:
        """arg(RAO_td / RAO_BEM) in (-180, 180] deg (NaN where the ratio is)."""
        d = np.degrees(np.angle(self.time_domain * np.conj(self.bem)))
        return np.where(np.isnan(self.ratio), np.nan, d)


def compare_rao(params: KayakParams, omegas_rad_s: np.ndarray, headings_deg: np.ndarray, amplitude_m: float,
                seconds: float, roll_viscous: bool = True, heave_pitch_viscous: bool = True,
                surge_sway_viscous: bool | None = None, drift_phase: bool = True,
                yaw_viscous: bool | None = None) -> RaoComparison:
    """Run the time-domain grid and fit it; the reference RAO on the same grid (``bem_rao`` with the
    switches, None: ``reference_has_manoeuvring_damping``; ``drift_phase`` False fits against the elevation at
    the origin, not the mean position)."""
    full = reference_has_manoeuvring_damping(params)
    surge_sway_viscous = full if surge_sway_viscous is None else bool(surge_sway_viscous)
    yaw_viscous = full if yaw_viscous is None else bool(yaw_viscous)
    omegas = np.asarray(omegas_rad_s, dtype=float)
    headings = np.asarray(headings_deg, dtype=float)
    t, eta, status = run_regular_waves(params, omegas, np.radians(headings), amplitude_m, seconds)
    td = np.empty((omegas.size, headings.size, 6), dtype=complex)
    max_yaw = np.empty((omegas.size, headings.size))
    for i, w in enumerate(omegas):
        win = whole_period_window(t, w)
        for j in range(headings.size):
            max_yaw[i, j] = math.degrees(np.abs(eta[win, i, j, 5]).max())
            ph = drift_phase_rad(t[win], eta[win, i, j, 0], eta[win, i, j, 1], wave_slope_rad_m(w),
                                 math.radians(headings[j])) if drift_phase else 0.0
            for d in range(6):
                td[i, j, d] = fit_harmonic(t[win], eta[win, i, j, d], w, ph) / amplitude_m
    switches = {"roll_viscous": roll_viscous, "heave_pitch_viscous": heave_pitch_viscous,
                "surge_sway_viscous": surge_sway_viscous, "yaw_viscous": yaw_viscous}
    bem = np.stack([bem_rao(params, omegas, math.radians(h), **switches) for h in headings], axis=1)
    peak = np.max([np.abs(bem_rao(params, omegas, b, **switches)) for b in params.hydro.heading_rad], axis=0)
    return RaoComparison(omegas, headings, float(amplitude_m), float(seconds), roll_viscous, td, bem, status,
                         max_yaw, peak, heave_pitch_viscous, surge_sway_viscous, drift_phase, yaw_viscous,
                         params.water_velocity_at)


def wave_slope_rad_m(omega_rad_s: float) -> float:
    """Deep-water wavenumber k = w^2 / g (rad/m): the long-wave pitch and roll RAO's magnitude."""
    return omega_rad_s * omega_rad_s / GRAVITY_M_S2


def markdown_table(cmp: RaoComparison) -> str:
    """One table per heading: rows frequency, per DOF 'ratio (phase difference deg)'."""
    ratio, dphi = cmp.ratio, cmp.phase_difference_deg
    lines = [f"Amplitude a = {cmp.amplitude_m:g} m, {cmp.seconds:g} s per run; reference: {cmp.reference}. "
             "Cells: |RAO_td| / |RAO_ref| (phase of td minus ref, deg); '-' where the reference response is "
             "a symmetry zero (below 1 % of that DOF's largest over all headings at that w). "
             f"'yawed' marks a hull that turned by more than {YAW_FLAG_DEG:g} deg in the fit window (max |psi| given): "
             "its relative heading was no longer the nominal one."]
    for j, h in enumerate(cmp.headings_deg):
        lines += ["", f"**heading {h:g} deg** (relative wave direction, 180 = head seas)", "",
                  "| w (rad/s) | " + " | ".join(DOF_NAMES) + " | note |", "|---:|" + "---:|" * 6 + "---|"]
        for i, w in enumerate(cmp.omegas_rad_s):
            cells = []
            for d in range(6):
                if cmp.status[i, j] != 0:
                    cells.append("left domain")
                elif np.isnan(ratio[i, j, d]):
                    cells.append("-")
                else:
                    cells.append(f"{ratio[i, j, d]:.2f} ({dphi[i, j, d]:+.0f})")
            note = f" yawed {cmp.max_yaw_deg[i, j]:.0f} deg" if cmp.max_yaw_deg[i, j] > YAW_FLAG_DEG else ""
            lines.append(f"| {w:g} | " + " | ".join(cells) + f" |{note} |")
    return "\n".join(lines)


def to_json_dict(cmp: RaoComparison) -> dict:
    """Plain-JSON view of a comparison (complex values as [re, im]; NaN as null)."""
    def cx(a: np.ndarray) -> list:
        return np.stack([a.real, a.imag], axis=-1).tolist()

    def nn(a: np.ndarray) -> list:
        return np.where(np.isnan(a), None, np.round(a, 6)).tolist()

    return {"amplitude_m": cmp.amplitude_m, "seconds": cmp.seconds,
            "roll_viscous_damping_in_reference": cmp.roll_viscous,
            "heave_pitch_viscous_damping_in_reference": cmp.heave_pitch_viscous,
            "surge_sway_viscous_damping_in_reference": cmp.surge_sway_viscous,
            "yaw_viscous_damping_in_reference": cmp.yaw_viscous,
            "reference": cmp.reference, "fit_phase_at_mean_position": cmp.drift_phase,
            "omegas_rad_s": cmp.omegas_rad_s.tolist(), "headings_deg": cmp.headings_deg.tolist(),
            "dof": list(DOF_NAMES), "units": list(DOF_UNITS),
            "index_order": "[omega][heading][dof]", "status": cmp.status.tolist(),
            "max_yaw_in_fit_window_deg": np.round(cmp.max_yaw_deg, 4).tolist(),
            "rao_time_domain": cx(cmp.time_domain), "rao_reference": cx(cmp.bem),
            "ratio": nn(cmp.ratio), "phase_difference_deg": nn(cmp.phase_difference_deg)}


def plot_rao(cmp: RaoComparison, params: KayakParams, path: str) -> None:
    """Per DOF |RAO| vs w: the reference as lines (a fine grid), the time-domain fits as points,
    one colour per heading. Written with matplotlib's Agg backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fine = np.linspace(cmp.omegas_rad_s.min(), cmp.omegas_rad_s.max(), 200)
    fig, axes = plt.subplots(2, 3, figsize=(10, 5.6), sharex=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, cmp.headings_deg.size))
    for j, h in enumerate(cmp.headings_deg):
        line = np.abs(bem_rao(params, fine, math.radians(h), cmp.roll_viscous, cmp.heave_pitch_viscous,
                              cmp.surge_sway_viscous, cmp.yaw_viscous))
        for d, ax in enumerate(axes.flat):
            ax.plot(fine, line[:, d], color=colours[j], lw=1.0, label=f"{h:g} deg")
            ok = cmp.status[:, j] == 0
            ax.plot(cmp.omegas_rad_s[ok], np.abs(cmp.time_domain[ok, j, d]), "o", ms=3.5, color=colours[j])
    for d, ax in enumerate(axes.flat):
        ax.set_title(DOF_NAMES[d], fontsize=9)
        ax.set_ylabel(f"|RAO| ({DOF_UNITS[d]})", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("w (rad/s)", fontsize=8)
    axes[0, 0].legend(fontsize=7, title="heading", title_fontsize=7)
    fig.suptitle(f"lines: frequency-domain RAO ({cmp.reference}); "
                 f"points: time domain, a = {cmp.amplitude_m:g} m", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


__all__ = ["DOF_NAMES", "rigid_body_mass_matrix", "interpolate_in_frequency", "interpolate_in_heading",
           "response_amplitude_operator", "roll_viscous_damping_n_m_s", "ViscousTerms", "orbital_velocity",
           "viscous_reference_terms", "linear_reference_rao", "reference_has_manoeuvring_damping", "bem_rao",
           "regular_sea", "run_cases",
           "run_regular_waves", "whole_period_window", "fit_harmonic", "drift_phase_rad", "RaoComparison",
           "compare_rao", "wave_slope_rad_m", "markdown_table", "to_json_dict", "plot_rao"]
