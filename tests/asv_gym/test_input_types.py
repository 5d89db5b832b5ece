"""Numpy values at the env's boundary: numpy scalars and strings accepted as Python ones, numpy
arrays refused where a scalar or a name is expected, and reset options that are not a dict
refused by name (before: 'truth value ambiguous', an ndarray left in the config, and a
'dictionary update sequence' error)."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.envs.config import check_choice


@pytest.mark.parametrize("kw, needle", [
    ({"wave_model": np.array(["spectral"])}, r"wave_model = array\(\['spectral'\].* must be one of 'filter', "
                                             r"'spectral', not ndarray"),
    ({"observation_memory": np.array(["integral"])}, "observation_memory = .* must be one of None, 'integral', "
                                                     "not ndarray"),
    ({"action_mode": np.array(["rudder"])}, "action_mode = .* must be one of rudder, rudder_thrust, not ndarray"),
    ({"reference_timing": np.array(["hull"])}, "reference_timing = .* must be one of hull, clock, not ndarray"),
    ({"conditions": np.array(["ideal"])}, "conditions = .* must be one of 'ideal', 'paper_platform', not ndarray"),
    ({"current_m_s": np.array([0.1, 0.2])}, "current_m_s = array.* must be a real number, not ndarray"),
    ({"sea_state": np.array([3, 4])}, "sea_state array.* must be a WMO code 0-6 or a preset name, not ndarray"),
])
def test_numpy_arrays_are_refused_where_a_scalar_or_a_name_is_expected(kw, needle) -> None:
    with pytest.raises(TypeError, match=needle):
        ASVTrackingEnv(**kw)


def test_numpy_strings_and_scalars_are_accepted_and_stored_as_python_values() -> None:
    env = ASVTrackingEnv(wave_model=np.str_("filter"), action_mode=np.str_("rudder"),
                         observation_memory=np.str_("integral"), current_m_s=np.float32(0.25), n_preview=np.int64(3))
    cfg = env.config
    assert type(cfg.wave_model) is str and cfg.wave_model == "filter"
    assert type(cfg.action_mode) is str and type(cfg.observation_memory) is str
    assert cfg.current_m_s == (float(np.float32(0.25)),) * 2 and type(cfg.n_preview) is int


def test_check_choice() -> None:
    assert check_choice("x", None, (None, "a")) is None
    with pytest.raises(TypeError, match="x = None must be one of 'a', not NoneType"):
        check_choice("x", None, ("a",))
    with pytest.raises(ValueError, match="unknown x 'b'; valid: 'a'"):
        check_choice("x", "b", ("a",))


@pytest.mark.parametrize("options", [["sea_state"], "sea_state", ("sea_state", 3)])
def test_reset_options_must_be_a_dict(options) -> None:
    with pytest.raises(TypeError, match=r"reset options = .* must be a dict .* not (list|str|tuple)"):
        ASVTrackingEnv().reset(seed=0, options=options)
    with pytest.raises(TypeError, match=r"reset options = .* must be a dict .* not (list|str|tuple)"):
        ASVTrackingVectorEnv(num_envs=2).reset(seed=0, options=options)
