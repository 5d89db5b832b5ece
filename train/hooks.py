"""Optional hook on the trainer's validation evaluations (used by ``train.tune`` for pruning).

``train.trainer.train(..., eval_hook=f)`` calls ``f(num_timesteps, mean_validation_rms_m)``
after every validation evaluation; ``f`` returning ``False`` stops training there (the run
is then finished and exported as usual, at fewer than ``n_timesteps`` steps).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from .callbacks import ValidationEvalCallback

EvalHook = Callable[[int, float], bool]


class EvalHookCallback(BaseCallback):
    """Calls ``hook`` once per new entry of ``eval_cb``'s history.

    Placed after ``eval_cb`` in the same ``CallbackList``: on the step where the validation
    evaluation ran, its history has grown by one, and the hook sees the new mean RMS.
    """

    def __init__(self, eval_cb: ValidationEvalCallback, hook: EvalHook) -> None:
        super().__init__()
        self.eval_cb = eval_cb
        self.hook = hook
        self._seen = 0

    def _init_callback(self) -> None:
        self._seen = len(self.eval_cb.evaluations_timesteps)  # a resumed run's earlier evaluations are not re-sent

    def _on_step(self) -> bool:
        n = len(self.eval_cb.evaluations_timesteps)
        if n == self._seen:
            return True
        self._seen = n
        rms = self.eval_cb.evaluations_rms[-1]
        value = float(np.mean(rms)) if rms else float("nan")
        return bool(self.hook(int(self.eval_cb.evaluations_timesteps[-1]), value))
