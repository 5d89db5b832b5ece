"""``physics.layout.Layout`` and the buffers declared with it: offsets contiguous from 0 and
non-overlapping, the generated module constants equal to the offsets, each named view aliasing
its buffer, and the simulator's views the columns of ``buf`` they are named for."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, KayakParams, columns, params, sample_sea
from asv_gym.physics.layout import Layout, scalars
from asv_gym.physics.sea import layout as sea_layout

LAYOUTS = {
    "columns.ACTUATOR": (columns, columns.ACTUATOR),
    "columns.FAULTS": (columns, columns.FAULTS),
    "columns.COLUMNS": (columns, columns.COLUMNS),
    "sea.SEA": (sea_layout, sea_layout.SEA),
    "sea.WAVE": (sea_layout, sea_layout.WAVE),
    "sea.ENVIRONMENT": (sea_layout, sea_layout.ENVIRONMENT),
    "sea.COMPONENTS": (sea_layout, sea_layout.COMPONENTS),
    "params.PACKED": (params, params.PACKED),
}


def _columns_of(lay: Layout) -> list[int]:
    return [c for name, w in lay.fields for c in range(lay.offset[name], lay.offset[name] + w)]


@pytest.mark.parametrize("key", sorted(LAYOUTS))
def test_offsets_are_contiguous_non_overlapping_and_exported(key):
    module, lay = LAYOUTS[key]
    assert _columns_of(lay) == list(range(lay.size))  # every column once, in declaration order
    for name, value in lay.constants().items():
        assert getattr(module, name) == value and type(getattr(module, name)) is int  # numba constants
    assert getattr(module, lay.size_name) == lay.size


@pytest.mark.parametrize("key", sorted(LAYOUTS))
def test_each_named_view_aliases_the_buffer(key):
    _, lay = LAYOUTS[key]
    buf = np.zeros((3, lay.size))
    for k, (name, w) in enumerate(lay.fields):
        v = lay.view(buf, name)
        assert np.shares_memory(v, buf)
        v[...] = k + 1.0
        assert v.shape == ((3,) if w == 1 else (3, w))
    expected = np.concatenate([np.full(w, k + 1.0) for k, (_, w) in enumerate(lay.fields)])
    np.testing.assert_array_equal(buf, np.broadcast_to(expected, buf.shape))


def test_known_offsets_the_env_and_its_tests_rely_on():
    """The env reads the elevation as C_WAVE + W_Z2 and its tests the water velocity at W_UN, W_UE."""
    assert (sea_layout.W_Z2, sea_layout.W_UN, sea_layout.W_UE, sea_layout.W_WD, sea_layout.W_KFK) == (1, 4, 5, 6, 7)
    assert columns.C_STATE == 0 and columns.N_STATE == 12
    # v2's columns (the mean position, the radiation memory) come after the command
    assert columns.C_CMD + 2 == 12 + 2 + sea_layout.N_WAVE + sea_layout.N_SEA + columns.N_FAULT + sea_layout.N_ENV + 2
    assert columns.SIM_COLUMNS == columns.C_CMD + 2 + columns.N_MEAN + params.N_RADIATION_STATES
    assert params.P_CORIOLIS_LF == params.P_GZ + params.N_GZ  # the GZ table is followed by v2's fields


def test_pack_puts_each_value_at_its_field_and_needs_every_field():
    lay = Layout("T_", (*scalars("A B"), ("C", 3)), "N_T")
    np.testing.assert_array_equal(lay.pack(A=1.0, B=2.0, C=[3.0, 4.0, 5.0]), [1.0, 2.0, 3.0, 4.0, 5.0])
    assert lay.constants() == {"T_A": 0, "T_B": 1, "T_C": 2, "N_T": 5}
    with pytest.raises(ValueError, match="missing"):
        lay.pack(A=1.0, B=2.0)
    with pytest.raises(ValueError, match="unknown"):
        lay.pack(A=1.0, B=2.0, C=[0.0, 0.0, 0.0], D=1.0)


@pytest.mark.parametrize("fields", [(("A", 1), ("A", 2)), (("A", 0),), (("not a name", 1),), (("A", 1.5),)])
def test_bad_declarations_are_refused(fields):
    with pytest.raises(ValueError):
        Layout("T_", fields, "N_T")


def test_pack_params_puts_each_parameter_at_its_constant():
    p = KayakParams()
    v = params.pack_params(p)
    assert v.shape == (params.N_PARAMS,)
    assert v[params.P_TMAX] == p.max_thrust_n and v[params.P_U0] == p.zero_thrust_speed_m_s
    assert v[params.P_XP] == p.thruster_x_m and v[params.P_GUST_TC] == p.gust_time_constant_s
    np.testing.assert_array_equal(v[params.P_M11:params.P_M66 + 1], p.mass_matrix_diag)
    np.testing.assert_array_equal(v[params.P_GZ:params.P_GZ + params.N_GZ], p.gz_table_m)


def test_simulator_views_are_the_columns_of_buf_they_are_named_for():
    sim = BatchSimulator(2, extra_columns=3)
    sim.reset_vehicle(1, sample_sea(3, np.random.default_rng(0)))
    sim.set_current_and_wind(1, 0.4, 0.5, 6.0, 1.0)
    sim.set_actuator_faults(1, 0.05, 0.01, 0.2)
    c = columns
    for view, col, width in ((sim.state, c.C_STATE, 12), (sim.actuator, c.C_ACT, 2), (sim.wave, c.C_WAVE,
                             sea_layout.N_WAVE), (sim.sea, c.C_SEA, sea_layout.N_SEA), (sim.faults, c.C_FAULT, 3),
                             (sim.environment, c.C_ENV, sea_layout.N_ENV), (sim.command, c.C_CMD, 2),
                             (sim.mean_position, c.C_MEAN, c.N_MEAN),
                             (sim.radiation_memory, c.C_RAD, params.N_RADIATION_STATES)):
        assert np.shares_memory(view, sim.buf)
        np.testing.assert_array_equal(view, sim.buf[:, col:col + width])
    np.testing.assert_array_equal(sim.faults[1], [0.05, 0.01, 0.2])
    assert sim.environment[1, sea_layout.ENV_CUR_U] == 0.4 and sim.environment[1, sea_layout.ENV_WIND_U] == 6.0
    assert sim.buf.shape == (2, c.SIM_COLUMNS + 3)
