"""Hydrostatics of the hull by strip integration over its sections (independent of capytaine).

Method: the hull is a set of closed section polygons (bottom, sides, deck) on a fine grid of
stations. For a heel phi (trim fixed at zero) and a waterline height d, each section is clipped by
the half-plane below the water and its area and first moments follow from Green's theorem written in
waterline coordinates (u along, w normal to the water), where the waterline segment contributes
nothing:  A = -oint w du,  int w dA = -1/2 oint w^2 du,  int u dA = -oint u w du  (each edge exact for a
polygon). Volumes and moments are integrated along x with the trapezoidal rule. This is the classic
"Bonjean / cross-curve" computation of naval architecture (e.g. Biran & Lopez-Pulido, *Ship
Hydrostatics and Stability*, 2nd ed. 2014, ch. 2-5); large angles up to 180 deg, deck immersion and
chine emergence are included exactly (to the polygon resolution).

Frames: section coordinates are the hull frame of ``geometry.py`` (x forward from mid-length, y port,
z up from the baseline). Every public result is given in the simulator's body frame: x forward,
y starboard, z down, origin at the CG (x_G = LCB at the design draft so the hull floats on an even
keel; y_G = 0; z_G = KG above the baseline). Roll phi > 0 is starboard down (the same physical
rotation in both frames, the x axes coincide).

Closed forms used (Biran & Lopez-Pulido ch. 2, 6; Fossen 2021 ch. 4, the restoring matrix G of a floating vessel):
    BM_T = I_T / V,  BM_L = I_L(about the centre of flotation F) / V,  GM = KB + BM - KG,
    C33 = rho g A_wp,  C35 = C53 = -rho g A_wp (x_F - x_G),
    C44 = rho g V GM_T,  C55 = rho g (I_L + A_wp (x_F - x_G)^2 + V (KB - KG)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..params import GRAVITY_M_S2, RHO_WATER_KG_M3
from .geometry import HullShape, chine_point_m

DEFAULT_MASS_KG = 52.0  # hull 28 + thruster 9 + electronics 15, unmanned [docs/sources.md s2]
DEFAULT_KG_M = 0.21  # CG height above the keel, estimate [docs/sources.md s2]


@dataclass(frozen=True)
class HullSections:
    """Closed section polygons on a station grid: x (n,), polygons (n, M, 2) of (y port, z up), CCW."""

    x_m: np.ndarray
    polygons_m: np.ndarray

    def __post_init__(self) -> None:
        if self.x_m.ndim != 1 or self.polygons_m.shape[0] != self.x_m.size or self.polygons_m.shape[2] != 2:
            raise ValueError(f"HullSections: x {self.x_m.shape} and polygons {self.polygons_m.shape} do not match")
        if np.any(np.diff(self.x_m) <= 0):
            raise ValueError("HullSections.x_m must be strictly increasing")


def hull_sections(shape: HullShape, n_stations: int = 1201, n_girth: int = 96, n_deck: int = 4) -> HullSections:
    """Section polygons of the parametric hull: port side keel -> deck edge, deck, starboard side back (CCW)."""
    u, v = shape.normalised_sections(n_girth)
    xs = np.unique(np.append(np.linspace(shape.x_stern_m, shape.x_bow_m, n_stations), shape.x_max_beam_m))
    polys = []
    for x in xs:
        sec = shape._scale_section(float(x), u, v)  # keel -> port deck edge (y >= 0)
        b, zd = float(shape.half_beam_m(x)), float(shape.deck_height_m(x))
        deck_y = np.linspace(b, -b, n_deck + 2)[1:-1]
        deck = np.column_stack([deck_y, np.full_like(deck_y, zd)])
        stbd = (sec[::-1] * np.array([-1.0, 1.0]))[:-1]  # starboard deck edge -> just before the keel
        polys.append(np.vstack([sec, deck, stbd]))
    return HullSections(xs, np.array(polys))


def box_sections(length_m: float, beam_m: float, depth_m: float, n_stations: int = 11, n_side: int = 8) -> HullSections:
    """Rectangular box hull (for exact closed-form checks), baseline at z = 0, centred at x = 0."""
    b = beam_m / 2
    bottom = np.column_stack([np.linspace(-b, b, n_side + 1)[:-1], np.zeros(n_side)])
    side_p = np.column_stack([np.full(n_side, b), np.linspace(0, depth_m, n_side + 1)[:-1]])
    top = np.column_stack([np.linspace(b, -b, n_side + 1)[:-1], np.full(n_side, depth_m)])
    side_s = np.column_stack([np.full(n_side, -b), np.linspace(depth_m, 0, n_side + 1)[:-1]])
    poly = np.vstack([bottom, side_p, top, side_s])
    xs = np.linspace(-length_m / 2, length_m / 2, n_stations)
    return HullSections(xs, np.repeat(poly[None], n_stations, axis=0))


def clipped_section_moments(polygons: np.ndarray, phi_rad: float, d_m: float) -> tuple[np.ndarray, ...]:
    """Area and centroid (y, z) of each section below the waterline y sin(phi) + z cos(phi) = d.

    Green's theorem in waterline coordinates (u, w) = (y c - z s, y s + z c - d), each polygon edge
    clipped to w <= 0 (exact for straight edges). Returns (area (n,), y_c (n,), z_c (n,)).
    """
    s, c = math.sin(phi_rad), math.cos(phi_rad)
    y, z = polygons[..., 0], polygons[..., 1]
    u = y * c - z * s
    w = y * s + z * c - d_m
    ua, wa = u, w
    ub, wb = np.roll(u, -1, axis=1), np.roll(w, -1, axis=1)
    below_a, below_b = wa <= 0, wb <= 0
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(wa != wb, wa / (wa - wb), 0.0)  # crossing fraction along the edge
    uc = ua + f * (ub - ua)
    # clipped segment end points (a', b'), zero-length if the edge is fully above
    u0 = np.where(below_a, ua, uc)
    w0 = np.where(below_a, wa, 0.0)
    u1 = np.where(below_b, ub, uc)
    w1 = np.where(below_b, wb, 0.0)
    keep = below_a | below_b
    du = np.where(keep, u1 - u0, 0.0)
    area = -np.sum(du * (w0 + w1) / 2, axis=1)
    m_w = -np.sum(du * (w0**2 + w0 * w1 + w1**2) / 3, axis=1) / 2  # int w dA
    m_u = -np.sum(du * (2 * u0 * w0 + u0 * w1 + u1 * w0 + 2 * u1 * w1) / 6, axis=1)  # int u dA
    with np.errstate(divide="ignore", invalid="ignore"):
        uc_ = np.where(area > 0, m_u / area, 0.0)
        wc_ = np.where(area > 0, m_w / area, 0.0)
    yc = uc_ * c + (wc_ + d_m) * s
    zc = -uc_ * s + (wc_ + d_m) * c
    return area, yc, zc


def immersed_volume(sections: HullSections, phi_rad: float, d_m: float) -> tuple[float, np.ndarray]:
    """Submerged volume [m^3] and centre of buoyancy (x, y, z) in the hull frame, heel phi, waterline d."""
    a, yc, zc = clipped_section_moments(sections.polygons_m, phi_rad, d_m)
    x = sections.x_m
    vol = float(np.trapezoid(a, x))
    if vol <= 0:
        return 0.0, np.full(3, np.nan)
    cb = np.array([np.trapezoid(a * x, x), np.trapezoid(a * yc, x), np.trapezoid(a * zc, x)]) / vol
    return vol, cb


def waterline_for_volume(sections: HullSections, phi_rad: float, volume_m3: float) -> float:
    """Waterline height d with immersed volume = volume_m3 at heel phi (brentq on the monotone V(d))."""
    y, z = sections.polygons_m[..., 0], sections.polygons_m[..., 1]
    h = y * math.sin(phi_rad) + z * math.cos(phi_rad)
    lo, hi = float(h.min()), float(h.max())
    total = immersed_volume(sections, phi_rad, hi + 1e-9)[0]
    if not 0 < volume_m3 < total:
        raise ValueError(f"volume {volume_m3!r} m^3 must be in (0, {total:.5f}) m^3 (the closed hull's volume)")
    return brentq(lambda d: immersed_volume(sections, phi_rad, d)[0] - volume_m3, lo, hi, xtol=1e-12, rtol=1e-12)


def waterplane(sections: HullSections, draft_m: float) -> dict[str, float]:
    """Upright waterplane at z = draft: area, centre of flotation x_F, I_T (about x axis), I_L (about F).

    The half-breadth at each station is the section's crossing of z = draft (sections are symmetric).
    """
    y, z = sections.polygons_m[..., 0], sections.polygons_m[..., 1]
    yn, zn = np.roll(y, -1, axis=1), np.roll(z, -1, axis=1)
    cross = ((z - draft_m) * (zn - draft_m) <= 0) & (z != zn)
    with np.errstate(divide="ignore", invalid="ignore"):
        yx = np.where(cross, y + (draft_m - z) / (zn - z) * (yn - y), np.nan)
    any_cross = np.any(cross, axis=1)
    hi = np.max(np.where(cross, yx, -np.inf), axis=1)
    lo = np.min(np.where(cross, yx, np.inf), axis=1)
    width = np.where(any_cross, hi - lo, 0.0)
    x = sections.x_m
    area = _integrate_linear(x, width, 0)
    x_f = _integrate_linear(x, width, 1) / area
    i_t = float(np.trapezoid(width**3 / 12, x))
    i_l = _integrate_linear(x, width, 2) - area * x_f**2
    return {"area_m2": area, "x_f_m": x_f, "i_t_m4": i_t, "i_l_m4": i_l, "length_m": float(np.ptp(x[width > 0]))}


_GAUSS3 = (np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)]), np.array([5.0, 8.0, 5.0]) / 9.0)


def _integrate_linear(x: np.ndarray, f: np.ndarray, power: int) -> float:
    """int f(x) x^power dx with f piecewise linear between stations (3-point Gauss per interval: exact)."""
    t, w = _GAUSS3
    h = np.diff(x)
    mid = 0.5 * (x[1:] + x[:-1])
    total = 0.0
    for ti, wi in zip(t, w, strict=True):
        xq = mid + 0.5 * h * ti
        fq = f[:-1] + (f[1:] - f[:-1]) * (0.5 + 0.5 * ti)
        total += float(np.sum(0.5 * h * wi * fq * xq**power))
    return total


@dataclass(frozen=True)
class Hydrostatics:
    """Upright hydrostatics at the design draft. Positions in the body frame (x fwd, y stbd, z down, CG origin)."""

    mass_kg: float
    kg_m: float  # CG height above the baseline (keel)
    displacement_m3: float
    draft_m: float
    waterplane_area_m2: float
    waterline_length_m: float
    x_cg_hull_m: float  # CG x in the hull frame (= LCB at the design draft)
    centre_of_buoyancy_m: np.ndarray  # (3,) B relative to G, body frame
    centre_of_flotation_x_m: float  # x_F - x_G
    kb_m: float
    bm_t_m: float
    bm_l_m: float
    gm_t_m: float
    gm_l_m: float
    restoring: np.ndarray  # (6, 6) about the CG, body frame


def compute_hydrostatics(sections: HullSections, mass_kg: float = DEFAULT_MASS_KG, kg_m: float = DEFAULT_KG_M,
                         rho: float = RHO_WATER_KG_M3, g: float = GRAVITY_M_S2) -> Hydrostatics:
    """Draft, waterplane, B, BM, GM and the 6x6 restoring matrix of a free-floating hull of the given mass."""
    if not (math.isfinite(mass_kg) and mass_kg > 0):
        raise ValueError(f"mass_kg = {mass_kg!r} must be > 0")
    if not (math.isfinite(kg_m) and kg_m >= 0):
        raise ValueError(f"kg_m = {kg_m!r} must be >= 0")
    vol = mass_kg / rho
    draft = waterline_for_volume(sections, 0.0, vol)
    _, cb = immersed_volume(sections, 0.0, draft)
    wp = waterplane(sections, draft)
    x_g = float(cb[0])
    kb = float(cb[2])
    bm_t = wp["i_t_m4"] / vol
    bm_l = wp["i_l_m4"] / vol
    gm_t = kb + bm_t - kg_m
    gm_l = kb + bm_l - kg_m
    rg = rho * g
    xf = wp["x_f_m"] - x_g
    c = np.zeros((6, 6))
    c[2, 2] = rg * wp["area_m2"]
    c[2, 4] = c[4, 2] = -rg * wp["area_m2"] * xf
    c[3, 3] = rg * vol * gm_t
    c[4, 4] = rg * (wp["i_l_m4"] + wp["area_m2"] * xf**2 + vol * (kb - kg_m))
    cb_body = np.array([cb[0] - x_g, -cb[1], kg_m - cb[2]])
    return Hydrostatics(mass_kg=mass_kg, kg_m=kg_m, displacement_m3=vol, draft_m=draft,
                        waterplane_area_m2=wp["area_m2"], waterline_length_m=wp["length_m"], x_cg_hull_m=x_g,
                        centre_of_buoyancy_m=cb_body, centre_of_flotation_x_m=xf, kb_m=kb, bm_t_m=bm_t,
                        bm_l_m=bm_l, gm_t_m=gm_t, gm_l_m=gm_l, restoring=c)


def righting_arm(sections: HullSections, hs: Hydrostatics, phi_rad: float) -> float:
    """GZ(phi) [m] at constant displacement (free to heave), trim fixed at zero; > 0 rights the hull.

    Moment of buoyancy about G for a heel phi (starboard down): GZ = dz_up sin(phi) - dy_port cos(phi),
    with (dy, dz) = B - G in the hull frame (y port, z up). Small phi: GZ -> GM_T phi.
    """
    d = waterline_for_volume(sections, phi_rad, hs.displacement_m3)
    _, cb = immersed_volume(sections, phi_rad, d)
    dy, dz = cb[1], cb[2] - hs.kg_m
    return float(dz * math.sin(phi_rad) - dy * math.cos(phi_rad))


def gz_curve(sections: HullSections, hs: Hydrostatics,
             heel_rad: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Roll righting-arm curve GZ(phi) on phi in [0, pi] (default 1 deg steps). GZ(-phi) = -GZ(phi)."""
    if heel_rad is None:
        heel_rad = np.radians(np.arange(0.0, 180.5, 1.0))
    heel_rad = np.asarray(heel_rad, dtype=float)
    gz = np.array([righting_arm(sections, hs, float(p)) for p in heel_rad])
    gz[np.isclose(heel_rad, 0.0)] = 0.0
    return heel_rad, gz


