"""Vehicle parameters of the kayak ASV, in one typed dataclass.

Every value names its source. "estimate" marks a number derived by the method
named beside it rather than measured on the paper's platform (the paper gives no
parameters). Sources:

* [P]   the paper, *Trajectory Controller for Autonomous Surface Vehicle Under Sea Waves*
        (section II: a 4 m Ocean Kayak with a Torqeedo vectored thruster).
* [PHY] ``docs/sources.md`` section 2 (hull and thruster specs, hydrostatic
        estimates "the Otter way").
* [F21] Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.
        2021, and its PythonVehicleSimulator ``otter.py`` (damping time constants).
* [F90] Faltinsen, *Sea Loads on Ships and Offshore Structures*, 1990.
* [PF09] Perez & Fossen, "A Matlab toolbox for parametric identification of radiation-force models of
        ships and offshore structures", Modeling, Identification and Control 30(1), 2009.
* [HDB] the hull's hydrodynamic database (``asv_gym/physics/hull``): a parametric mesh of the
        Prowler 13 hull, its hydrostatics integrated from the geometry, and added mass,
        radiation damping and wave excitation computed with the BEM solver capytaine. Added
        mass, radiation damping, hydrostatic restoring, the draft and the roll righting-arm
        curve come from it; ``hydro_database`` names the file (None: the shipped one).

Frame: NED (x north, y east, z down), body axes x forward, y starboard, z down.
The origin of the body frame is the centre of gravity (CG), as in the paper's eq. 1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING

import numpy as np

from .layout import Layout, scalars
from .thruster import propeller_thrust_n

if TYPE_CHECKING:
    from .hull.database import HydroDatabase

RHO_WATER_KG_M3 = 1025.0  # sea water [F21]
RHO_AIR_KG_M3 = 1.226  # air at 15 deg C [F21 sec. 10.1]
GRAVITY_M_S2 = 9.81


N_GZ = 91  # roll righting-arm table in the kernel: 0..180 deg in 2 deg steps
MAX_FACTOR_OVER_DEFAULT = 1000.0  # KayakParams' sanity bound on every number
MASS_TOLERANCE = 0.01  # relative mismatch allowed between mass_kg and the database's displacement


RADIATION_MAX_ORDER = 4  # slots per radiation transfer function in the kernel (hull/radiation.py)
N_RADIATION_PAIRS = 16  # len(hull.radiation.RADIATION_PAIRS)
N_RADIATION_STATES = N_RADIATION_PAIRS * RADIATION_MAX_ORDER
_CHOICES = {"coriolis_rotation": ("body", "yaw"), "radiation_model": ("natural", "memory"),
            "heave_viscous_velocity": ("relative", "body"), "wave_phase_position": ("hull", "mean"),
            "water_velocity_at": ("cg", "waterline_mean")}


@lru_cache(maxsize=8)
def _load_hydro(path: str | None) -> HydroDatabase:
    from .hull.database import SHIPPED_DATABASES, default_database, load_database, shipped_database
    if path is None:
        return default_database()
    return shipped_database(path) if path in SHIPPED_DATABASES else load_database(path)


@dataclass(frozen=True)
class KayakParams:
    """Parameters of the 6-DOF kayak model (SI units throughout)."""

    # --- hull: Ocean Kayak Prowler 13 class [PHY] ---
    mass_kg: float = 52.0  # hull 28 + thruster 9 + electronics 15, unmanned [PHY]; must match the database
    length_m: float = 4.1  # overall length [PHY]
    waterline_length_m: float = 3.8  # at the design draft [HDB mesh]; cross-flow strips and drift facing length
    waterline_beam_m: float = 0.62  # at the design draft [HDB mesh]
    roll_gyration_radius_m: float = 0.248  # r44 = 0.4 * waterline beam, estimate (Otter rule [F21])
    pitch_gyration_radius_m: float = 1.025  # r55 = r66 = 0.25 * length, estimate (Otter rule [F21])
    # path of a hydrodynamic database (.npz) or the name of a shipped one (hull.database.SHIPPED_DATABASES:
    # "kayak_hydro_v3", v3's); None = the shipped kayak of v1 and v2 [HDB]
    hydro_database: str | None = None
    added_mass_scale: float = 1.0  # multiplies the database's added mass; 0 gives the paper's eq. 1 (no M_A)

    # --- damping (viscous, on the velocity relative to the water; radiation damping from [HDB]) ---
    surge_time_constant_s: float = 20.0  # linear surge damping Xu = -M11 / T [F21 Otter]
    surge_quadratic_drag_ns2_m2: float = 15.43  # X_|u|u, fitted: 150 N static thrust -> 2.19 m/s top speed
    sway_time_constant_s: float = 1.0  # Yv = -M22 / T [F21 Otter]
    yaw_time_constant_s: float = 1.0  # Nr = -M66 / T [F21 Otter]
    yaw_quadratic_factor: float = 10.0  # Nr (1 + 10 |r|) r [F21 Otter]
    crossflow_drag_coefficient: float = 0.6  # 2-D C_d of a flat shallow section, estimate (Hoerner)
    heave_viscous_damping_ratio: float = 0.05  # fraction of critical beside radiation damping, estimate
    roll_viscous_damping_ratio: float = 0.10  # eddy making of a round-bilged hull without keels, estimate
    pitch_viscous_damping_ratio: float = 0.05  # estimate

    # --- model version (``ENV_VERSION_PARAMS``: v1 = these defaults, bit for bit; v2 = the BEM-consistent hull) ---
    # C_RB's rotation: "body" = the full omega = (p, q, r) (v1); "yaw" = omega_LF = (0, 0, r), the
    # manoeuvring rate: the products of wave-frequency rates are second-order loads [F21 sec. 6.5, F90 ch. 5]
    coriolis_rotation: str = "body"
    # radiation: "natural" = diagonal M_A and B at the natural frequencies (v1); "memory" = the 6x6
    # A(inf) in M plus the Cummins convolution as fitted state-space models ([F21 sec. 5.4], [PF09], hull/radiation.py)
    radiation_model: str = "natural"
    radiation_max_order: int = 4  # highest order tried for each K_ij(s) ("memory"); the lowest that fits is used
    radiation_fit_tolerance: float = 0.05  # relative RMS error of K_ij(jw) on the database grid that ends the search
    # heave viscous damping on: "relative" = w - w_water at the CG (v1); "body" = the hull's own w, as the
    # seakeeping model's linear viscous damping D_V nu [F21 sec. 5.4, eq. 5.63; F90 sec. 7]
    heave_viscous_velocity: str = "relative"
    # the water velocity that the relative-velocity terms (C_A, the viscous surge and sway damping, the cross-flow
    # drag) see: "cg" = the waves' orbital velocity at the CG, a point (v1, v2); "waterline_mean" = its mean over
    # the waterline length, each strip with its own phase (strip theory [F90 sec. 5]): the same in long waves,
    # ~0 in waves as short as the hull, where the CG's value pushed the hull by Y_v v_water, a load the BEM's
    # hull-integrated excitation does not have (docs/validation.md, the v2 diagnosis)
    water_velocity_at: str = "cg"
    # where the waves' phase is taken: "hull" = the CG's instantaneous position (v1); "mean" = its mean position
    # (the seakeeping frame moving with the average velocity [F21 sec. 5.1]): the first-order loads refer to it, and
    # the hull's own wave-frequency excursion in the phase is a second-order (mean yaw) load kept alone
    wave_phase_position: str = "hull"
    mean_position_time_constant_s: float = 5.0  # low-pass of the mean position's velocity and pull-back, estimate

    # --- thruster: Torqeedo Ultralight 403 class, vectored (paper eqs. 8-9) ---
    max_thrust_n: float = 150.0  # static thrust, unverified [PHY]
    zero_thrust_speed_m_s: float = 4.69  # T(u) = T0 (1 - u/u0): fits 150 N static, ~80 N at 2.19 m/s [PHY]
    thrust_time_constant_s: float = 0.3  # first-order motor/propeller lag, estimate
    thruster_x_m: float = -1.9  # x_p: thruster aft of the CG (negative), estimate [PHY]
    max_steering_angle_rad: float = math.radians(35.0)  # +/-30..45 deg [PHY], estimate
    max_steering_rate_rad_s: float = math.radians(60.0)  # slow end of a hobby servo [PHY]

    # --- waves ---
    drift_reflection_coefficient: float = 0.1  # fraction of wall-sided drift reflected, estimate (sea/drift.py)
    drift_time_constant_s: float = 20.0  # correlation time of the slowly varying drift, estimate
    drift_relative_std: float = 0.5  # std of the drift about its mean, relative, estimate

    # --- current (sea/current.py) and wind (wind.py) ---
    current_time_constant_s: float = 300.0  # slow variation of the current, estimate [F21 sec. 10.3]
    current_speed_relative_std: float = 0.1  # std of the current speed about its mean, relative, estimate
    current_direction_std_rad: float = math.radians(10.0)  # std of its direction, estimate
    frontal_windage_area_m2: float = 0.25  # A_F: 0.71 m x 0.25 m freeboard + thruster head, estimate
    lateral_windage_area_m2: float = 1.0  # A_L: 4.1 m x ~0.2 m freeboard + box, estimate
    wind_coefficient_x: float = 0.6  # C_X, drag form, estimate (Fossen 2021 range 0.5-0.9)
    wind_coefficient_y: float = 0.8  # C_Y, estimate (0.7-0.95)
    windage_centre_x_m: float = -0.3  # x_w: windage centre aft of the CG (thruster head, box), estimate
    gust_relative_std: float = 0.1  # turbulence intensity near the surface, NORSOK N-003 ~0.1
    gust_time_constant_s: float = 10.0  # gust correlation time, estimate

    # --- validity domain ---
    max_roll_rad: float | None = None  # |phi| above this is a capsize; None: the GZ curve's vanishing angle [HDB]
    max_pitch_rad: float = 1.2  # keeps away from the theta = pi/2 Euler singularity (eq. 4)

    def __post_init__(self) -> None:
        for name, allowed in _CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"KayakParams.{name} = {getattr(self, name)!r} must be one of {allowed}")
        if isinstance(self.radiation_max_order, bool) or not isinstance(self.radiation_max_order, int) or not (
                2 <= self.radiation_max_order <= RADIATION_MAX_ORDER):
            raise ValueError(f"KayakParams.radiation_max_order = {self.radiation_max_order!r} must be an integer "
                             f"in [2, {RADIATION_MAX_ORDER}]")
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in _CHOICES:
                continue
            if f.name == "hydro_database":
                if v is not None and not isinstance(v, str):
                    raise TypeError(f"KayakParams.hydro_database = {v!r} must be a path (str) or None")
                continue
            if f.name == "max_roll_rad" and v is None:
                continue
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"KayakParams.{f.name} = {v!r} must be a number, not {type(v).__name__}")
            if isinstance(v, (np.integer, np.floating)):  # numpy scalars are stored as Python numbers
                v = v.item()
                object.__setattr__(self, f.name, v)
            if not math.isfinite(v):
                raise ValueError(f"KayakParams.{f.name} = {v!r} must be finite")
            # a sanity bound, not physics: no parameter of a kayak is 1000x the documented one
            limit = MAX_FACTOR_OVER_DEFAULT * max(abs(f.default) if isinstance(f.default, (int, float)) else 0.0, 1.0)
            if abs(v) > limit:
                raise ValueError(f"KayakParams.{f.name} = {v!r} must be in [-{limit:g}, {limit:g}] "
                                 f"({MAX_FACTOR_OVER_DEFAULT:g} x the default {f.default!r}, or 1)")
        positive = [f.name for f in fields(self) if f.name not in ("thruster_x_m", "hydro_database",
                                                                   "windage_centre_x_m")
                    and f.name not in _CHOICES and getattr(self, f.name) is not None]
        for name in positive:
            if getattr(self, name) < 0:
                raise ValueError(f"KayakParams.{name} = {getattr(self, name)!r} must be >= 0")
        for name in ("mass_kg", "waterline_length_m", "waterline_beam_m", "max_thrust_n",
                     "zero_thrust_speed_m_s", "thrust_time_constant_s", "max_steering_angle_rad",
                     "max_steering_rate_rad_s", "current_time_constant_s", "gust_time_constant_s",
                     "mean_position_time_constant_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"KayakParams.{name} = {getattr(self, name)!r} must be > 0")
        if not self.max_steering_angle_rad < math.pi / 2:
            raise ValueError(
                f"KayakParams.max_steering_angle_rad = {self.max_steering_angle_rad!r} must be in (0, pi/2)")
        hydro_mass = RHO_WATER_KG_M3 * self.hydro.displacement_m3
        if abs(hydro_mass - self.mass_kg) > MASS_TOLERANCE * self.mass_kg:
            raise ValueError(
                f"KayakParams.mass_kg = {self.mass_kg!r} does not float the hull of the hydrodynamic database "
                f"({hydro_mass:.2f} kg displaced, tolerance {MASS_TOLERANCE:.0%}): rebuild it with "
                "'python -m asv_gym.physics.hull build --mass-kg M --out FILE' and pass hydro_database=FILE")

    # --- the hydrodynamic database and what follows from it ---
    @property
    def hydro(self) -> HydroDatabase:
        """The hull's hydrodynamic database (loaded once per path)."""
        return _load_hydro(self.hydro_database)

    @property
    def displacement_m3(self) -> float:
        return self.hydro.displacement_m3

    @property
    def draft_m(self) -> float:
        return self.hydro.draft_m

    @property
    def waterplane_area_m2(self) -> float:
        return self.hydro.waterplane_area_m2

    @property
    def inertia_kg_m2(self) -> tuple[float, float, float]:
        """(Ixx, Iyy, Izz) about the CG from the radii of gyration."""
        m = self.mass_kg
        return (m * self.roll_gyration_radius_m**2,
                m * self.pitch_gyration_radius_m**2,
                m * self.pitch_gyration_radius_m**2)

    @property
    def restoring_n(self) -> tuple[float, float, float]:
        """(C33 [N/m], C44 [N m/rad], C55 [N m/rad]) from the database's restoring matrix."""
        c = self.hydro.restoring
        return float(c[2, 2]), float(c[3, 3]), float(c[4, 4])

    @cached_property
    def _hydro_coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(added mass diag (6,), radiation damping diag (6,), frequencies (6,)) at which they are taken.

        Surge, sway and yaw (manoeuvring, slow): the database's lowest frequency, the
        zero-frequency limit of manoeuvring theory (Fossen 2021 sec. 6.1), no radiation
        damping. Heave, roll and pitch: at their undamped natural frequency
        w_n = sqrt(C_ii / (M_RB,ii + A_ii(w_n))), found by fixed-point iteration, where the
        hull's free oscillation lives; linear radiation damping B_ii(w_n) there.
        """
        db = self.hydro
        w = db.omega_rad_s
        rigid = np.array([self.mass_kg] * 3 + list(self.inertia_kg_m2))
        scale = self.added_mass_scale
        a = scale * np.array([db.added_mass[0, i, i] for i in range(6)])
        b = np.zeros(6)
        freq = np.full(6, w[0])
        c = self.restoring_n
        for i, ci in zip((2, 3, 4), c, strict=True):
            aw = scale * np.array([db.added_mass[j, i, i] for j in range(len(w))])
            bw = np.array([db.radiation_damping[j, i, i] for j in range(len(w))])
            wn = math.sqrt(ci / rigid[i])
            for _ in range(50):
                wn = math.sqrt(ci / (rigid[i] + float(np.interp(wn, w, aw))))
            freq[i] = wn
            a[i] = float(np.interp(wn, w, aw))
            b[i] = max(0.0, float(np.interp(wn, w, bw)))
        return a, b, freq

    @property
    def added_mass_diag(self) -> np.ndarray:
        """Diagonal of M_A (kg, kg m^2) at the frequencies of ``_hydro_coefficients``."""
        return self._hydro_coefficients[0].copy()

    @property
    def radiation_damping_diag(self) -> np.ndarray:
        """Linear radiation damping (N s/m, N m s/rad): heave, roll, pitch at w_n; zero otherwise."""
        return self._hydro_coefficients[1].copy()

    @property
    def mass_matrix_diag(self) -> np.ndarray:
        """Diagonal of M = M_RB + M_A (kg, kg m^2)."""
        m = self.mass_kg
        ixx, iyy, izz = self.inertia_kg_m2
        return np.array([m, m, m, ixx, iyy, izz]) + self.added_mass_diag

    @property
    def natural_periods_s(self) -> tuple[float, float, float]:
        """Undamped heave, roll, pitch natural periods 2 pi sqrt(M_ii / C_ii)."""
        M = self.mass_matrix_diag
        g33, g44, g55 = self.restoring_n
        return tuple(2 * math.pi * math.sqrt(M[i] / g) for i, g in ((2, g33), (3, g44), (4, g55)))

    @cached_property
    def vanishing_angle_rad(self) -> float:
        """The roll angle where the database's GZ curve first falls back to zero (rad; pi if never)."""
        db = self.hydro
        h, gz = db.gz_heel_rad, db.gz_m
        j = np.nonzero((gz[1:] <= 0.0) & (gz[:-1] > 0.0) & (h[1:] > 0.0))[0]
        if j.size == 0:
            return math.pi
        k = int(j[0])
        return float(h[k] + gz[k] * (h[k + 1] - h[k]) / (gz[k] - gz[k + 1]))

    @property
    def capsize_roll_rad(self) -> float:
        """|phi| beyond which the hull counts as capsized: ``max_roll_rad`` or the vanishing angle."""
        return self.vanishing_angle_rad if self.max_roll_rad is None else float(self.max_roll_rad)

    @cached_property
    def gz_table_m(self) -> np.ndarray:
        """Righting arm GZ(phi) (m) on the kernel's grid of N_GZ heel angles 0..pi."""
        db = self.hydro
        return np.interp(np.linspace(0.0, math.pi, N_GZ), db.gz_heel_rad, db.gz_m)

    @cached_property
    def excitation_rolloff_rad_s(self) -> float:
        """w_c where the heave excitation |X_3| (head sea) falls to 1/sqrt(2) of its long-wave value:
        the corner of the filter model's load low-pass (``sea/filter.py``)."""
        db = self.hydro
        ib = int(np.argmin(np.abs(np.cos(db.heading_rad) + 1.0)))  # head sea
        x3 = np.abs(db.excitation[:, ib, 2])
        below = np.nonzero(x3 < x3[0] / math.sqrt(2.0))[0]
        if below.size == 0:
            return float(db.omega_rad_s[-1])
        j = int(below[0])
        if j == 0:
            return float(db.omega_rad_s[0])
        # linear interpolation between the grid points around the crossing
        w0, w1, y0, y1 = db.omega_rad_s[j - 1], db.omega_rad_s[j], x3[j - 1], x3[j]
        return float(w0 + (x3[0] / math.sqrt(2.0) - y0) * (w1 - w0) / (y1 - y0))

    def thrust_n(self, thrust_fraction: float, surge_speed_m_s: float) -> float:
        """Delivered thrust (N) for a fraction of static thrust at surge speed u (``thruster.py``'s law)."""
        return float(propeller_thrust_n(float(thrust_fraction), float(surge_speed_m_s), self.max_thrust_n,
                                        self.zero_thrust_speed_m_s))

    def steady_speed_m_s(self, thrust_fraction: float) -> float:
        """Calm-water straight-line speed where thrust equals surge resistance."""
        M = self.mass_matrix_diag
        xu = M[0] / self.surge_time_constant_s
        a = self.surge_quadratic_drag_ns2_m2
        t0 = thrust_fraction * self.max_thrust_n
        b = xu + t0 / self.zero_thrust_speed_m_s
        return (-b + math.sqrt(b * b + 4 * a * t0)) / (2 * a)

    @cached_property
    def radiation_fit(self):
        """The Cummins memory fitted to the database (``hull/radiation.py``; ``radiation_model="memory"``)."""
        from .hull.radiation import RADIATION_PAIRS, fit_radiation
        assert len(RADIATION_PAIRS) == N_RADIATION_PAIRS
        return fit_radiation(self.hydro, self.radiation_max_order, self.radiation_fit_tolerance)

    @property
    def memory_mass_matrix(self) -> np.ndarray:
        """M = M_RB + A(inf) (6 x 6, symmetrised, scaled by ``added_mass_scale``): the mass matrix of the
        Cummins equation (Fossen 2021 eq. 5.43)."""
        m = self.mass_kg
        a = self.added_mass_scale * 0.5 * (self.hydro.added_mass_inf + self.hydro.added_mass_inf.T)
        return np.diag([m, m, m, *self.inertia_kg_m2]) + a

    def to_dict(self) -> dict[str, float | str | None]:
        return asdict(self)


