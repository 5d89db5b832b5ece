"""``asv_gym.provenance.versions``: the writer's packages, in its order; missing ones left out."""

from __future__ import annotations

import platform

import numpy as np

import asv_gym
from asv_gym.provenance import versions


def test_versions_keep_the_order_given_and_skip_missing_packages() -> None:
    v = versions(("numpy", "no_such_package_xyz", "asv_gym"))
    assert list(v) == ["python", "numpy", "asv_gym"]
    assert v == {"python": platform.python_version(), "numpy": np.__version__, "asv_gym": asv_gym.__version__}


def test_the_platform_is_recorded_only_when_asked() -> None:
    assert list(versions((), with_platform=True)) == ["python", "platform"]
    assert versions((), with_platform=True)["platform"] == platform.platform()
    assert list(versions(())) == ["python"]
