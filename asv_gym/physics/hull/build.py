"""Build the hydrodynamic database of the hull with capytaine (linear potential-flow BEM, deep water).

Steps (``build_database``):

1. hydrostatics of the hull at the configured mass and KG by strip integration (``hydrostatics.py``);
2. the wetted surface below the design waterline, open at the waterline (no lid in the hull mesh: a
   closing panel at z = 0 ruins the heave Froude-Krylov force, docs/sources.md s3b), as a capytaine
   ``ReflectionSymmetricMesh`` about xOz (port/starboard symmetry: capytaine solves two half-size
   systems instead of one full one); an *internal lid*, passed as ``lid_mesh``, removes the irregular
   frequencies (the first is estimated near 15 rad/s for this shallow hull: without a lid B33 drops 10 %
   at 14.5 rad/s); the hull's own integrals (forces, FK) use the hull panels only. Two lids (``LIDS``):
   "half-draft" (the default, the v1 / v2 database kayak_hydro.npz) at half the draft below the waterline,
   and "surface" (the excitation of the v3 database kayak_hydro_v3.npz, whose radiation is the half-draft
   build's: ``database.combine_databases``) on the free surface z = 0 with twice the lid
   resolution. Measured on the fine mesh against the lid-free solution (docs/lid.md): the half-draft lid
   adds a heading-independent error of 40-80 N/m to the diffraction heave force at 7-9 rad/s, < 1.4 % of
   beam-sea |X3| but 10-24 % of head- and following-sea |X3| (and |X5|), which are 20-50x smaller there;
   the surface lid keeps |X3|, |X5| within 3 % at 2-10 rad/s at every heading (A within 1.3 %, B within
   3.6 %). ``python -m asv_gym.physics.hull lid-check`` prints that comparison. The omega = inf problems
   use the hull without a lid (no irregular frequencies there; the lid moved A(inf) by 4-9 %);
3. radiation problems for the six rigid-body DOFs about the CG (finite frequencies and omega = inf)
   and diffraction problems for every heading; total excitation = diffraction + Froude-Krylov
   (``capytaine.bem.airy_waves.froude_krylov_force``: a ``DiffractionResult``'s forces are the
   diffraction part only);
4. conversion to the simulator's conventions (``database.py``): S = diag(1, -1, -1, 1, -1, -1),
   A = S A_cap S, B = S B_cap S, X(beta) = S conj(X_cap(-beta)).

capytaine is an optional dependency (extra ``hydro``); importing this module does not need it.
"""

from __future__ import annotations

import datetime
import logging
import math
import sys
import time

import numpy as np

from ..params import GRAVITY_M_S2, RHO_WATER_KG_M3
from .database import S_CAPYTAINE_TO_BODY, HydroDatabase
from .geometry import HullShape, wetted_hull_mesh
from .hydrostatics import (
    DEFAULT_KG_M,
    DEFAULT_MASS_KG,
    compute_hydrostatics,
    gz_curve,
    hull_sections,
    immersion_curve,
)

LOG = logging.getLogger(__name__)

DOF_NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")  # capytaine's rigid_body_dofs names


def default_omega_grid() -> np.ndarray:
    """0.2-15 rad/s, 46 points: 0.1 rad/s steps to 1, 0.25 rad/s steps over 1-8 (the seas' peaks), then coarser."""
    return np.concatenate([np.arange(0.2, 0.95, 0.1), np.arange(1.0, 8.01, 0.25),
                           [8.5, 9.0, 9.5, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0]]).round(6)


def default_heading_grid(step_deg: float = 15.0) -> np.ndarray:
    n = int(round(360.0 / step_deg))
    return 2 * math.pi * np.arange(n) / n


# Mesh resolutions. "fine": panels of about 4.5 x 4 cm (capytaine's minimal computable wavelength
# ~0.24 m, below the 0.27 m wavelength at 15 rad/s). "coarse": for quick checks and CI (~0.9 m minimal wavelength).
# The internal lid's panels are no larger than the hull's (a 35 x 3 lid moved A33 / B33 at 11-15 rad/s by up
# to 2.5 % / 6 % against a 71 x 6 one, and trips capytaine's resolution check above 10 rad/s).
RESOLUTIONS = {"fine": {"n_stations": 101, "n_girth": 8, "n_lid_stations": 81, "n_lid": 7},
               "coarse": {"n_stations": 31, "n_girth": 3, "n_lid_stations": 11, "n_lid": 1}}


def _capytaine():
    try:
        import capytaine as cpt
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError("building a hydrodynamic database needs capytaine: pip install 'asv-gym[hydro]' "
                          "(or pip install capytaine)") from exc
    return cpt


