"""The variant table of the RAO diagnosis: each variant is ``compare_rao`` with one change, the
reference variants divide the same time domain by another reference, and the command line writes
the table and its JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from asv_gym.physics.params import params_for_env_version
from asv_gym.physics.validate.__main__ import main
from asv_gym.physics.validate.rao import bem_rao, compare_rao
from asv_gym.physics.validate.variants import VARIANTS, Variant, markdown_table, to_json_dict, variant_table

SMALL = (Variant("baseline", "baseline"), Variant("Y_v / 1000", "model", {"sway_time_constant_s": 1000.0}),
         Variant("reference + X_u, Y_v", "reference", reference={"surge_sway": True}))


@pytest.fixture(scope="module")
def small_table():
    return variant_table(2, "sway", [5.0], [45.0], 0.01, 40.0, SMALL)


def test_variants_are_compare_rao_with_one_change(small_table):
    """The baseline row is ``compare_rao``'s ratio; the model variant runs its own parameters; the
    reference variant is the baseline's time domain over ``bem_rao(surge_sway_viscous=True)``."""
    p = params_for_env_version(2, drift_reflection_coefficient=0.0)
    base = compare_rao(p, [5.0], [45.0], 0.01, 40.0)
    assert small_table.ratio.shape == (3, 1, 1)
    assert small_table.ratio[0, 0, 0] == pytest.approx(base.ratio[0, 0, 1], rel=1e-12)
    ref = bem_rao(p, [5.0], math.radians(45.0), surge_sway_viscous=True)[0, 1]
    assert small_table.ratio[2, 0, 0] == pytest.approx(abs(base.time_domain[0, 0, 1]) / abs(ref), rel=1e-12)
    p_no_yv = params_for_env_version(2, drift_reflection_coefficient=0.0, sway_time_constant_s=1000.0)
    assert small_table.ratio[1, 0, 0] == pytest.approx(compare_rao(p_no_yv, [5.0], [45.0], 0.01, 40.0).ratio[0, 0, 1],
                                                       rel=1e-12)
    np.testing.assert_allclose(small_table.max_yaw_deg[0], base.max_yaw_deg, rtol=1e-12)


def test_table_and_json_name_every_variant(small_table):
    text = markdown_table(small_table)
    assert "| variant | kind | 45 deg, 5 |" in text
    assert text.count("| Y_v / 1000 | model |") == 2  # the ratio table and the yaw table
    data = to_json_dict(small_table)
    assert [v["label"] for v in data["variants"]] == [v.label for v in SMALL]
    assert len(data["ratio"]) == 3 and len(data["ratio"][0]) == 1


def test_the_built_in_variants_are_valid_parameters():
    """Every model variant's overrides build a ``KayakParams`` (the bounds, the choices)."""
    for v in VARIANTS:
        params_for_env_version(2, **v.overrides)
    assert len({v.label for v in VARIANTS}) == len(VARIANTS)


def test_command_line_writes_the_variant_table(tmp_path, capsys):
    out = tmp_path / "variants.json"
    assert main(["--env-version", "2", "variants", "--omegas", "5", "--headings-deg", "45", "--seconds", "20",
                 "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "**sway ratio**" in text and "**max |psi| in the fit window (deg)**" in text
    data = json.loads(out.read_text())
    assert data["env_version"] == 2 and data["dof"] == "sway" and len(data["variants"]) == len(VARIANTS)