# The packed parameter vector read by the compiled kernels: constants P_<NAME> and N_PARAMS.
PACKED = Layout("P_", (
    *scalars("M11 M22 M33 M44 M55 M66"),  # total mass matrix diagonal
    *scalars("MRB IXX IYY IZZ"),  # rigid body
    *scalars("A11 A22 A33 A44 A55 A66"),  # added mass (C_A: A11, A22, A66 on nu_r)
    *scalars("XU XUU YV NR NRR"),  # viscous linear / quadratic damping
    *scalars("ZW KP MQ"),  # viscous heave / roll / pitch damping
    *scalars("B33 B44 B55"),  # radiation damping
    *scalars("G33 G44 G55 G35 RHOGV"),  # restoring; rho g V for the GZ curve
    *scalars("CDT LWL BWL"),  # cross-flow: 0.5 rho T Cd, length, beam
    *scalars("TMAX U0 TTHR XP AMAX ARATE"),  # thruster
    *scalars("DRIFT_TC DRIFT_STD MAXROLL MAXPITCH WC"),
    *scalars("CUR_TC CUR_USTD CUR_ASTD"),  # current's slow variation
    *scalars("WIND_AF WIND_AL WIND_CX WIND_CY WIND_XW GUST_STD GUST_TC"),  # wind
    ("GZ", N_GZ),  # righting-arm table
    *scalars("CORIOLIS_LF MEMORY HEAVE_BODY MEAN_POS"),  # model switches (1.0 = on): v2's physics
    *scalars("WATER_LMEAN"),  # v3's switch
    *scalars("MEAN_POS_TC"),  # the mean position's time constant
    ("MINV", 36),  # (M_RB + A(inf))^-1, row-major ("memory")
    ("RAD_N", N_RADIATION_PAIRS), ("RAD_I", N_RADIATION_PAIRS), ("RAD_J", N_RADIATION_PAIRS),  # order, i, j
    ("RAD_A", N_RADIATION_STATES), ("RAD_C", N_RADIATION_STATES),  # companion denominators, numerators
), "N_PARAMS")
PACKED.export(globals())


