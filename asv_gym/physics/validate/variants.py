"""One DOF's RAO ratio under variants of the model, the reference and the fit: a diagnosis of
where the time domain and the frequency-domain reference part (``rao.py``).

Each variant changes one thing and the regular-wave grid is run again (``rao.compare_rao``):

* a *model* variant sets ``KayakParams`` fields on top of the env version's (``overrides``); the
  reference follows the parameters it reads (K_p, Z_w, M_q from the same ``pack_params``), so a
  changed ratio is the term's effect on the time domain alone;
* a *reference* variant keeps the model and changes ``viscous_reference_terms``' switches;
* a *fit* variant changes the harmonic fit (the phase at the origin instead of the mean position).

Per variant: |RAO_td| / |RAO_ref| of the DOF and the largest |psi| in the fit window (the yawing
of the hull: a turned hull sees another heading) per (heading, w).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..params import KayakParams, params_for_env_version
from .rao import (
    DOF_NAMES,
    RaoComparison,
    ViscousTerms,
    compare_rao,
    linear_reference_rao,
    reference_has_manoeuvring_damping,
    rigid_body_mass_matrix,
)

DEFAULT_HEADINGS_DEG = (45.0, 135.0)
DEFAULT_OMEGAS_RAD_S = (4.0, 4.5, 5.0, 6.0)
DEFAULT_AMPLITUDE_M = 0.01


@dataclass(frozen=True)
class Variant:
    """One change against the baseline: ``overrides`` on ``KayakParams``, ``reference`` on the
    switches of ``rao.viscous_reference_terms`` (default: roll and heave_pitch on), ``fit`` on
    ``compare_rao``'s ``drift_phase``."""

    label: str
    kind: str  # "model", "reference", "fit" or "baseline"
    overrides: dict = field(default_factory=dict)
    reference: dict = field(default_factory=dict)
    fit: dict = field(default_factory=dict)


# 1000 s is KayakParams' bound (1000 x the default): the linear term at 1/1000 of its value
VARIANTS: tuple[Variant, ...] = (
    Variant("as the env version has it, against its default reference (v1, v2: BEM + K_p, Z_w, M_q; "
            "v3: + X_u, Y_v, N_r)", "baseline"),
    Variant("sway linear damping Y_v / 1000 (sway_time_constant_s = 1000)", "model",
            {"sway_time_constant_s": 1000.0}),
    Variant("no cross-flow drag (crossflow_drag_coefficient = 0)", "model", {"crossflow_drag_coefficient": 0.0}),
    Variant("neither Y_v nor cross-flow drag", "model",
            {"sway_time_constant_s": 1000.0, "crossflow_drag_coefficient": 0.0}),
    Variant("surge linear damping X_u / 50 (surge_time_constant_s = 1000)", "model",
            {"surge_time_constant_s": 1000.0}),
    Variant("no yaw quadratic damping (yaw_quadratic_factor = 0)", "model", {"yaw_quadratic_factor": 0.0}),
    Variant("yaw linear damping N_r / 1000 (yaw_time_constant_s = 1000)", "model", {"yaw_time_constant_s": 1000.0}),
    Variant("no roll viscous damping (roll_viscous_damping_ratio = 0; K_p 0 in the reference too)", "model",
            {"roll_viscous_damping_ratio": 0.0}),
    Variant("waves' phase at the hull, not its mean position (wave_phase_position = hull)", "model",
            {"wave_phase_position": "hull"}),
    Variant("C_RB on the full body rotation (coriolis_rotation = body)", "model", {"coriolis_rotation": "body"}),
    Variant("mean wave drift on (drift_reflection_coefficient = 0.1)", "model",
            {"drift_reflection_coefficient": 0.1}),
    Variant("fit against the elevation at the origin, not at the mean position", "fit", fit={"drift_phase": False}),
    Variant("reference + X_u, Y_v as damping only (no orbital-velocity load)", "reference",
            reference={"surge_sway": True, "orbital_load": False}),
    Variant("reference + X_u, Y_v on the relative velocity (damping and orbital load)", "reference",
            reference={"surge_sway": True}),
)


@dataclass(frozen=True)
class VariantTable:
    """Ratios and max |psi| (n_variant, n_omega, n_heading) of one DOF."""

    env_version: int
    dof: int
    amplitude_m: float
    seconds: float
    omegas_rad_s: np.ndarray
    headings_deg: np.ndarray
    variants: tuple[Variant, ...]
    ratio: np.ndarray
    max_yaw_deg: np.ndarray


