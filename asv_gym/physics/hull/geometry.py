"""Parametric hull of the paper's kayak (Ocean Kayak Prowler 13 class), generated in code.

The hull is described by stations along x and one section curve per station:

* planform: half-beam at the deck b(x) = (B/2) (1 - xi^p), xi the distance from the
  maximum-beam station to the bow (stern) tip as a fraction of that run, a fine bow
  (p_bow = 2, a parabolic entry) and a fuller stern (p_stern = 3);
* keel line (rocker): z_k(x) = R ((x - x0) / (x_tip - x0))^2 beyond a start station x0, fore and aft;
* sheer: the deck height z_d(x) rises from the midship depth D to the bow / stern heights (quadratic);
* sections: a flat-ish bottom (small deadrise), a rounded chine (circular arc) and a flared straight
  side up to a flat deck (sit-on-top). The shape is built once in metres at midship ("U" section)
  and once as a V section; a station's section blends the two (fine, V-shaped ends) and is scaled to
  the station's half-beam b(x) and depth z_d(x) - z_k(x).

Frame of this module ("hull frame"): x forward from mid-length, y to PORT, z UP from the baseline
(the lowest point of the keel), i.e. capytaine's axes shifted. The body frame of the simulator
(x forward, y starboard, z down, origin at the CG) is applied in ``hydrostatics.py`` / ``build.py``.

Sources: overall length and beam from the retailer's specification of the Prowler 13
(``docs/sources.md`` section 2: 4.1 m x 0.71 m); every other number is an
"estimate" (a plausible sit-on-top shape, chosen so the waterline is ~3.8 m long like docs/sources.md's
estimate and so the chine emerges near 9-10 deg of heel at the 52 kg design draft).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np


@dataclass(frozen=True)
class HullShape:
    """Dimensions of the parametric kayak hull (metres, radians)."""

    length_overall_m: float = 4.1  # Prowler 13 spec [docs/sources.md s2]
    beam_max_m: float = 0.71  # Prowler 13 spec [docs/sources.md s2]
    depth_m: float = 0.30  # keel to deck at midship, estimate (sit-on-top hulls are ~0.3 m deep)
    bow_height_m: float = 0.38  # deck height above the baseline at the bow tip (sheer), estimate
    stern_height_m: float = 0.32  # deck height at the stern tip, estimate
    x_max_beam_m: float = -0.15  # max-beam station aft of mid-length: fuller stern, estimate
    bow_planform_exponent: float = 2.0  # p in b = (B/2)(1 - xi^p): parabolic fine entry, estimate
    stern_planform_exponent: float = 3.0  # fuller run aft, estimate
    bow_rocker_m: float = 0.12  # keel rise at the bow tip, estimate
    bow_rocker_start_m: float = 1.4  # x where the keel starts rising forward, estimate
    stern_rocker_m: float = 0.08  # keel rise at the stern tip, estimate
    stern_rocker_start_m: float = -1.5  # x where the keel starts rising aft, estimate
    deadrise_rad: float = math.radians(2.0)  # midship bottom deadrise ("flat-ish"), estimate
    chine_radius_m: float = 0.10  # midship chine radius, estimate (sets the chine emergence near 9 deg)
    flare_rad: float = math.radians(12.0)  # side flare from the vertical, estimate
    end_deadrise_rad: float = math.radians(20.0)  # V section towards the tips, estimate
    end_chine_radius_m: float = 0.03  # estimate
    end_flare_rad: float = math.radians(5.0)  # estimate
    bow_v_fraction: float = 1.0  # weight of the V section at the bow tip (0: U everywhere), estimate
    stern_v_fraction: float = 0.5  # at the stern tip: the stern stays fuller, estimate

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"HullShape.{f.name} = {v!r} must be a finite number")
        half = self.length_overall_m / 2
        for name in ("length_overall_m", "beam_max_m", "depth_m", "bow_height_m", "stern_height_m",
                     "bow_planform_exponent", "stern_planform_exponent", "chine_radius_m", "end_chine_radius_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"HullShape.{name} = {getattr(self, name)!r} must be > 0")
        for name in ("bow_rocker_m", "stern_rocker_m"):
            v = getattr(self, name)
            if not 0 <= v < min(self.bow_height_m, self.stern_height_m):
                raise ValueError(f"HullShape.{name} = {v!r} must be in [0, tip deck height)")
        if not -half < self.x_max_beam_m < half:
            raise ValueError(f"HullShape.x_max_beam_m = {self.x_max_beam_m!r} must be in (-{half}, {half})")
        if not self.x_max_beam_m <= self.bow_rocker_start_m < half:
            raise ValueError(f"HullShape.bow_rocker_start_m = {self.bow_rocker_start_m!r} must be in "
                             f"[x_max_beam_m, {half})")
        if not -half < self.stern_rocker_start_m <= self.x_max_beam_m:
            raise ValueError(f"HullShape.stern_rocker_start_m = {self.stern_rocker_start_m!r} must be in "
                             f"(-{half}, x_max_beam_m]")
        for name in ("deadrise_rad", "end_deadrise_rad", "flare_rad", "end_flare_rad"):
            v = getattr(self, name)
            if not 0 <= v < math.radians(45):
                raise ValueError(f"HullShape.{name} = {v!r} must be in [0, pi/4)")
        for name in ("bow_v_fraction", "stern_v_fraction"):
            v = getattr(self, name)
            if not 0 <= v <= 1:
                raise ValueError(f"HullShape.{name} = {v!r} must be in [0, 1]")
        # The midship sections must be constructible (a flat part of non-negative width).
        for d, r, a in ((self.deadrise_rad, self.chine_radius_m, self.flare_rad),
                        (self.end_deadrise_rad, self.end_chine_radius_m, self.end_flare_rad)):
            _section_in_metres(self.beam_max_m / 2, self.depth_m, d, r, a, 8)

    def to_dict(self) -> dict[str, float]:
        return asdict(self)

    # --- longitudinal distributions (hull frame, x forward from mid-length) ---
    @property
    def x_stern_m(self) -> float:
        return -self.length_overall_m / 2

    @property
    def x_bow_m(self) -> float:
        return self.length_overall_m / 2

    def half_beam_m(self, x: np.ndarray) -> np.ndarray:
        """Deck half-beam b(x): (B/2)(1 - xi^p) fore and aft of the max-beam station."""
        x = np.asarray(x, dtype=float)
        xm = self.x_max_beam_m
        xi_f = np.clip((x - xm) / (self.x_bow_m - xm), 0.0, 1.0)
        xi_a = np.clip((xm - x) / (xm - self.x_stern_m), 0.0, 1.0)
        f = np.where(x >= xm, 1.0 - xi_f**self.bow_planform_exponent, 1.0 - xi_a**self.stern_planform_exponent)
        return 0.5 * self.beam_max_m * np.clip(f, 0.0, 1.0)

    def keel_height_m(self, x: np.ndarray) -> np.ndarray:
        """Keel (centre-line bottom) height above the baseline z_k(x): quadratic rocker at the ends."""
        x = np.asarray(x, dtype=float)
        xf = np.clip((x - self.bow_rocker_start_m) / (self.x_bow_m - self.bow_rocker_start_m), 0.0, 1.0)
        xa = np.clip((self.stern_rocker_start_m - x) / (self.stern_rocker_start_m - self.x_stern_m), 0.0, 1.0)
        return self.bow_rocker_m * xf**2 + self.stern_rocker_m * xa**2

    def deck_height_m(self, x: np.ndarray) -> np.ndarray:
        """Deck (gunwale) height above the baseline z_d(x): quadratic sheer from D to the tip heights."""
        x = np.asarray(x, dtype=float)
        xm = self.x_max_beam_m
        xi_f = np.clip((x - xm) / (self.x_bow_m - xm), 0.0, 1.0)
        xi_a = np.clip((xm - x) / (xm - self.x_stern_m), 0.0, 1.0)
        return (self.depth_m + (self.bow_height_m - self.depth_m) * xi_f**2
                + (self.stern_height_m - self.depth_m) * xi_a**2)

    def v_weight(self, x: np.ndarray) -> np.ndarray:
        """Blend weight of the V section (0 midship, bow/stern fraction at the tips, quadratic)."""
        x = np.asarray(x, dtype=float)
        xm = self.x_max_beam_m
        xi_f = np.clip((x - xm) / (self.x_bow_m - xm), 0.0, 1.0)
        xi_a = np.clip((xm - x) / (xm - self.x_stern_m), 0.0, 1.0)
        return self.bow_v_fraction * xi_f**2 + self.stern_v_fraction * xi_a**2

    # --- sections ---
    def normalised_sections(self, n: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """The U (midship) and V (tip) section curves, each (n, 2) of (Y, Z) from keel (0, 0) to deck edge (1, 1).

        Sampled uniformly in arc length (of the U curve in metres), so the two share the parameter t.
        """
        b0, h0 = self.beam_max_m / 2, self.depth_m
        u = _section_in_metres(b0, h0, self.deadrise_rad, self.chine_radius_m, self.flare_rad, n)
        v = _section_in_metres(b0, h0, self.end_deadrise_rad, self.end_chine_radius_m, self.end_flare_rad, n)
        scale = np.array([1.0 / b0, 1.0 / h0])
        return u * scale, v * scale

    def section(self, x: float, n: int = 64) -> np.ndarray:
        """Port half section at station x (the hull is symmetric): (n, 2) of (y >= 0, z) in metres, keel first."""
        u, v = self.normalised_sections(n)
        return self._scale_section(float(x), u, v)

    def _scale_section(self, x: float, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        w = float(self.v_weight(x))
        yz = (1.0 - w) * u + w * v
        zk, zd = float(self.keel_height_m(x)), float(self.deck_height_m(x))
        return np.column_stack([float(self.half_beam_m(x)) * yz[:, 0], zk + (zd - zk) * yz[:, 1]])


def _section_in_metres(b: float, h: float, deadrise: float, radius: float, flare: float, n: int) -> np.ndarray:
    """Half section (n, 2) (y, z) from the keel to the deck edge: bottom line, chine arc, flared side.

    Bottom: from (0, 0) at the deadrise angle d to the tangent point P0 = (y_b, y_b tan d);
    chine: a circular arc of radius r turning from direction d to the side direction (pi/2 - a);
    side: a straight line at the flare angle a from the vertical up to (b, h). y_b follows from b.
    """
    d, r, a = deadrise, radius, flare
    ta = math.tan(a)
    # b = y_b (1 - tan d tan a) + r (cos a - sin d) + (h - r (cos d - sin a)) tan a, solved for y_b.
    yb = (b - r * (math.cos(a) - math.sin(d)) - (h - r * (math.cos(d) - math.sin(a))) * ta) / (1 - math.tan(d) * ta)
    p0 = np.array([yb, yb * math.tan(d)])
    c = p0 + r * np.array([-math.sin(d), math.cos(d)])
    p1 = c + r * np.array([math.cos(a), -math.sin(a)])
    if yb <= 0 or p1[1] >= h:
        raise ValueError(f"hull section not constructible: half-beam {b} m, depth {h} m, deadrise {d} rad, "
                         f"chine radius {r} m, flare {a} rad give a flat bottom of half-width {yb:.4f} m "
                         f"(must be > 0) or a chine above the deck")
    len_bottom = yb / math.cos(d)
    len_arc = r * (math.pi / 2 - a - d)
    len_side = (h - p1[1]) / math.cos(a)
    total = len_bottom + len_arc + len_side
    s = np.linspace(0.0, total, n)
    out = np.empty((n, 2))
    for i, si in enumerate(s):
        if si <= len_bottom:
            out[i] = si * np.array([math.cos(d), math.sin(d)])
        elif si <= len_bottom + len_arc:
            th = d + (si - len_bottom) / r
            out[i] = c + r * np.array([math.sin(th), -math.cos(th)])
        else:
            out[i] = p1 + (si - len_bottom - len_arc) * np.array([math.sin(a), math.cos(a)])
    out[-1] = (b, h)
    return out


def chine_point_m(shape: HullShape) -> tuple[float, float]:
    """(y, z) of the midship chine tangent point (flat bottom meets the chine arc), hull frame, y >= 0."""
    d, r, a = shape.deadrise_rad, shape.chine_radius_m, shape.flare_rad
    b, h = shape.beam_max_m / 2, shape.depth_m
    ta = math.tan(a)
    yb = (b - r * (math.cos(a) - math.sin(d)) - (h - r * (math.cos(d) - math.sin(a))) * ta) / (1 - math.tan(d) * ta)
    return yb, yb * math.tan(d)


def station_grid(shape: HullShape, n: int) -> np.ndarray:
    """n stations from the stern tip to the bow tip, cosine-clustered towards the tips, plus the max-beam station."""
    s = 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, n)))
    return np.unique(np.append(shape.x_stern_m + s * shape.length_overall_m, shape.x_max_beam_m))


def closed_hull_mesh(shape: HullShape, n_stations: int = 61, n_girth: int = 24,
                     n_deck: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Closed watertight hull (bottom, sides and deck) in the hull frame.

    Returns (vertices (nv, 3), faces (nf, 4) int): quads; a triangle repeats its last vertex.
    Normals point out of the hull. The tips collapse onto the stem line (zero beam).
    """
    u, v = shape.normalised_sections(n_girth)
    xs = station_grid(shape, n_stations)
    n_stations = len(xs)
    rings = []
    for x in xs:
        sec = shape._scale_section(float(x), u, v)
        b, zd = float(shape.half_beam_m(x)), float(shape.deck_height_m(x))
        # ring: port deck edge -> keel -> starboard deck edge (y port positive), then across the deck
        port = sec[::-1]
        stbd = sec[1:] * np.array([-1.0, 1.0])
        deck_y = np.linspace(-b, b, n_deck + 1)[1:-1]
        deck = np.column_stack([deck_y, np.full_like(deck_y, zd)])
        ring = np.vstack([port, stbd, deck])
        rings.append(np.column_stack([np.full(len(ring), x), ring]))
    m = len(rings[0])
    verts = np.vstack(rings)
    faces = []
    for i in range(n_stations - 1):
        for j in range(m):
            a0, a1 = i * m + j, i * m + (j + 1) % m
            b0, b1 = (i + 1) * m + j, (i + 1) * m + (j + 1) % m
            faces.append([a0, b0, b1, a1])
    return _clean(verts, np.array(faces))


