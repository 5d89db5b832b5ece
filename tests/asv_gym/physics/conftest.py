"""Shared fixtures of the physics tests: default parameters, a calm-water sea and a
"zero-load" packed parameter vector for kinematics-only integrations."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym.physics import KayakParams, sample_sea
from asv_gym.physics.params import (
    P_B33,
    P_B44,
    P_B55,
    P_CDT,
    P_G33,
    P_G35,
    P_G44,
    P_G55,
    P_KP,
    P_MQ,
    P_NR,
    P_NRR,
    P_RHOGV,
    P_XU,
    P_XUU,
    P_YV,
    P_ZW,
    pack_params,
)


@pytest.fixture(scope="session")
def params() -> KayakParams:
    return KayakParams()


@pytest.fixture(scope="session")
def calm(params):
    """Sea state 0: no waves, no drift."""
    return sample_sea(0, np.random.default_rng(0), params)


def _packed_without_damping_and_restoring(p: KayakParams) -> np.ndarray:
    P = pack_params(p).copy()
    for k in (P_XU, P_XUU, P_YV, P_NR, P_NRR, P_CDT, P_ZW, P_KP, P_MQ, P_B33, P_B44, P_B55, P_G33, P_G44, P_G55,
              P_G35, P_RHOGV):
        P[k] = 0.0
    return P


@pytest.fixture(scope="session")
def strip_loads():
    """``strip_loads(p)``: packed parameters of ``p`` with every damping and restoring
    coefficient set to zero (masses and inertias kept), so only the rigid-body + added-mass
    terms of the kinetics remain."""
    return _packed_without_damping_and_restoring