def pack_params(p: KayakParams) -> np.ndarray:
    """Flatten ``p`` into the float64 vector the numba kernels read (``PACKED``, constants P_*)."""
    M = p.mass_matrix_diag  # also sets the viscous damping (time constants, damping ratios) in every version
    A = p.added_mass_diag
    B = p.radiation_damping_diag
    ixx, iyy, izz = p.inertia_kg_m2
    g33, g44, g55 = p.restoring_n
    memory = p.radiation_model == "memory"
    rad_n, rad_i, rad_j = np.ones(N_RADIATION_PAIRS), np.zeros(N_RADIATION_PAIRS), np.zeros(N_RADIATION_PAIRS)
    rad_a, rad_c = np.zeros(N_RADIATION_STATES), np.zeros(N_RADIATION_STATES)
    minv = np.zeros(36)
    if memory:
        fit = p.radiation_fit
        scale = p.added_mass_scale
        for k, (i, j) in enumerate(fit.pairs):
            n, a, c = fit.companion(k, RADIATION_MAX_ORDER)
            rad_n[k], rad_i[k], rad_j[k] = n, i, j
            rad_a[k * RADIATION_MAX_ORDER:(k + 1) * RADIATION_MAX_ORDER] = a
            rad_c[k * RADIATION_MAX_ORDER:(k + 1) * RADIATION_MAX_ORDER] = scale * c
        minv = np.linalg.inv(p.memory_mass_matrix).ravel()
        B = np.zeros(6)  # the memory radiates
    return PACKED.pack(
        CORIOLIS_LF=float(p.coriolis_rotation == "yaw"), MEMORY=float(memory),
        HEAVE_BODY=float(p.heave_viscous_velocity == "body"), MEAN_POS=float(p.wave_phase_position == "mean"),
        WATER_LMEAN=float(p.water_velocity_at == "waterline_mean"),
        MEAN_POS_TC=p.mean_position_time_constant_s, MINV=minv,
        RAD_N=rad_n, RAD_I=rad_i, RAD_J=rad_j, RAD_A=rad_a, RAD_C=rad_c,
        M11=M[0], M22=M[1], M33=M[2], M44=M[3], M55=M[4], M66=M[5],
        MRB=p.mass_kg, IXX=ixx, IYY=iyy, IZZ=izz,
        A11=A[0], A22=A[1], A33=A[2], A44=A[3], A55=A[4], A66=A[5],
        XU=M[0] / p.surge_time_constant_s, XUU=p.surge_quadratic_drag_ns2_m2, YV=M[1] / p.sway_time_constant_s,
        NR=M[5] / p.yaw_time_constant_s, NRR=p.yaw_quadratic_factor,
        ZW=2 * p.heave_viscous_damping_ratio * math.sqrt(g33 * M[2]),
        KP=2 * p.roll_viscous_damping_ratio * math.sqrt(g44 * M[3]),
        MQ=2 * p.pitch_viscous_damping_ratio * math.sqrt(g55 * M[4]),
        B33=B[2], B44=B[3], B55=B[4],
        G33=g33, G44=g44, G55=g55, G35=float(p.hydro.restoring[2, 4]),
        RHOGV=RHO_WATER_KG_M3 * GRAVITY_M_S2 * p.displacement_m3,
        CDT=0.5 * RHO_WATER_KG_M3 * p.draft_m * p.crossflow_drag_coefficient,
        LWL=p.waterline_length_m, BWL=p.waterline_beam_m,
        TMAX=p.max_thrust_n, U0=p.zero_thrust_speed_m_s, TTHR=p.thrust_time_constant_s, XP=p.thruster_x_m,
        AMAX=p.max_steering_angle_rad, ARATE=p.max_steering_rate_rad_s,
        DRIFT_TC=p.drift_time_constant_s, DRIFT_STD=p.drift_relative_std,
        MAXROLL=p.capsize_roll_rad, MAXPITCH=p.max_pitch_rad, WC=p.excitation_rolloff_rad_s,
        CUR_TC=p.current_time_constant_s, CUR_USTD=p.current_speed_relative_std,
        CUR_ASTD=p.current_direction_std_rad,
        WIND_AF=p.frontal_windage_area_m2, WIND_AL=p.lateral_windage_area_m2, WIND_CX=p.wind_coefficient_x,
        WIND_CY=p.wind_coefficient_y, WIND_XW=p.windage_centre_x_m,
        GUST_STD=p.gust_relative_std, GUST_TC=p.gust_time_constant_s,
        GZ=p.gz_table_m)



# The parameters of each env version (``gym.make("ASVTracking-v<N>")``): v1 the defaults above, bit for bit.
ENV_VERSION_PARAMS: dict[int, dict[str, str]] = {
    1: {},
    2: {"coriolis_rotation": "yaw", "radiation_model": "memory", "heave_viscous_velocity": "body",
        "wave_phase_position": "mean"},
    3: {"coriolis_rotation": "yaw", "radiation_model": "memory", "heave_viscous_velocity": "body",
        "wave_phase_position": "mean", "water_velocity_at": "waterline_mean", "hydro_database": "kayak_hydro_v3"},
}


def params_for_env_version(version: int, **overrides) -> KayakParams:
    """``KayakParams`` of env version ``version`` (``ENV_VERSION_PARAMS``), ``overrides`` on top."""
    if version not in ENV_VERSION_PARAMS:
        raise ValueError(f"unknown env version {version!r}; known: {sorted(ENV_VERSION_PARAMS)}")
    return KayakParams(**{**ENV_VERSION_PARAMS[version], **overrides})
