"""Helpers of the fused-path tests (a module of its own, as ``policy_helpers``: a ``conftest`` import would
pick whichever ``conftest`` is first on ``sys.path``)."""

from __future__ import annotations

import numpy as np


def same_bits(a, b) -> None:
    """``a`` and ``b`` equal bit for bit: types, dict key order, dtypes, shapes, bytes, float hex."""
    assert type(a) is type(b)
    if isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            same_bits(a[k], b[k])
    elif isinstance(a, tuple):
        for x, y in zip(a, b, strict=True):
            same_bits(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape
        if a.dtype == object:
            for x, y in zip(a.ravel(), b.ravel(), strict=True):
                same_bits(x, y)
        else:
            assert a.tobytes() == b.tobytes()
    elif isinstance(a, float):
        assert a.hex() == b.hex()
    else:
        assert a == b


__all__ = ["same_bits"]
