"""Evaluation of ASVTracking-v1 or -v2 policies on held-out seeds: ``python -m eval`` / ``asv-eval``.

* ``eval.metrics``: per-episode metrics and bootstrap statistics (pure functions on arrays);
* ``eval.rollout``: vectorised rollouts in the native vector env;
* ``eval.policies``: baselines, shipped agents and exported policy folders;
* ``eval.evaluate``: the paired evaluation over sea states and trajectories;
* ``eval.report``: results.json, figures, report.md and a self-contained report.html.
"""

from typing import Any

from .evaluate import Evaluation, evaluate
from .policies import PolicyError, PolicySpec, resolve_policy
from .rollout import Rollout, make_env, run_episodes


def __getattr__(name: str) -> Any:
    # write_report on first use (PEP 562): eval.report imports matplotlib (~1.6 s), which an evaluation
    # worker process (eval.jobs) and a metrics-only user never need
    if name == "write_report":
        from .report import write_report

        return write_report
    raise AttributeError(f"module 'eval' has no attribute {name!r}")

__all__ = ["evaluate", "Evaluation", "PolicySpec", "PolicyError", "resolve_policy", "write_report", "Rollout",
           "make_env", "run_episodes"]
