"""Command line of the physics validation.

    python -m asv_gym.physics.validate rao [--amplitude-m A] [--omegas W,W,...] [--headings-deg H,H,...]
                                           [--seconds S] [--no-roll-viscous] [--no-heave-pitch-viscous]
                                           [--[no-]surge-sway-viscous] [--[no-]yaw-viscous]
                                           [--json FILE] [--figure FILE.png]
    python -m asv_gym.physics.validate yaw-walk [--amplitudes-m A,A,...] [--omega W] [--seconds S] [--json FILE]
    python -m asv_gym.physics.validate variants [--dof D] [--amplitude-m A] [--omegas W,...] [--headings-deg H,...]
                                                [--seconds S] [--json FILE]

Markdown tables go to stdout. Bad arguments exit with status 2, naming the value and its range, and
write nothing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path

from .rao import (
    AMPLITUDE_RANGE_M,
    DEFAULT_HEADINGS_DEG,
    DEFAULT_OMEGAS_RAD_S,
    DOF_NAMES,
    OMEGA_RANGE_RAD_S,
    SECONDS_RANGE_S,
)

HEADING_RANGE_DEG = (0.0, 360.0)


def _number_in(name: str, lo: float, hi: float, hi_open: bool = False):
    """argparse type: a finite number in [lo, hi] (or [lo, hi))."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not (math.isfinite(v) and lo <= v and (v < hi if hi_open else v <= hi)):
            raise argparse.ArgumentTypeError(
                f"{name} = {text!r} out of range: must be in [{lo:g}, {hi:g}{')' if hi_open else ']'}")
        return v
    return parse


def _list_in(name: str, lo: float, hi: float, hi_open: bool = False):
    """argparse type: a comma-separated, non-empty list of distinct numbers in range."""
    one = _number_in(name, lo, hi, hi_open)

    def parse(text: str) -> tuple[float, ...]:
        parts = [p.strip() for p in text.split(",") if p.strip()]
        if not parts:
            raise argparse.ArgumentTypeError(f"{name} must be a comma-separated list of numbers, got {text!r}")
        values = tuple(one(p) for p in parts)
        if len(set(values)) != len(values):
            raise argparse.ArgumentTypeError(f"{name} = {text!r} repeats a value")
        return values
    return parse


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m asv_gym.physics.validate",
                                description="Validation of the time-domain hull model against its BEM database.")
    p.add_argument("--env-version", type=int, choices=(1, 2, 3), default=1,
                   help="the hull model of ASVTracking-v<N> (params.ENV_VERSION_PARAMS)")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("rao", help="regular-wave RAOs: time domain against the frequency-domain BEM RAO")
    r.add_argument("--amplitude-m", type=_number_in("--amplitude-m", *AMPLITUDE_RANGE_M), default=0.05,
                   help=f"wave amplitude [m], in [{AMPLITUDE_RANGE_M[0]:g}, {AMPLITUDE_RANGE_M[1]:g}] (default 0.05)")
    r.add_argument("--omegas", type=_list_in("--omegas", *OMEGA_RANGE_RAD_S), default=DEFAULT_OMEGAS_RAD_S,
                   help=f"wave frequencies [rad/s], comma-separated, in [{OMEGA_RANGE_RAD_S[0]:g}, "
                        f"{OMEGA_RANGE_RAD_S[1]:g}] (default {','.join(f'{w:g}' for w in DEFAULT_OMEGAS_RAD_S)})")
    r.add_argument("--headings-deg", type=_list_in("--headings-deg", *HEADING_RANGE_DEG, hi_open=True),
                   default=DEFAULT_HEADINGS_DEG,
                   help="relative wave headings [deg] (direction the waves travel toward, from the bow, positive "
                        "to starboard; 180 = head seas), in [0, 360) (default 0,45,90,135,180)")
    r.add_argument("--seconds", type=_number_in("--seconds", *SECONDS_RANGE_S), default=120.0,
                   help=f"simulated time per case [s], in [{SECONDS_RANGE_S[0]:g}, {SECONDS_RANGE_S[1]:g}] "
                        "(default 120; the fit uses whole periods of the second half)")
    r.add_argument("--no-roll-viscous", action="store_true",
                   help="leave the model's linear viscous roll damping K_p out of the reference")
    r.add_argument("--no-heave-pitch-viscous", action="store_true",
                   help="leave the model's linear viscous heave and pitch damping Z_w, M_q out of the reference "
                        "(with --no-roll-viscous: the BEM alone)")
    r.add_argument("--surge-sway-viscous", action=argparse.BooleanOptionalAction, default=None,
                   help="add the model's linear surge and sway damping X_u, Y_v to the reference, as the model has "
                        "them, with their orbital-velocity load: the water at the CG (v1, v2: a diagnostic, off by "
                        "default) or its waterline mean (v3: on by default)")
    r.add_argument("--yaw-viscous", action=argparse.BooleanOptionalAction, default=None,
                   help="add the model's linear yaw damping N_r to the reference (default: on for v3, off for v1, v2)")
    r.add_argument("--json", type=Path, default=None, help="write the results as JSON (atomically)")
    r.add_argument("--figure", type=Path, default=None, help="write an RAO figure (.png)")
    y = sub.add_parser("yaw-walk", help="beam-sea yaw against wave amplitude")
    y.add_argument("--amplitudes-m", type=_list_in("--amplitudes-m", *AMPLITUDE_RANGE_M), default=(0.01, 0.02, 0.05),
                   help=f"wave amplitudes [m], comma-separated, in [{AMPLITUDE_RANGE_M[0]:g}, "
                        f"{AMPLITUDE_RANGE_M[1]:g}] (default 0.01,0.02,0.05)")
    y.add_argument("--omega", type=_number_in("--omega", *OMEGA_RANGE_RAD_S), default=4.5,
                   help=f"wave frequency [rad/s], in [{OMEGA_RANGE_RAD_S[0]:g}, {OMEGA_RANGE_RAD_S[1]:g}] "
                        "(default 4.5)")
    y.add_argument("--seconds", type=_number_in("--seconds", *SECONDS_RANGE_S), default=60.0,
                   help=f"simulated time [s], in [{SECONDS_RANGE_S[0]:g}, {SECONDS_RANGE_S[1]:g}] (default 60)")
    y.add_argument("--json", type=Path, default=None, help="write the results as JSON (atomically)")
    v = sub.add_parser("variants", help="one DOF's RAO ratio with one term of the model, the reference or the fit "
                                        "changed at a time (variants.VARIANTS)")
    v.add_argument("--dof", choices=DOF_NAMES, default="sway", help="the DOF compared (default sway)")
    v.add_argument("--amplitude-m", type=_number_in("--amplitude-m", *AMPLITUDE_RANGE_M), default=0.01,
                   help="wave amplitude [m] (default 0.01)")
    v.add_argument("--omegas", type=_list_in("--omegas", *OMEGA_RANGE_RAD_S), default=(4.0, 4.5, 5.0, 6.0),
                   help="wave frequencies [rad/s] (default 4,4.5,5,6)")
    v.add_argument("--headings-deg", type=_list_in("--headings-deg", *HEADING_RANGE_DEG, hi_open=True),
                   default=(45.0, 135.0), help="relative wave headings [deg] (default 45,135)")
    v.add_argument("--seconds", type=_number_in("--seconds", *SECONDS_RANGE_S), default=120.0,
                   help="simulated time per case [s] (default 120)")
    v.add_argument("--json", type=Path, default=None, help="write the results as JSON (atomically)")
    return p