def vanishing_angle_rad(heel_rad: np.ndarray, gz_m: np.ndarray) -> float:
    """First heel after the GZ maximum where GZ crosses zero downwards (linear interpolation); pi if none."""
    k0 = int(np.argmax(gz_m))
    for k in range(k0, len(gz_m) - 1):
        if gz_m[k] > 0 >= gz_m[k + 1]:
            return float(heel_rad[k] + gz_m[k] / (gz_m[k] - gz_m[k + 1]) * (heel_rad[k + 1] - heel_rad[k]))
    return float(heel_rad[-1])


def immersion_curve(sections: HullSections, hs: Hydrostatics, n: int = 61) -> tuple[np.ndarray, np.ndarray]:
    """Upright submerged volume V(s) for a sinkage s (m, > 0 deeper) from fully emerged to deck awash.

    s runs from -draft (waterline at the keel, V = 0) to the lowest deck height minus the draft.
    """
    z_deck_min = float(sections.polygons_m[..., 1].max(axis=1)[1:-1].min())
    s = np.linspace(-hs.draft_m, z_deck_min - hs.draft_m, n)
    v = np.array([immersed_volume(sections, 0.0, hs.draft_m + si)[0] for si in s])
    v[0] = 0.0
    return s, v


def chine_emergence_angle_rad(shape: HullShape, sections: HullSections, hs: Hydrostatics) -> float:
    """Heel (free to heave) at which the raised side's chine leaves the water at the max-beam station.

    The chine point is the tangent point where the flat bottom meets the chine arc; for phi > 0
    (starboard down) the port chine (y > 0 in the hull frame) rises: its height above the heeled
    waterline is y sin(phi) + z cos(phi) - d(phi).
    """
    y_c, z_c = chine_point_m(shape)

    def height(phi: float) -> float:
        return y_c * math.sin(phi) + z_c * math.cos(phi) - waterline_for_volume(sections, phi, hs.displacement_m3)

    if height(0.0) >= 0:
        return 0.0
    return float(brentq(height, 0.0, math.radians(80), xtol=1e-8))
