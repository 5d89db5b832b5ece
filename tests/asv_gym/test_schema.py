"""The env's arguments and buffers are declared once: ``config.ARGUMENTS`` and ``layout.py``.

The signatures, the config, the docstring's Arguments table, the info dicts (single, vector, SB3)
and the renderer all follow the declarations; these tests fail where one of them drifts.
"""

from __future__ import annotations

import dataclasses
import inspect
import pickle
import re

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.envs import layout
from asv_gym.envs.config import ARGUMENTS, SAME, TrackingConfig, make_config

NAMES = [a.name for a in ARGUMENTS]
ENV_ONLY = {"render_mode": None}
VECTOR_ONLY = {"num_envs": 1, "autoreset_mode": AutoresetMode.NEXT_STEP, "max_episode_steps": None,
               "render_mode": None}


def _defaults(cls) -> dict:
    return {k: p.default for k, p in inspect.signature(cls).parameters.items()}


def test_the_signatures_list_every_argument_with_its_default_in_schema_order():
    single = _defaults(ASVTrackingEnv)
    assert list(single) == [*NAMES, "render_mode"]
    assert single == {**{a.name: a.default for a in ARGUMENTS}, **ENV_ONLY}
    vector = _defaults(ASVTrackingVectorEnv)
    assert list(vector) == ["num_envs", *NAMES, "autoreset_mode", "max_episode_steps", "render_mode"]
    # the vector env's episode_s is None: the single env's 120 s unless max_episode_steps is shorter
    assert vector == {**{a.name: a.default for a in ARGUMENTS}, **VECTOR_ONLY, "episode_s": None}
    assert list(_defaults(make_config)) == NAMES
    assert ASVTrackingVectorEnv(2).config.episode_s == 120.0


def test_the_schema_defaults_build_the_config_defaults():
    explicit = make_config(**{a.name: a.default for a in ARGUMENTS})
    assert explicit == make_config() == TrackingConfig()
    for a in ARGUMENTS:  # the resolved default of every stored argument is the config field's
        if a.stored is not None:
            value = a.default if a.stored is SAME else a.stored[1]
            assert getattr(explicit, a.name) == (value() if callable(value) else value), a.name


def test_the_config_holds_the_stored_arguments_and_wind_from_sea():
    fields = [f.name for f in dataclasses.fields(TrackingConfig)]
    assert fields == [a.name for a in ARGUMENTS if a.stored is not None] + ["wind_from_sea"]
    assert "conditions" not in fields and "conditions" in NAMES
    cfg = make_config(reference_timing=None, action_mode="rudder_thrust", sensors="ideal", current_m_s=0.2,
                      wave_spreading_s=None, wind_m_s="sea")
    assert (cfg.reference_timing, cfg.sensors, cfg.current_m_s, cfg.wave_spreading_s, cfg.wind_m_s,
            cfg.wind_from_sea) == ("clock", None, (0.2, 0.2), float("inf"), (0.0, 0.0), True)
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.control_dt = 0.2


@pytest.mark.parametrize("cls", [ASVTrackingEnv, ASVTrackingVectorEnv])
def test_an_unknown_or_positional_argument_is_a_type_error(cls):
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'sea_sate'"):
        cls(sea_sate=3)
    with pytest.raises(TypeError, match="positional"):
        cls(1, 3) if cls is ASVTrackingVectorEnv else cls(3)


def _table_rows(doc: str) -> dict[str, list[str]]:
    rows = {}
    for line in doc.splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if len(cells) == 4 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = cells
    return rows


def test_the_docstring_table_has_one_row_per_argument_with_its_type_and_default():
    doc = ASVTrackingEnv.__doc__
    assert "| Parameter | Type | Default | Description |" in doc and "{ARGUMENTS}" not in doc
    rows = _table_rows(doc)
    params = inspect.signature(ASVTrackingEnv).parameters
    assert list(rows) == list(params)  # a parameter without a row (or a row too many) fails
    for name, p in params.items():
        _, kind, default, description = rows[name]
        assert default == f"`{p.default!r}`", name
        assert kind.strip("`").replace("\\|", "|") == p.annotation, name
        assert description and "valid:" in description, name


def test_buffer_fields_are_contiguous_and_their_constants_generated():
    for lay in (layout.INFO, layout.ENV, layout.CONSTS):
        bounds = list(lay.slices.values())
        assert bounds[0][0] == lay.start and bounds[-1][1] == lay.stop
        assert all(a[1] == b[0] for a, b in zip(bounds[:-1], bounds[1:], strict=True))  # no gap, no overlap
        for name, (lo, _) in lay.slices.items():
            assert getattr(layout, f"{lay.prefix}_{name.upper()}") == lo
    assert layout.E_INFO + layout.N_INFO == layout.SIM_COLUMNS + layout.ENV_COLUMNS
    assert layout.N_K == layout.CONSTS.stop and layout.K_DS == layout.N_PARAMS


def _copy_fields(venv: ASVTrackingVectorEnv) -> dict:
    return {k: venv.core.info_field(k).copy() for k in layout.INFO_KEYS}


def test_step_and_batch_infos_are_the_declared_fields():
    env = ASVTrackingEnv(sea_state=3)
    _, info = env.reset(seed=1)
    assert [k for k in info if k not in ("sea", "trajectory")] == list(layout.INFO_KEYS)
    _, _, _, _, info = env.step(np.array([0.4], np.float32))
    assert list(info) == list(layout.INFO_KEYS)
    for name, (lo, hi) in layout.INFO.slices.items():
        column = env.core.info[0, lo:hi]
        if hi - lo == 1:
            assert info[name] == column[0] and type(info[name]) is (int if name == "status" else float)
        else:
            np.testing.assert_array_equal(info[name], column)
    assert info["position"][0] == env.core.sim.state[0, 0] and info["time"] == pytest.approx(0.1)
    venv = ASVTrackingVectorEnv(3, sea_state=3)
    venv.reset(seed=1)
    _, _, _, _, info = venv.step(np.full((3, 1), 0.4, np.float32))
    fields = _copy_fields(venv)
    for k in layout.INFO_KEYS:
        np.testing.assert_array_equal(info[k], fields[k])
        assert info[f"_{k}"].all()
    assert info["status"].dtype == np.int64 and info["position"].shape == (3, 3)


def test_info_field_is_a_view_of_the_buffer():
    venv = ASVTrackingVectorEnv(2)
    venv.reset(seed=0)
    view = venv.core.info_field("tracking_error")
    venv.step(np.zeros((2, 1), np.float32))
    lo = layout.INFO.slices["tracking_error"][0]
    np.testing.assert_array_equal(view, venv.core.sim.buf[:, layout.E_INFO + lo])
    assert venv.core.info_field("euler").shape == (2, 3)


def test_the_sb3_adapter_copies_every_scalar_info_field():
    pytest.importorskip("stable_baselines3")
    from train.vec_env import INFO_KEYS, ASVSB3VecEnv

    assert INFO_KEYS == tuple(f.name for f in layout.INFO.fields if f.width == 1)
    assert {"tracking_error", "wave_elevation", "status", *layout.REWARD_INFO_KEYS} <= set(INFO_KEYS)
    venv = ASVSB3VecEnv(2, sea_state=3)
    venv.reset()
    venv.step_async(np.zeros((2, 1), np.float32))
    _, rewards, _, infos = venv.step_wait()
    for i, d in enumerate(infos):
        assert set(INFO_KEYS) <= set(d)
        assert np.float32(sum(d[k] for k in layout.REWARD_INFO_KEYS)) == rewards[i]