def run_variant(base: dict, variant: Variant, omegas_rad_s: np.ndarray, headings_deg: np.ndarray,
                amplitude_m: float, seconds: float, env_version: int) -> tuple[RaoComparison, np.ndarray]:
    """``compare_rao`` of the env version's model with ``base`` and the variant's overrides on top, and
    the variant's reference RAO (n_omega, n_heading, 6)."""
    params: KayakParams = params_for_env_version(env_version, **{**base, **variant.overrides})
    cmp = compare_rao(params, omegas_rad_s, headings_deg, amplitude_m, seconds, **variant.fit)
    full = reference_has_manoeuvring_damping(params)
    switches = {"roll": True, "heave_pitch": True, "surge_sway": full, "yaw": full, **variant.reference}
    ref = np.stack([linear_reference_rao(cmp.omegas_rad_s, math.radians(h), rigid_body_mass_matrix(params),
                                         params.hydro, params.added_mass_scale, ViscousTerms.of(params),
                                         params.draft_m, **switches) for h in cmp.headings_deg], axis=1)
    return cmp, ref


def variant_table(env_version: int, dof: str = "sway", omegas_rad_s=DEFAULT_OMEGAS_RAD_S,
                  headings_deg=DEFAULT_HEADINGS_DEG, amplitude_m: float = DEFAULT_AMPLITUDE_M,
                  seconds: float = 120.0, variants: tuple[Variant, ...] = VARIANTS) -> VariantTable:
    """Every variant on the grid, mean drift off unless a variant sets it (the RAO command's setting)."""
    d = DOF_NAMES.index(dof)
    omegas = np.asarray(sorted(omegas_rad_s), dtype=float)
    headings = np.asarray(headings_deg, dtype=float)
    ratio = np.empty((len(variants), omegas.size, headings.size))
    yaw = np.empty_like(ratio)
    for n, v in enumerate(variants):
        cmp, ref = run_variant({"drift_reflection_coefficient": 0.0}, v, omegas, headings, amplitude_m, seconds,
                               env_version)
        r = np.abs(cmp.time_domain[..., d]) / np.abs(ref[..., d])
        r[cmp.status != 0] = math.nan
        ratio[n], yaw[n] = r, cmp.max_yaw_deg
    return VariantTable(env_version, d, float(amplitude_m), float(seconds), omegas, headings, tuple(variants),
                        ratio, yaw)


def markdown_table(vt: VariantTable) -> str:
    """Two tables, rows the variants: the DOF's ratio per (heading, w), then the max |psi| there."""
    cols = [(j, i) for j in range(vt.headings_deg.size) for i in range(vt.omegas_rad_s.size)]
    head = " | ".join(f"{vt.headings_deg[j]:g} deg, {vt.omegas_rad_s[i]:g}" for j, i in cols)
    out = [f"ASVTracking-v{vt.env_version}, a = {vt.amplitude_m:g} m, {vt.seconds:g} s per run, mean drift off "
           f"unless set. |RAO_td| / |RAO_ref| of {DOF_NAMES[vt.dof]}, columns heading and w (rad/s)."]
    for title, values, fmt in ((f"{DOF_NAMES[vt.dof]} ratio", vt.ratio, "{:.2f}"),
                               ("max |psi| in the fit window (deg)", vt.max_yaw_deg, "{:.1f}")):
        out += ["", f"**{title}**", "", f"| variant | kind | {head} |", "|---|---|" + "---:|" * len(cols)]
        for n, v in enumerate(vt.variants):
            cells = ["-" if math.isnan(values[n, i, j]) else fmt.format(values[n, i, j]) for j, i in cols]
            out.append(f"| {v.label} | {v.kind} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def to_json_dict(vt: VariantTable) -> dict:
    """Plain-JSON view (NaN as null), index order [variant][omega][heading]."""
    def nn(a: np.ndarray) -> list:
        return np.where(np.isnan(a), None, np.round(a, 6)).tolist()

    return {"env_version": vt.env_version, "dof": DOF_NAMES[vt.dof], "amplitude_m": vt.amplitude_m,
            "seconds": vt.seconds, "omegas_rad_s": vt.omegas_rad_s.tolist(), "headings_deg": vt.headings_deg.tolist(),
            "variants": [{"label": v.label, "kind": v.kind, "overrides": v.overrides, "reference": v.reference,
                          "fit": v.fit}
                         for v in vt.variants],
            "index_order": "[variant][omega][heading]", "ratio": nn(vt.ratio), "max_yaw_deg": nn(vt.max_yaw_deg)}


__all__ = ["Variant", "VARIANTS", "VariantTable", "run_variant", "variant_table", "markdown_table", "to_json_dict"]
