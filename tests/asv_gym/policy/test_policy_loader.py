"""Loading an exported policy (``asv_gym.policy.loader``): what it refuses.

The refusals (hardening and the export review) tamper with a real export of an untrained
agent (``conftest.exported``); nothing in a refused file is ever executed. The shipped agents'
loading is tested with them, in tests/train/test_export.py.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest
from safetensors.numpy import load as st_load
from safetensors.numpy import save as st_save

from asv_gym.envs.vector import ASVTrackingVectorEnv
from asv_gym.policy.format import MAX_JSON_BYTES
from asv_gym.policy.loader import PolicyFileError, _read, load_policy


def _retamper(folder: Path, **changes: np.ndarray) -> None:
    """Replace tensors and recompute the sha256 in policy.json: a consistent, deliberate tampering."""
    tensors = dict(st_load((folder / "policy.safetensors").read_bytes()))
    tensors.update(changes)
    blob = st_save(tensors, metadata={"format": "asv-gym-policy"})
    (folder / "policy.safetensors").write_bytes(blob)
    meta = json.loads((folder / "policy.json").read_text())
    meta["tensors_sha256"] = hashlib.sha256(blob).hexdigest()
    (folder / "policy.json").write_text(json.dumps(meta))


@pytest.mark.parametrize("depth", [995, 100_000])
def test_deeply_nested_json_is_a_policy_file_error(export_copy: Path, depth: int) -> None:
    """Before: RecursionError escaped (from json.loads at 100000, from the ':serialized:' scan at 995)."""
    text = (export_copy / "policy.json").read_text()
    nested = "[" * depth + "]" * depth
    (export_copy / "policy.json").write_text(text[:-2].rstrip().rstrip("}") + f', "extra": {nested}}}')
    with pytest.raises(PolicyFileError, match="nested"):
        load_policy(export_copy)


def test_weights_that_overflow_float32_are_refused(export_copy: Path) -> None:
    """Before: float64 weights of 1e39 loaded (finite in float64, inf after the cast) and predict gave NaN."""
    w = st_load((export_copy / "policy.safetensors").read_bytes())["layers.0.weight"].astype(np.float64)
    w[0, 0] = 1e39
    _retamper(export_copy, **{"layers.0.weight": w})
    with pytest.raises(PolicyFileError, match="finite in the compute dtype"):
        load_policy(export_copy)


def test_finite_weights_whose_products_overflow_are_refused(export_copy: Path) -> None:
    """Before: float32 output-layer weights of 3e38 loaded (finite) and the layer overflowed to inf / NaN."""
    t = st_load((export_copy / "policy.safetensors").read_bytes())
    last = max(int(k.split(".")[1]) for k in t if k.startswith("layers."))
    _retamper(export_copy, **{f"layers.{last}.weight": np.full_like(t[f"layers.{last}.weight"], 3e38),
                              f"layers.{last}.bias": np.full_like(t[f"layers.{last}.bias"], 3e38)})
    with pytest.raises(PolicyFileError, match="non-finite outputs"):
        load_policy(export_copy)


@pytest.mark.parametrize("name,value,needle", [
    ("obs_var", "negative", "obs_var has negative entries"),
    ("obs_epsilon", np.array([-1e-8]), "obs_epsilon"),
    ("obs_epsilon", np.array([0.0]), "obs_epsilon"),
    ("obs_clip", np.array([0.0]), "obs_clip"),
    ("obs_clip", np.array([-10.0]), "obs_clip"),
])
def test_invalid_normalisation_statistics_are_refused(export_copy: Path, name: str, value: object,
                                                      needle: str) -> None:
    """Before: negative obs_var / obs_epsilon loaded and predict returned NaN (sqrt of a negative)."""
    if isinstance(value, str):
        var = st_load((export_copy / "policy.safetensors").read_bytes())["obs_var"].copy()
        var[3] = -5.0
        value = var
    _retamper(export_copy, **{name: value})
    with pytest.raises(PolicyFileError, match=needle):
        load_policy(export_copy)


def test_an_untampered_retamper_still_loads(export_copy: Path) -> None:
    """Control (passes before and after): re-saving unchanged tensors with a new sha256 still loads, so the
    refusals above come from the tampered values, not from the re-saving."""
    _retamper(export_copy)
    assert np.isfinite(load_policy(export_copy).predict(np.zeros(25, dtype=np.float32))[0]).all()


# ---------------------------------------------------------------------- bounded reads of regular files
def test_symlink_leaving_the_policy_folder_is_refused(export_copy: Path, tmp_path: Path) -> None:
    """Before: a policy.json symlinked to a file elsewhere was followed and loaded."""
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    shutil.move(export_copy / "policy.json", outside / "policy.json")
    (export_copy / "policy.json").symlink_to(outside / "policy.json")
    with pytest.raises(PolicyFileError, match="outside the policy folder"):
        load_policy(export_copy)
    # a link that stays inside the folder is fine
    (export_copy / "policy.json").unlink()
    (export_copy / "v1").mkdir()
    shutil.move(outside / "policy.json", export_copy / "v1" / "policy.json")
    (export_copy / "policy.json").symlink_to("v1/policy.json")
    load_policy(export_copy)


def test_symlink_into_proc_is_refused(export_copy: Path) -> None:
    """Before: a policy.safetensors symlinked to /proc/self/pagemap raised a bare OSError."""
    (export_copy / "policy.safetensors").unlink()
    (export_copy / "policy.safetensors").symlink_to("/proc/self/pagemap")
    with pytest.raises(PolicyFileError, match="outside the policy folder"):
        load_policy(export_copy)


def test_fifo_is_refused_without_blocking(export_copy: Path) -> None:
    """Before: a FIFO was reported as 'missing'. Opened non-blocking, so the test cannot hang."""
    (export_copy / "policy.safetensors").unlink()
    os.mkfifo(export_copy / "policy.safetensors")
    with pytest.raises(PolicyFileError, match="not a regular file"):
        load_policy(export_copy)


def test_proc_file_of_size_zero_is_refused() -> None:
    """Before: the st_size limit let /proc files (st_size 0, any content) through."""
    p = Path("/proc/self/status")
    if not p.exists():
        pytest.skip("no /proc")
    assert p.stat().st_size == 0
    with pytest.raises(PolicyFileError, match="size 0"):
        _read(p, MAX_JSON_BYTES)


def test_read_is_bounded_even_when_the_size_lies(tmp_path: Path) -> None:
    """Control (passes before and after): a regular file over the limit is refused, one at it is read whole."""
    p = tmp_path / "big.json"
    p.write_bytes(b" " * 1001)
    with pytest.raises(PolicyFileError, match="limit 1000"):
        _read(p, 1000)
    assert _read(p, 1001) == b" " * 1001


# ---------------------------------------------------------------------- refusals (nothing executed)
class _Payload:
    """Unpickling this creates ``marker`` (what an attacker's payload would do)."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):  # noqa: ANN204
        return (open, (self.marker, "w"))


def _rewrite_json(folder: Path, **changes: object) -> dict:
    meta = json.loads((folder / "policy.json").read_text())
    meta.update(changes)
    (folder / "policy.json").write_text(json.dumps(meta))
    return meta


def test_planted_serialized_field_in_json_is_refused(export_copy: Path, tmp_path: Path) -> None:
    marker = tmp_path / "PWNED"
    payload = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    meta = json.loads((export_copy / "policy.json").read_text())
    meta["training"]["source"] = {":type:": "<class 'function'>", ":serialized:": payload}
    (export_copy / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyFileError, match="serialized"):
        load_policy(export_copy)
    assert not marker.exists()


@pytest.mark.parametrize("update_hash", [False, True])
def test_pickle_in_place_of_safetensors_is_refused(export_copy: Path, tmp_path: Path, update_hash: bool) -> None:
    marker = tmp_path / "PWNED"
    blob = pickle.dumps(_Payload(marker))
    (export_copy / "policy.safetensors").write_bytes(blob)
    if update_hash:  # an attacker who also edits the JSON still only reaches the safetensors parser
        _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="sha256|safetensors"):
        load_policy(export_copy)
    assert not marker.exists()


