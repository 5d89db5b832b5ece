"""Vehicle parameters of the kayak ASV, in one typed dataclass.

Every value names its source. "estimate" marks a number derived by the method
named beside it rather than measured on the paper's platform (the paper gives no
parameters). Sources:

* [P]   the paper, ``shared/seeds/000_74f09cfe39d7908d.txt`` (section II: a 4 m Ocean
        Kayak with a Torqeedo vectored thruster).
* [PHY] ``shared/reference/physics.md`` section 2 (hull and thruster specs, hydrostatic
        estimates "the Otter way").
* [F21] Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.
        2021, and its PythonVehicleSimulator ``otter.py`` (added-mass fractions,
        damping ratios, time constants).

Frame: NED (x north, y east, z down), body axes x forward, y starboard, z down.
The origin of the body frame is the centre of gravity (CG), as in the paper's eq. 1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

RHO_WATER_KG_M3 = 1025.0  # sea water [F21]
GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class KayakParams:
    """Parameters of the 6-DOF kayak model (SI units throughout)."""

    # --- hull: Ocean Kayak Prowler 13 class [PHY] ---
    mass_kg: float = 52.0  # hull 28 + thruster 9 + electronics 15, unmanned [PHY]
    length_m: float = 4.1  # overall length [PHY]
    waterline_length_m: float = 3.8  # estimate [PHY]
    waterline_beam_m: float = 0.62  # estimate [PHY]
    block_coefficient: float = 0.45  # C_b, estimate [PHY]
    waterplane_coefficient: float = 0.75  # C_w, estimate [PHY]
    gm_transverse_m: float = 0.68  # GM_T, unmanned, KG 0.21 m, estimate [PHY]
    roll_gyration_radius_m: float = 0.248  # r44 = 0.4 * waterline beam, estimate (Otter rule [F21])
    pitch_gyration_radius_m: float = 1.025  # r55 = r66 = 0.25 * length, estimate (Otter rule [F21])

    # --- added mass as fractions of the rigid-body terms, estimate (Otter choices [F21]) ---
    added_mass_surge_frac: float = 0.1  # -Xu_dot / m
    added_mass_sway_frac: float = 0.5  # -Yv_dot / m; Otter uses 1.5 for a twin hull, a slender kayak less
    added_mass_heave_frac: float = 1.0  # -Zw_dot / m
    added_mass_roll_frac: float = 0.2  # -Kp_dot / Ixx
    added_mass_pitch_frac: float = 0.8  # -Mq_dot / Iyy
    added_mass_yaw_frac: float = 0.8  # -Nr_dot / Izz; Otter 1.7 (twin hull), estimate

    # --- damping ---
    surge_time_constant_s: float = 20.0  # linear surge damping Xu = -M11 / T [F21 Otter]
    surge_quadratic_drag_ns2_m2: float = 15.43  # X_|u|u, fitted: 150 N static thrust -> 2.19 m/s top speed
    sway_time_constant_s: float = 1.0  # Yv = -M22 / T [F21 Otter]
    yaw_time_constant_s: float = 1.0  # Nr = -M66 / T [F21 Otter]
    yaw_quadratic_factor: float = 10.0  # Nr (1 + 10 |r|) r [F21 Otter]
    crossflow_drag_coefficient: float = 0.6  # 2-D C_d of a flat shallow section, estimate (Hoerner)
    heave_damping_ratio: float = 0.3  # fraction of critical [F21 Otter]
    roll_damping_ratio: float = 0.2  # [F21 Otter]
    pitch_damping_ratio: float = 0.4  # [F21 Otter]
    pitch_waterplane_inertia_factor: float = 0.7  # I_L = f * C_w * L^3 B / 12, estimate

    # --- thruster: Torqeedo Ultralight 403 class, vectored (paper eqs. 8-9) ---
    max_thrust_n: float = 150.0  # static thrust, unverified [PHY]
    zero_thrust_speed_m_s: float = 4.69  # T(u) = T0 (1 - u/u0): fits 150 N static, ~80 N at 2.19 m/s [PHY]
    thrust_time_constant_s: float = 0.3  # first-order motor/propeller lag, estimate
    thruster_x_m: float = -1.9  # x_p: thruster aft of the CG (negative), estimate [PHY]
    max_steering_angle_rad: float = math.radians(35.0)  # +/-30..45 deg [PHY], estimate
    max_steering_rate_rad_s: float = math.radians(60.0)  # slow end of a hobby servo [PHY]

    # --- waves ---
    drift_reflection_coefficient: float = 0.1  # fraction of wall-sided drift reflected, estimate (see waves.py)
    drift_time_constant_s: float = 20.0  # correlation time of the slowly varying drift, estimate
    drift_relative_std: float = 0.5  # std of the drift about its mean, relative, estimate

    # --- validity domain ---
    max_roll_rad: float = 1.2  # |phi| above this counts as a capsize
    max_pitch_rad: float = 1.2  # keeps away from the theta = pi/2 Euler singularity (eq. 4)

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not math.isfinite(v):
                raise ValueError(f"KayakParams.{f.name} = {v!r} must be finite")
        positive = [f.name for f in fields(self) if f.name != "thruster_x_m"]
        for name in positive:
            if getattr(self, name) < 0:
                raise ValueError(f"KayakParams.{name} = {getattr(self, name)!r} must be >= 0")
        for name in ("mass_kg", "waterline_length_m", "waterline_beam_m", "max_thrust_n",
                     "zero_thrust_speed_m_s", "thrust_time_constant_s", "max_steering_angle_rad",
                     "max_steering_rate_rad_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"KayakParams.{name} = {getattr(self, name)!r} must be > 0")
        if not self.max_steering_angle_rad < math.pi / 2:
            raise ValueError(
                f"KayakParams.max_steering_angle_rad = {self.max_steering_angle_rad!r} must be in (0, pi/2)")

    # --- derived quantities (documented estimates) ---
    @property
    def displacement_m3(self) -> float:
        return self.mass_kg / RHO_WATER_KG_M3

    @property
    def draft_m(self) -> float:
        return self.displacement_m3 / (
            self.block_coefficient * self.waterline_length_m * self.waterline_beam_m)

    @property
    def waterplane_area_m2(self) -> float:
        return self.waterplane_coefficient * self.waterline_length_m * self.waterline_beam_m

    @property
    def inertia_kg_m2(self) -> tuple[float, float, float]:
        """(Ixx, Iyy, Izz) about the CG from the radii of gyration."""
        m = self.mass_kg
        return (m * self.roll_gyration_radius_m**2,
                m * self.pitch_gyration_radius_m**2,
                m * self.pitch_gyration_radius_m**2)

    @property
    def restoring_n(self) -> tuple[float, float, float]:
        """(G33 [N/m], G44 [N m/rad], G55 [N m/rad]): rho g A_w, rho g V GM_T, rho g V GM_L."""
        rg = RHO_WATER_KG_M3 * GRAVITY_M_S2
        L, B = self.waterline_length_m, self.waterline_beam_m
        inertia_l = self.pitch_waterplane_inertia_factor * self.waterplane_coefficient * L**3 * B / 12.0
        gm_l = inertia_l / self.displacement_m3  # BM_L dominates GM_L
        return (rg * self.waterplane_area_m2,
                rg * self.displacement_m3 * self.gm_transverse_m,
                rg * self.displacement_m3 * gm_l)

    @property
    def mass_matrix_diag(self) -> np.ndarray:
        """Diagonal of M = M_RB + M_A (kg, kg m^2)."""
        m = self.mass_kg
        ixx, iyy, izz = self.inertia_kg_m2
        return np.array([
            m * (1 + self.added_mass_surge_frac), m * (1 + self.added_mass_sway_frac),
            m * (1 + self.added_mass_heave_frac), ixx * (1 + self.added_mass_roll_frac),
            iyy * (1 + self.added_mass_pitch_frac), izz * (1 + self.added_mass_yaw_frac)])

    @property
    def natural_periods_s(self) -> tuple[float, float, float]:
        """Undamped heave, roll, pitch natural periods 2 pi sqrt(M_ii / G_ii)."""
        M = self.mass_matrix_diag
        g33, g44, g55 = self.restoring_n
        return tuple(2 * math.pi * math.sqrt(M[i] / g) for i, g in ((2, g33), (3, g44), (4, g55)))

    def thrust_n(self, thrust_fraction: float, surge_speed_m_s: float) -> float:
        """Delivered thrust for a commanded fraction of static thrust at surge speed u."""
        return thrust_fraction * self.max_thrust_n * max(0.0, 1.0 - surge_speed_m_s / self.zero_thrust_speed_m_s)

    def steady_speed_m_s(self, thrust_fraction: float) -> float:
        """Calm-water straight-line speed where thrust equals surge resistance."""
        M = self.mass_matrix_diag
        xu = M[0] / self.surge_time_constant_s
        a = self.surge_quadratic_drag_ns2_m2
        t0 = thrust_fraction * self.max_thrust_n
        b = xu + t0 / self.zero_thrust_speed_m_s
        return (-b + math.sqrt(b * b + 4 * a * t0)) / (2 * a)

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


# Indices of the packed parameter vector read by the compiled kernels.
(P_M11, P_M22, P_M33, P_M44, P_M55, P_M66,          # total mass matrix diagonal
 P_MRB, P_IXX, P_IYY, P_IZZ,                          # rigid body
 P_XU, P_XUU, P_YV, P_NR, P_NRR,                      # linear / quadratic damping
 P_ZW, P_KP, P_MQ,                                    # heave / roll / pitch damping
 P_G33, P_G44, P_G55,                                 # restoring
 P_CDT, P_LWL, P_BWL,                                 # cross-flow: 0.5 rho T Cd, length, beam
 P_TMAX, P_U0, P_TTHR, P_XP, P_AMAX, P_ARATE,         # thruster
 P_DRIFT_TC, P_DRIFT_STD, P_MAXROLL, P_MAXPITCH,
 N_PARAMS) = range(35)


def pack_params(p: KayakParams) -> np.ndarray:
    """Flatten ``p`` into the float64 vector the numba kernels read (indices P_*)."""
    M = p.mass_matrix_diag
    ixx, iyy, izz = p.inertia_kg_m2
    g33, g44, g55 = p.restoring_n
    v = np.zeros(N_PARAMS)
    v[P_M11:P_M66 + 1] = M
    v[P_MRB], v[P_IXX], v[P_IYY], v[P_IZZ] = p.mass_kg, ixx, iyy, izz
    v[P_XU] = M[0] / p.surge_time_constant_s
    v[P_XUU] = p.surge_quadratic_drag_ns2_m2
    v[P_YV] = M[1] / p.sway_time_constant_s
    v[P_NR] = M[5] / p.yaw_time_constant_s
    v[P_NRR] = p.yaw_quadratic_factor
    v[P_ZW] = 2 * p.heave_damping_ratio * math.sqrt(g33 * M[2])
    v[P_KP] = 2 * p.roll_damping_ratio * math.sqrt(g44 * M[3])
    v[P_MQ] = 2 * p.pitch_damping_ratio * math.sqrt(g55 * M[4])
    v[P_G33], v[P_G44], v[P_G55] = g33, g44, g55
    v[P_CDT] = 0.5 * RHO_WATER_KG_M3 * p.draft_m * p.crossflow_drag_coefficient
    v[P_LWL], v[P_BWL] = p.waterline_length_m, p.waterline_beam_m
    v[P_TMAX], v[P_U0], v[P_TTHR] = p.max_thrust_n, p.zero_thrust_speed_m_s, p.thrust_time_constant_s
    v[P_XP], v[P_AMAX], v[P_ARATE] = p.thruster_x_m, p.max_steering_angle_rad, p.max_steering_rate_rad_s
    v[P_DRIFT_TC], v[P_DRIFT_STD] = p.drift_time_constant_s, p.drift_relative_std
    v[P_MAXROLL], v[P_MAXPITCH] = p.max_roll_rad, p.max_pitch_rad
    return v
