"""The one place that splits seeds between training, validation and evaluation.

* training episodes use seeds in ``[0, VALIDATION_SEED_START)``;
* periodic evaluation during training (EvalCallback) uses ``[VALIDATION_SEED_START,
  TEST_SEED_START)``;
* reported evaluation (``python -m eval``) uses ``TEST_SEED_START + k``.

A vector env reset with seed s uses s .. s + num_envs - 1, so each range is checked whole.
"""

from __future__ import annotations

VALIDATION_SEED_START = 500_000_000
# offset into the validation range for choosing between trained runs (``python -m eval --validation``,
# ``python -m train.check_policy --split validation``): clear of the seeds the training-time EvalCallback
# uses (``validation_seed(0 .. eval_envs)``) to pick each run's best checkpoint
SELECTION_OFFSET = 10_000
TEST_SEED_START = 1_000_000_000
SEED_END = 2**31 - 1


def _check(name: str, seed: int, count: int, lo: int, hi: int) -> int:
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0 or count < 1:
        raise ValueError(f"{name} seed {seed!r} (count {count}) must be a non-negative integer")
    if not (lo <= seed and seed + count <= hi):
        raise ValueError(f"{name} seeds {seed}..{seed + count - 1} must lie in [{lo}, {hi}) "
                         "(see asv_gym.seeds for the split)")
    return seed


def training_seed(seed: int, count: int = 1) -> int:
    """Validate a training seed range ``seed .. seed + count - 1``."""
    return _check("training", seed, count, 0, VALIDATION_SEED_START)


def validation_seed(offset: int = 0, count: int = 1) -> int:
    return _check("validation", VALIDATION_SEED_START + offset, count, VALIDATION_SEED_START, TEST_SEED_START)


def test_seed(offset: int = 0, count: int = 1) -> int:
    return _check("test", TEST_SEED_START + offset, count, TEST_SEED_START, SEED_END)


def test_seeds(n: int, offset: int = 0) -> list[int]:
    """The held-out evaluation seeds ``TEST_SEED_START + offset + k`` for k < n."""
    test_seed(offset, n)
    return [TEST_SEED_START + offset + k for k in range(n)]