def test_torch_save_file_in_place_of_safetensors_is_refused(export_copy: Path, tmp_path: Path) -> None:
    import torch

    marker = tmp_path / "PWNED"
    torch.save({"x": _Payload(marker)}, export_copy / "policy.safetensors")
    blob = (export_copy / "policy.safetensors").read_bytes()
    _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="safetensors"):
        load_policy(export_copy)
    assert not marker.exists()


@pytest.mark.parametrize("name", ["policy.safetensors", "policy.json"])
def test_truncated_file_is_refused(export_copy: Path, name: str) -> None:
    p = export_copy / name
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(PolicyFileError, match="corrupt|truncated|JSON"):
        load_policy(export_copy)


def test_truncated_safetensors_with_matching_hash_is_refused(export_copy: Path) -> None:
    p = export_copy / "policy.safetensors"
    blob = p.read_bytes()[:-100]
    p.write_bytes(blob)
    _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="safetensors"):
        load_policy(export_copy)


def test_missing_files_and_bad_paths_are_refused(export_copy: Path, tmp_path: Path) -> None:
    with pytest.raises(PolicyFileError, match="missing"):
        load_policy(tmp_path / "nowhere")
    with pytest.raises(PolicyFileError):
        load_policy(tmp_path / "model.zip")
    (export_copy / "policy.safetensors").unlink()
    with pytest.raises(PolicyFileError, match="missing"):
        load_policy(export_copy)


def test_tampered_architecture_is_refused(export_copy: Path) -> None:
    meta = json.loads((export_copy / "policy.json").read_text())
    meta["architecture"]["layer_sizes"] = [25, 16, 8, 1]
    (export_copy / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyFileError, match="tensor"):
        load_policy(export_copy)
    _rewrite_json(export_copy, format="something-else")
    with pytest.raises(PolicyFileError, match="not an"):
        load_policy(export_copy)


def test_policy_for_other_spaces_is_refused(exported: dict[str, Path]) -> None:
    export = exported["ppo"]
    with pytest.raises(PolicyFileError, match="observation space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, n_preview=3))
    with pytest.raises(PolicyFileError, match="action space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, action_mode="rudder_thrust"))
    with pytest.raises(PolicyFileError, match="observation space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, max_distance_m=80.0))  # same shape, other bounds
    assert issubclass(PolicyFileError, ValueError)
