"""Training of SB3 agents (PPO, SAC; sb3-contrib's RecurrentPPO and TQC) on the native ``ASVTracking-v1``
or ``-v2`` vector env, and export.

``python -m train --algo ppo`` trains; ``python -m train.export RUN_DIR`` exports;
``train.load_policy(path)`` loads an exported policy for inference (``asv_gym.policy``, the file format).
"""

from __future__ import annotations

from typing import Any

__all__ = ["ExportedPolicy", "PolicyFileError", "load_policy"]
# the algorithms ``--algo`` takes (``train.config.ALGOS`` holds their classes; kept here torch-free for the CLIs)
ALGO_NAMES = ("ppo", "sac", "ppo_lstm", "tqc")


def __getattr__(name: str) -> Any:
    # lazy: ``python -m train --help`` / flag errors should not pay for importing torch
    if name in __all__:
        import asv_gym.policy

        return getattr(asv_gym.policy, name)
    raise AttributeError(f"module 'train' has no attribute {name!r}")
