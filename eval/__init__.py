"""Evaluation of ASVTracking-v1 or -v2 policies on held-out seeds: ``python -m eval`` / ``asv-eval``.

* ``eval.metrics``: per-episode metrics and bootstrap statistics (pure functions on arrays);
* ``eval.rollout``: vectorised rollouts in the native vector env;
* ``eval.policies``: baselines, shipped agents and exported policy folders;
* ``eval.evaluate``: the paired evaluation over sea states and trajectories;
* ``eval.report``: results.json, figures, report.md and a self-contained report.html.
"""

from .evaluate import Evaluation, evaluate
from .policies import PolicyError, PolicySpec, resolve_policy
from .report import write_report
from .rollout import Rollout, make_env, run_episodes

__all__ = ["evaluate", "Evaluation", "PolicySpec", "PolicyError", "resolve_policy", "write_report", "Rollout",
           "make_env", "run_episodes"]
