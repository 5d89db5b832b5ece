"""The exported-policy file format: names, limits and the error of a bad file.

An export is a folder with ``policy.safetensors`` (the deterministic actor's tensors and the
observation normalisation) and ``policy.json`` (what those tensors mean); ``export.py`` writes
it, ``loader.py`` reads it back. Torch-free, so the limits can be read without torch.
"""

from __future__ import annotations

FORMAT = "asv-gym-policy"
FORMAT_VERSION = 1
WEIGHTS_NAME = "policy.safetensors"
META_NAME = "policy.json"
MAX_JSON_BYTES = 4 << 20
MAX_TENSOR_BYTES = 64 << 20
MAX_JSON_DEPTH = 32  # policy.json nests 5 levels; deeper is not an export (and would exhaust recursion)


class PolicyFileError(ValueError):
    """An exported policy that is missing, corrupt, unsafe or made for other spaces."""


__all__ = ["FORMAT", "FORMAT_VERSION", "WEIGHTS_NAME", "META_NAME", "MAX_JSON_BYTES", "MAX_TENSOR_BYTES",
           "MAX_JSON_DEPTH", "PolicyFileError"]