def _lid_half(shape: HullShape, z_lid_hull_m: float, n_stations: int, n_lid: int) -> tuple[np.ndarray, np.ndarray]:
    """Port half (y >= 0) of a flat internal lid at hull-frame height z_lid inside the hull (quads)."""
    from .geometry import _clean, _resample_below, waterline_ends_m

    x_aft, x_fwd = waterline_ends_m(shape, z_lid_hull_m)
    xs = np.linspace(x_aft, x_fwd, n_stations)
    u, v = shape.normalised_sections(256)
    verts, faces = [], []
    for i, x in enumerate(xs):
        if i in (0, n_stations - 1):
            half_width = 0.0
        else:
            half_width = float(_resample_below(shape._scale_section(float(x), u, v), z_lid_hull_m, 2)[-1, 0])
        for j in range(n_lid + 1):
            verts.append([x, half_width * j / n_lid, z_lid_hull_m])
    m = n_lid + 1
    for i in range(n_stations - 1):
        for j in range(n_lid):  # normal pointing down (into the water below the lid), as capytaine wants
            faces.append([i * m + j, i * m + j + 1, (i + 1) * m + j + 1, (i + 1) * m + j])
    return _clean(np.array(verts), np.array(faces))


# The internal lids (finite omega only; see the module docstring and docs/lid.md). depth_fraction: the lid's
# depth below the waterline as a fraction of the draft; refine: the lid's panels per hull-resolution lid panel
# along each direction (n_lid_stations - 1 and n_lid are multiplied by it).
# "half-draft": the lid of the v1 / v2 database (kayak_hydro.npz), the default, kept so that database stays
#     reproducible: 2.1 cm above the flat bottom and 2.3 cm below the surface, about half its panel size, it
#     puts the head- and following-sea |X3| / |X5| 10-24 % off the lid-free solution at 8-10 rad/s.
# "surface": on the free surface z = 0 (capytaine's recommended placement), twice as fine: the v3 database's
#     excitation (kayak_hydro_v3.npz). |X3| / |X5| within 3 % of the lid-free solution at 2-10 rad/s at every
#     heading; its B is high by a growing amount (B33 +1.8 % at 8 rad/s, +3.5 % at 10, +6 % against the
#     half-draft lid at 12), so v3 keeps the half-draft radiation, see docs/lid.md.
LIDS = {"half-draft": {"depth_fraction": 0.5, "refine": 1},
        "surface": {"depth_fraction": 0.0, "refine": 2}}
DEFAULT_LID = "half-draft"
LID_DEPTH_FRACTION = LIDS[DEFAULT_LID]["depth_fraction"]  # the default lid's (v1 / v2 database)


def lid_grid(resolution: str, lid: str) -> tuple[float, int, int]:
    """(depth fraction, n_lid_stations, n_lid) of the named lid at a mesh resolution."""
    if lid not in LIDS:
        raise ValueError(f"lid = {lid!r} must be one of {sorted(LIDS)}")
    res, spec = RESOLUTIONS[resolution], LIDS[lid]
    r = spec["refine"]
    return spec["depth_fraction"], (res["n_lid_stations"] - 1) * r + 1, res["n_lid"] * r


def make_body(shape: HullShape, draft_m: float, x_cg_hull_m: float, kg_m: float, resolution: str = "fine",
              lid: bool | str = True):
    """capytaine FloatingBody of the wetted hull, capytaine frame (origin on the waterline below the CG).

    ``lid``: True for the default lid (``DEFAULT_LID``), a name from ``LIDS``, or False for none.
    """
    cpt = _capytaine()
    res = RESOLUTIONS[resolution]
    shift = np.array([-x_cg_hull_m, 0.0, -draft_m])
    v, f = wetted_hull_mesh(shape, draft_m, res["n_stations"], res["n_girth"], half=True)
    half = cpt.Mesh(v + shift, [list(map(int, x)) for x in f], name="kayak_half", auto_check=False)
    mesh = cpt.ReflectionSymmetricMesh(half=half, plane="xOz", name="kayak_wetted")
    lid_mesh = None
    if lid is not False and lid is not None:
        depth, n_lid_stations, n_lid = lid_grid(resolution, DEFAULT_LID if lid is True else lid)
        lv, lf = _lid_half(shape, (1.0 - depth) * draft_m, n_lid_stations, n_lid)
        lid_half = cpt.Mesh(lv + shift, [list(map(int, x)) for x in lf], name="lid_half", auto_check=False)
        lid_mesh = cpt.ReflectionSymmetricMesh(half=lid_half, plane="xOz", name="kayak_lid")
    rc = np.array([0.0, 0.0, kg_m - draft_m])
    return cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh, dofs=cpt.rigid_body_dofs(rotation_center=rc),
                            center_of_mass=rc, name="kayak")


