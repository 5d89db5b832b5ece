"""The exported-policy file format, shared by ``train`` (which writes it) and ``eval`` (which reads it).

* ``asv_gym.policy.format``: file names, size limits, ``PolicyFileError`` (no torch);
* ``asv_gym.policy.loader``: ``load_policy`` -> ``ExportedPolicy`` (torch, never unpickles);
* ``asv_gym.policy.export``: ``export_policy`` of a trained SB3 PPO/SAC model;
* ``asv_gym.policy.residual``: ``check_residual``, ``compose``, ``ResidualPolicy`` (numpy only).

It lives in ``asv_gym`` so that ``eval`` can load what ``train`` exports without importing
``train``. The names below load lazily: ``import asv_gym.policy`` does not import torch.
"""

from __future__ import annotations

from typing import Any

_LAZY = {"ExportedPolicy": "loader", "load_policy": "loader", "PolicyFileError": "format",
         "export_policy": "export", "ResidualPolicy": "residual", "check_residual": "residual",
         "compose": "residual"}
__all__ = list(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
