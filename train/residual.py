"""Residual composition as ``train.vec_env`` imports it: the definitions are ``asv_gym.policy.residual``.

Kept only because ``train/vec_env.py`` (maintained by another engineer) imports ``check_residual``
and ``compose`` from here; remove this file once it imports ``asv_gym.policy.residual`` itself.
"""

from __future__ import annotations

from asv_gym.policy.residual import check_residual, compose

__all__ = ["check_residual", "compose"]