def write_json_atomic(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``."""
    folder = path.resolve().parent
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _check_output(parser: argparse.ArgumentParser, flag: str, path: Path | None, suffix: str) -> None:
    if path is None:
        return
    if path.suffix != suffix:
        parser.error(f"{flag} {str(path)!r} must end in {suffix}")
    if not path.resolve().parent.is_dir():
        parser.error(f"{flag} {str(path)!r}: folder {str(path.resolve().parent)!r} does not exist")


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    _check_output(parser, "--json", args.json, ".json")
    from ..params import params_for_env_version

    # mean drift off: first-order response only
    params = params_for_env_version(args.env_version, drift_reflection_coefficient=0.0)
    if args.cmd == "rao":
        _check_output(parser, "--figure", args.figure, ".png")
        from .rao import compare_rao, markdown_table, plot_rao, to_json_dict

        cmp = compare_rao(params, sorted(args.omegas), args.headings_deg, args.amplitude_m, args.seconds,
                          roll_viscous=not args.no_roll_viscous, heave_pitch_viscous=not args.no_heave_pitch_viscous,
                          surge_sway_viscous=args.surge_sway_viscous, yaw_viscous=args.yaw_viscous)
        print(markdown_table(cmp))
        if args.json is not None:
            write_json_atomic(args.json, to_json_dict(cmp))
        if args.figure is not None:
            plot_rao(cmp, params, str(args.figure))
        return 0
    if args.cmd == "variants":
        from .variants import markdown_table, to_json_dict, variant_table

        table = variant_table(args.env_version, args.dof, args.omegas, args.headings_deg, args.amplitude_m,
                              args.seconds)
        print(markdown_table(table))
        if args.json is not None:
            write_json_atomic(args.json, to_json_dict(table))
        return 0
    from .yaw_walk import markdown_table, to_json_dict, yaw_walk

    walk = yaw_walk(params, sorted(args.amplitudes_m), args.omega, args.seconds)
    print(markdown_table(walk))
    if args.json is not None:
        write_json_atomic(args.json, to_json_dict(walk))
    return 0


if __name__ == "__main__":
    sys.exit(main())
