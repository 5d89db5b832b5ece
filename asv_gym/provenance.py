"""Software versions recorded beside results (``results.json``, ``versions.json``, ``policy.json``).

Each writer names the packages it records, in its own order: the order is part of the files
(JSON keeps it), so a package list is a constant of its writer, not of this module.
"""

from __future__ import annotations

import importlib
import platform
from collections.abc import Sequence


def versions(packages: Sequence[str], with_platform: bool = False) -> dict[str, str]:
    """``{"python": ..., ["platform": ...,] package: __version__, ...}`` in the order of ``packages``.

    A package that is not installed is left out (a torch-free evaluation still records the rest).
    """
    out = {"python": platform.python_version()}
    if with_platform:
        out["platform"] = platform.platform()
    for name in packages:
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        out[name] = module.__version__
    return out


__all__ = ["versions"]
