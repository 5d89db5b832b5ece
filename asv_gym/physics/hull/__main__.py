"""Command line: ``python -m asv_gym.physics.hull build --out FILE [--coarse] [--mass-kg M] [--kg-m KG] [--lid NAME]``.

Runs capytaine over the frequency and heading grids and writes the database atomically. Bad
arguments exit with status 2 and write nothing. ``--lid`` names the internal lid (build.LIDS): the default
"half-draft" reproduces kayak_hydro.npz (v1 / v2), "surface" the build whose excitation kayak_hydro_v3.npz
takes (``combine --radiation kayak_hydro.npz --excitation S.npz --out kayak_hydro_v3.npz``: v3's database,
docs/lid.md).

``python -m asv_gym.physics.hull lid-check [--resolution fine|coarse] [--lid NAME] [--omegas W ...]
[--headings DEG ...]`` solves the hull with that lid and without one and prints markdown tables of the
ratios lid / lid-free (|X3|, |X5| per heading; A and B of heave, pitch, sway, roll).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np


def _positive(name: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not (math.isfinite(v) and v > 0):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number > 0, got {text!r}")
        return v
    return parse


def _lid_names() -> list[str]:
    from .build import LIDS
    return sorted(LIDS)


def _default_lid() -> str:
    from .build import DEFAULT_LID
    return DEFAULT_LID


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m asv_gym.physics.hull",
                                description="Hull geometry, hydrostatics and the capytaine hydrodynamic database.")
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="run capytaine and write a database .npz")
    b.add_argument("--out", required=True, type=Path, help="output .npz file (written atomically)")
    b.add_argument("--coarse", action="store_true", help="coarse mesh (quick check; not for production)")
    b.add_argument("--mass-kg", type=_positive("--mass-kg"), default=None, help="displacement mass [kg] (default 52)")
    b.add_argument("--kg-m", type=_positive("--kg-m"), default=None, help="CG height above the keel [m] (default 0.21)")
    b.add_argument("--heading-step-deg", type=_positive("--heading-step-deg"), default=15.0,
                   help="heading spacing, must divide 360 and be <= 15 (default 15)")
    b.add_argument("--n-jobs", type=int, choices=(1, 2), default=1, help="capytaine joblib workers (1 or 2)")
    b.add_argument("--progress", action="store_true", help="show capytaine's progress bar")
    b.add_argument("--lid", choices=_lid_names(), default=_default_lid(),
                   help="internal lid of the finite-frequency problems (default half-draft: the v1 / v2 database; "
                        "surface: the one whose excitation v3's database takes)")
    c = sub.add_parser("lid-check", help="compare the hull solved with a lid and without one (markdown tables)")
    c.add_argument("--resolution", choices=("fine", "coarse"), default="fine", help="mesh resolution (default fine)")
    c.add_argument("--lid", choices=_lid_names(), default="surface", help="the lid to check (default surface)")
    c.add_argument("--omegas", type=_positive("--omegas"), nargs="+", default=None,
                   help="frequencies [rad/s] (default 2 4 6 7 8 9 10)")
    c.add_argument("--headings", type=float, nargs="+", default=None,
                   help="wave headings [deg], 180 = head seas (default 180 135 90 45 0)")
    m = sub.add_parser("combine", help="one database from the radiation problems of one build and the diffraction "
                                       "problems of another (the same hull and grids)")
    m.add_argument("--radiation", required=True, type=Path, help="database whose A(w), A(inf), B(w) are taken")
    m.add_argument("--excitation", required=True, type=Path, help="database whose X(w, beta) is taken")
    m.add_argument("--out", required=True, type=Path, help="output .npz file (written atomically)")
    s = sub.add_parser("summary", help="print the hydrostatics and a few coefficients of a database")
    s.add_argument("file", nargs="?", type=Path, default=None, help="database file (default: the shipped one)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.cmd == "build":
        return _build(parser, args)
    if args.cmd == "lid-check":
        return _lid_check(parser, args)
    if args.cmd == "combine":
        return _combine(parser, args)
    try:
        return _summary(args)
    except ValueError as exc:  # a bad database file
        parser.error(str(exc))


def _build(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from .build import build_database, command_line, default_heading_grid
    from .database import save_database
    from .hydrostatics import DEFAULT_KG_M, DEFAULT_MASS_KG

    step = args.heading_step_deg
    n = round(360.0 / step)
    if step > 15.0 or not math.isclose(n * step, 360.0):
        parser.error(f"--heading-step-deg {step!r} must divide 360 and be <= 15")
    if args.out.suffix != ".npz":
        parser.error(f"--out {str(args.out)!r} must end in .npz")
    mass = DEFAULT_MASS_KG if args.mass_kg is None else args.mass_kg
    kg = DEFAULT_KG_M if args.kg_m is None else args.kg_m
    try:
        t0 = time.perf_counter()
        db = build_database(mass_kg=mass, kg_m=kg, heading_rad=default_heading_grid(step),
                            resolution="coarse" if args.coarse else "fine", n_jobs=args.n_jobs,
                            progress=args.progress, command=command_line(), lid=args.lid)
    except (ValueError, ImportError) as exc:  # e.g. a mass that sinks the hull, or capytaine missing
        parser.error(str(exc))
    save_database(db, args.out)
    m = db.meta
    print(f"wrote {args.out}: {m['panel_count']} panels (+{m['lid_panel_count']} lid), "
          f"{db.n_omega} frequencies x {db.n_heading} headings, {m['n_problems']} BEM problems, "
          f"{time.perf_counter() - t0:.1f} s")
    return 0


def _combine(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from .build import command_line
    from .database import combine_databases, load_database, save_database

    if args.out.suffix != ".npz":
        parser.error(f"--out {str(args.out)!r} must end in .npz")
    try:
        db = combine_databases(load_database(args.radiation), load_database(args.excitation), command_line())
    except ValueError as exc:  # a bad file, or two hulls
        parser.error(str(exc))
    save_database(db, args.out)
    print(f"wrote {args.out}: radiation of {args.radiation}, excitation of {args.excitation}")
    return 0


def _lid_check(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from .build import LID_CHECK_HEADINGS_DEG, LID_CHECK_OMEGAS, lid_check, lid_check_table

    headings = LID_CHECK_HEADINGS_DEG if args.headings is None else args.headings
    if not all(math.isfinite(h) for h in headings):
        parser.error(f"--headings must be finite numbers, got {headings!r}")
    try:
        t0 = time.perf_counter()
        check = lid_check(args.resolution, args.lid, LID_CHECK_OMEGAS if args.omegas is None else args.omegas,
                          headings)
    except (ValueError, ImportError) as exc:
        parser.error(str(exc))
    print(lid_check_table(check))
    print(f"({time.perf_counter() - t0:.1f} s)")
    return 0


def _summary(args: argparse.Namespace) -> int:
    from .database import default_database, load_database

    db = default_database() if args.file is None else load_database(args.file)
    m = {k: db.meta.get(k, "(not recorded)") for k in ("mass_kg", "kg_m", "panel_count", "capytaine_version",
                                                       "date_utc")}  # meta is provenance: any key may be absent
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print(f"mass {m['mass_kg']} kg, KG {m['kg_m']} m, draft {db.draft_m:.4f} m, V {db.displacement_m3:.5f} m^3, "
          f"A_wp {db.waterplane_area_m2:.4f} m^2, GM_T {db.gm_transverse_m:.4f} m, GM_L {db.gm_longitudinal_m:.3f} m")
    print(f"panels {m['panel_count']}, capytaine {m['capytaine_version']}, built {m['date_utc']}")
    for w in (1.0, 3.0, 6.0, 10.0):
        k = int(np.argmin(np.abs(db.omega_rad_s - w)))
        print(f"w = {db.omega_rad_s[k]:5.2f} rad/s  A diag {np.diag(db.added_mass[k])}  "
              f"B diag {np.diag(db.radiation_damping[k])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