def to_body_matrix(m_cap: np.ndarray) -> np.ndarray:
    """(…, 6, 6) matrix from capytaine's frame to ours: S M S."""
    s = S_CAPYTAINE_TO_BODY
    return m_cap * s[:, None] * s[None, :]


def to_body_excitation(x_cap: np.ndarray, heading_rad: np.ndarray, cap_heading_rad: np.ndarray) -> np.ndarray:
    """(nw, nb_cap, 6) capytaine excitation -> (nw, nb, 6) ours: X(beta) = S conj(X_cap(-beta))."""
    idx = []
    for b in heading_rad:
        target = (-b) % (2 * math.pi)
        d = np.abs(np.angle(np.exp(1j * (cap_heading_rad - target))))
        k = int(np.argmin(d))
        if d[k] > 1e-9:
            raise ValueError(f"heading {float(b)!r} rad: capytaine direction {float(target)!r} rad was not computed")
        idx.append(k)
    return np.conj(x_cap[:, idx, :]) * S_CAPYTAINE_TO_BODY


def solve(body, omega_rad_s: np.ndarray, cap_heading_rad: np.ndarray, rho: float, g: float, n_jobs: int = 1,
          progress: bool = False, body_inf=None) -> dict[str, np.ndarray]:
    """Radiation (6 DOF, every omega and omega = inf) and diffraction (every heading) in capytaine's frame.

    ``body_inf`` (default ``body``) is used for the omega = inf radiation problems: pass the lid-free body.
    """
    cpt = _capytaine()
    from capytaine.bem.airy_waves import froude_krylov_force

    nw, nb = len(omega_rad_s), len(cap_heading_rad)
    body_inf = body if body_inf is None else body_inf
    problems = []
    for w in [*omega_rad_s, np.inf]:
        b_w = body if np.isfinite(w) else body_inf
        problems += [cpt.RadiationProblem(body=b_w, radiating_dof=d, omega=float(w), rho=rho, g=g) for d in DOF_NAMES]
        if np.isfinite(w):
            problems += [cpt.DiffractionProblem(body=body, wave_direction=float(b), omega=float(w), rho=rho, g=g)
                         for b in cap_heading_rad]
    solver = cpt.BEMSolver()
    results = solver.solve_all(problems, n_jobs=n_jobs, progress_bar=progress)
    a = np.zeros((nw, 6, 6))
    b = np.zeros((nw, 6, 6))
    a_inf = np.zeros((6, 6))
    diff = np.zeros((nw, nb, 6), dtype=complex)
    fk = np.zeros((nw, nb, 6), dtype=complex)
    wi = {float(w): i for i, w in enumerate(omega_rad_s)}
    bi = {float(x): i for i, x in enumerate(cap_heading_rad)}
    for r in results:
        pb = r.problem
        if isinstance(pb, cpt.RadiationProblem):
            j = DOF_NAMES.index(pb.radiating_dof)
            for i, dof in enumerate(DOF_NAMES):
                if math.isinf(float(pb.omega)):
                    a_inf[i, j] = r.added_mass[dof]
                else:
                    a[wi[float(pb.omega)], i, j] = r.added_mass[dof]
                    b[wi[float(pb.omega)], i, j] = r.radiation_damping[dof]
        else:
            k, m = wi[float(pb.omega)], bi[float(pb.wave_direction)]
            f = froude_krylov_force(pb)
            for i, dof in enumerate(DOF_NAMES):
                diff[k, m, i] = r.forces[dof]
                fk[k, m, i] = f[dof]
    return {"added_mass": a, "radiation_damping": b, "added_mass_inf": a_inf, "diffraction": diff,
            "froude_krylov": fk, "n_problems": len(problems)}