def wetted_hull_mesh(shape: HullShape, draft_m: float, n_stations: int = 81, n_girth: int = 8,
                     half: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Wetted surface below the design waterline z = draft (hull frame), open at the waterline (no lid).

    ``half=True`` returns the port half only (y >= 0), for a mesh with xOz reflection symmetry.
    Stations span the waterline length (where the keel is below the waterline); the girth of each
    station, from the keel to the waterline, is split into ``n_girth`` panels of equal arc length.
    Returns (vertices, faces (nf, 4)) with outward normals; a triangle repeats its last vertex.
    """
    x_aft, x_fwd = waterline_ends_m(shape, draft_m)
    # half uniform, half cosine spacing: finer at the waterline ends without coarsening midship much
    t = np.linspace(0.0, 1.0, n_stations)
    s = 0.5 * t + 0.25 * (1.0 - np.cos(math.pi * t))
    xs = x_aft + s * (x_fwd - x_aft)
    u, v = shape.normalised_sections(256)
    rings = []
    for k, x in enumerate(xs):
        sec = shape._scale_section(float(x), u, v)
        if k in (0, n_stations - 1):
            pts = np.tile([0.0, draft_m], (n_girth + 1, 1))  # the waterline end: a point
        else:
            pts = _resample_below(sec, draft_m, n_girth + 1)
        port = pts  # y >= 0 is port in the hull frame
        if half:
            ring = port
        else:
            ring = np.vstack([port[::-1] * np.array([-1.0, 1.0]), port[1:]])  # stbd waterline -> keel -> port
        rings.append(np.column_stack([np.full(len(ring), x), ring]))
    m = len(rings[0])
    verts = np.vstack(rings)
    faces = []
    for i in range(n_stations - 1):
        for j in range(m - 1):
            a0, a1 = i * m + j, i * m + j + 1
            b0, b1 = (i + 1) * m + j, (i + 1) * m + j + 1
            faces.append([a0, a1, b1, b0] if not half else [a0, a1, b1, b0])
    verts, faces = _clean(verts, np.array(faces))
    # Orientation: make the normals point outward (away from the centre-line / downward on the bottom).
    nrm = face_normals(verts, faces)
    ctr = face_centres(verts, faces)
    outward = np.column_stack([np.zeros(len(ctr)), ctr[:, 1], ctr[:, 2] - (draft_m + 1.0)])
    if np.sum(np.einsum("ij,ij->i", nrm, outward)) < 0:
        faces = np.column_stack([faces[:, 0], faces[:, 3], faces[:, 2], faces[:, 1]])
        faces = np.array([_fix_triangle(f) for f in faces])
    return verts, faces


def _resample_below(sec: np.ndarray, z_wl: float, n: int) -> np.ndarray:
    """Points of the section polyline from the keel up to its crossing of z = z_wl, equal arc length."""
    z = sec[:, 1]
    if z[0] >= z_wl:
        return np.tile([0.0, z_wl], (n, 1))
    k = int(np.argmax(z >= z_wl)) if np.any(z >= z_wl) else len(z) - 1
    p_prev, p_next = sec[k - 1], sec[k]
    f = (z_wl - p_prev[1]) / (p_next[1] - p_prev[1])
    wl = p_prev + f * (p_next - p_prev)
    poly = np.vstack([sec[:k], wl])
    seg = np.hypot(np.diff(poly[:, 0]), np.diff(poly[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(t, s, poly[:, 0]), np.interp(t, s, poly[:, 1])])


def waterline_ends_m(shape: HullShape, draft_m: float) -> tuple[float, float]:
    """x of the aft and forward waterline ends: where the keel rises to the waterline z = draft."""
    if not 0 < draft_m < min(shape.bow_height_m, shape.stern_height_m, shape.depth_m):
        raise ValueError(f"draft_m = {draft_m!r} must be in (0, deck height)")
    xs = np.linspace(shape.x_stern_m, shape.x_bow_m, 20001)
    wet = shape.keel_height_m(xs) < draft_m
    wet &= shape.half_beam_m(xs) > 0
    idx = np.nonzero(wet)[0]
    return float(xs[idx[0]]), float(xs[idx[-1]])


def _fix_triangle(f: np.ndarray) -> np.ndarray:
    """After reversing a quad (a, b, c, c) -> (a, c, c, b): move the repeat to the end."""
    u = []
    for v in f:
        if v not in u:
            u.append(v)
    return np.array(u + [u[-1]] * (4 - len(u)))


def _clean(verts: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge coincident vertices (1e-9 m), drop faces with fewer than 3 distinct vertices."""
    key = np.round(verts / 1e-9).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    new_verts = verts[first]
    out = []
    for f in faces:
        g = inv[f]
        u = []
        for v in g:
            if v not in u:
                u.append(int(v))
        if len(u) >= 3:
            out.append(u + [u[-1]] * (4 - len(u)))
    return new_verts, np.array(out, dtype=np.int64)


def face_normals(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals of quads/triangles (cross product of the diagonals)."""
    p = verts[faces]
    n = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    tri = faces[:, 2] == faces[:, 3]
    n[tri] = np.cross(p[tri, 1] - p[tri, 0], p[tri, 2] - p[tri, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def face_centres(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return verts[faces].mean(axis=1)