def build_database(shape: HullShape | None = None, mass_kg: float = DEFAULT_MASS_KG, kg_m: float = DEFAULT_KG_M,
                   omega_rad_s: np.ndarray | None = None, heading_rad: np.ndarray | None = None,
                   resolution: str = "fine", rho: float = RHO_WATER_KG_M3, g: float = GRAVITY_M_S2,
                   n_jobs: int = 1, progress: bool = False, command: str = "", lid: str = DEFAULT_LID) -> HydroDatabase:
    """Hydrostatics + BEM database of ``shape`` at ``mass_kg`` / ``kg_m`` (see the module docstring).

    ``heading_rad`` must be uniform over [0, 2 pi) from 0 with <= 15 deg spacing for a valid database;
    ``solve`` can be called directly for other sets (the tests' coarse rebuild does). ``lid`` names the
    internal lid of the finite-frequency problems (``LIDS``; the default reproduces kayak_hydro.npz).
    """
    cpt = _capytaine()
    shape = HullShape() if shape is None else shape
    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution = {resolution!r} must be one of {sorted(RESOLUTIONS)}")
    omega = default_omega_grid() if omega_rad_s is None else np.asarray(omega_rad_s, dtype=float)
    heading = default_heading_grid() if heading_rad is None else np.asarray(heading_rad, dtype=float)
    if omega.ndim != 1 or omega.size < 2 or np.any(np.diff(omega) <= 0) or omega[0] <= 0:
        raise ValueError(f"omega_rad_s must be a strictly increasing positive 1-D grid, got {omega!r}")
    depth, n_lid_stations, n_lid = lid_grid(resolution, lid)  # validates the lid's name
    if n_jobs not in (1, 2):
        raise ValueError(f"n_jobs = {n_jobs!r} must be 1 or 2 (the machine is shared)")
    t0 = time.perf_counter()
    sections = hull_sections(shape, 401, 64)
    hs = compute_hydrostatics(sections, mass_kg, kg_m, rho, g)
    heel, gz = gz_curve(sections, hs)
    sink, vol = immersion_curve(sections, hs)
    body = make_body(shape, hs.draft_m, hs.x_cg_hull_m, kg_m, resolution, lid=lid)
    body_inf = make_body(shape, hs.draft_m, hs.x_cg_hull_m, kg_m, resolution, lid=False)
    cap_heading = np.sort((-heading) % (2 * math.pi))
    cap_heading[np.isclose(cap_heading, 2 * math.pi)] = 0.0
    cap_heading = np.unique(np.round(cap_heading, 12))
    out = solve(body, omega, cap_heading, rho, g, n_jobs=n_jobs, progress=progress, body_inf=body_inf)
    exc_cap = out["diffraction"] + out["froude_krylov"]
    elapsed = time.perf_counter() - t0
    meta = {
        "description": "Ocean Kayak Prowler 13 class hull, parametric mesh (asv_gym.physics.hull.geometry)",
        "capytaine_version": cpt.__version__,
        "numpy_version": np.__version__,
        "hull_shape": shape.to_dict(),
        "mass_kg": mass_kg, "kg_m": kg_m, "rho_kg_m3": rho, "g_m_s2": g,
        "resolution": resolution, **{f"mesh_{k}": v for k, v in RESOLUTIONS[resolution].items()},
        "mesh_n_lid_stations": n_lid_stations, "mesh_n_lid": n_lid,
        "panel_count": int(body.mesh.nb_faces), "lid_panel_count": int(body.lid_mesh.nb_faces) if body.lid_mesh else 0,
        "minimal_computable_wavelength_m": float(body.minimal_computable_wavelength),
        "first_irregular_frequency_estimate_rad_s": float(body.first_irregular_frequency_estimate(g=g)),
        "n_problems": out["n_problems"], "omega_rad_s": omega.tolist(), "heading_deg": np.degrees(heading).tolist(),
        "x_cg_hull_frame_m": hs.x_cg_hull_m, "waterline_length_m": hs.waterline_length_m,
        "bm_t_m": hs.bm_t_m, "bm_l_m": hs.bm_l_m, "kb_m": hs.kb_m,
        "water_depth": "infinite", "conventions": "asv_gym.physics.hull.database module docstring",
        "gz_model": "constant displacement (free to heave), trim fixed at zero",
        "lid": (f"internal lid {'on the free surface z = 0' if depth == 0 else f'at z = -{depth} draft'} "
                "for finite omega; none for omega = inf"),
        "lid_name": lid, "lid_depth_fraction": depth,
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "build_seconds": round(elapsed, 1),
        "build_command": command or "asv_gym.physics.hull.build.build_database()",
    }
    return HydroDatabase(
        omega_rad_s=omega, heading_rad=heading,
        added_mass=to_body_matrix(out["added_mass"]), added_mass_inf=to_body_matrix(out["added_mass_inf"]),
        radiation_damping=to_body_matrix(out["radiation_damping"]),
        excitation=to_body_excitation(exc_cap, heading, cap_heading),
        froude_krylov=to_body_excitation(out["froude_krylov"], heading, cap_heading),
        restoring=hs.restoring, displacement_m3=float(hs.displacement_m3), draft_m=float(hs.draft_m),
        waterplane_area_m2=float(hs.waterplane_area_m2), centre_of_buoyancy_m=hs.centre_of_buoyancy_m,
        gm_transverse_m=float(hs.gm_t_m), gm_longitudinal_m=float(hs.gm_l_m), gz_heel_rad=heel, gz_m=gz,
        sinkage_m=sink, immersed_volume_m3=vol, meta=meta)


LID_CHECK_OMEGAS = (2.0, 4.0, 6.0, 7.0, 8.0, 9.0, 10.0)
# ours: head, bow quartering, beam, stern quartering and following seas
LID_CHECK_HEADINGS_DEG = (180.0, 135.0, 90.0, 45.0, 0.0)
LID_CHECK_RADIATION = ((2, 2), (4, 4), (1, 1), (3, 3))  # A / B of heave, pitch, sway, roll


def lid_check(resolution: str = "fine", lid: str = "surface", omega_rad_s=LID_CHECK_OMEGAS,
              heading_deg=LID_CHECK_HEADINGS_DEG, shape: HullShape | None = None, mass_kg: float = DEFAULT_MASS_KG,
              kg_m: float = DEFAULT_KG_M, rho: float = RHO_WATER_KG_M3, g: float = GRAVITY_M_S2) -> dict:
    """Solve the same hull mesh with the named lid and without a lid; our frame and conventions.

    Returns omega, heading (rad), and for "lid" and "free" (lid-free) the added mass, damping (nw, 6, 6) and
    excitation (nw, nb, 6). The ratios lid / lid-free measure the lid's error away from irregular frequencies.
    """
    shape = HullShape() if shape is None else shape
    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution = {resolution!r} must be one of {sorted(RESOLUTIONS)}")
    lid_grid(resolution, lid)
    omega = np.asarray(omega_rad_s, dtype=float)
    heading = np.radians(np.asarray(heading_deg, dtype=float))
    if omega.ndim != 1 or omega.size < 1 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError(f"omega_rad_s must be finite positive frequencies, got {omega!r}")
    hs = compute_hydrostatics(hull_sections(shape, 401, 64), mass_kg, kg_m, rho, g)
    cap = np.unique(np.round((-heading) % (2 * math.pi), 12))
    cap[np.isclose(cap, 2 * math.pi)] = 0.0
    cap = np.unique(cap)
    out = {"omega": omega, "heading": heading, "resolution": resolution, "lid_name": lid}
    for key, body_lid in (("lid", lid), ("free", False)):
        body = make_body(shape, hs.draft_m, hs.x_cg_hull_m, kg_m, resolution, lid=body_lid)
        r = solve(body, omega, cap, rho, g)
        out[key] = {"added_mass": to_body_matrix(r["added_mass"]),
                    "radiation_damping": to_body_matrix(r["radiation_damping"]),
                    "excitation": to_body_excitation(r["diffraction"] + r["froude_krylov"], heading, cap)}
    return out


def lid_check_table(check: dict) -> str:
    """Markdown tables of the lid / lid-free ratios of ``lid_check``'s result."""
    lid, free = check["lid"], check["free"]
    heads = [f"{math.degrees(float(b)):g}" for b in check["heading"]]
    lines = [f"lid {check['lid_name']!r} / lid-free, {check['resolution']} mesh; headings in degrees "
             "(180 head seas, 90 beam seas, 0 following seas)", "",
             "| omega [rad/s] | " + " | ".join(f"\\|X3\\| {h}" for h in heads) + " | "
             + " | ".join(f"\\|X5\\| {h}" for h in heads) + " |",
             "|---:|" + "---:|" * (2 * len(heads))]
    for k, w in enumerate(check["omega"]):
        cells = [np.abs(lid["excitation"][k, m, i]) / np.abs(free["excitation"][k, m, i])
                 for i in (2, 4) for m in range(len(heads))]
        lines.append(f"| {w:g} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    names = [f"{c}{i + 1}{j + 1}" for i, j in LID_CHECK_RADIATION for c in "AB"]
    lines += ["", "| omega [rad/s] | " + " | ".join(names) + " |", "|---:|" + "---:|" * len(names)]
    for k, w in enumerate(check["omega"]):
        cells = [lid[key][k, i, j] / free[key][k, i, j] for i, j in LID_CHECK_RADIATION
                 for key in ("added_mass", "radiation_damping")]
        lines.append(f"| {w:g} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    x = np.abs(lid["excitation"][..., [2, 4]]) / np.abs(free["excitation"][..., [2, 4]])
    lines += ["", f"max |ratio - 1| of |X3|, |X5| over these frequencies and headings: {np.max(np.abs(x - 1)):.3f}"]
    return "\n".join(lines)


def command_line() -> str:
    return "python -m asv_gym.physics.hull " + " ".join(sys.argv[1:])
