"""Quick held-out check of an exported policy: RMS tracking error on TEST seeds (asv_gym.seeds).

``python -m train.check_policy POLICY [--sea-state 3] [--trajectory line] [--episodes 20] [--split test|validation]``

Choose between candidate policies on ``--split validation`` and report ``test`` numbers only
for the chosen one (the test seeds stay unseen by every choice).

Per episode: RMS of ``info["tracking_error"]`` over its steps (1200 at the defaults, fewer if it
terminates); reported: mean / median / max over episodes, mean return, terminations. The
project's reported evaluation is ``python -m eval``; this is the trainer's own sanity check
(``python -m train.evaluate`` before: renamed so that ``evaluate`` means ``eval.evaluate`` only).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from asv_gym.envs.vector import ASVTrackingVectorEnv
from asv_gym.policy.loader import ExportedPolicy, load_policy
from asv_gym.seeds import SELECTION_OFFSET, test_seeds, validation_seed
from eval.policies import INTERFACE_KEYS, residual_policy


def evaluate_policy_rms(policy: ExportedPolicy | Any, sea_state: Any = 3, trajectory: str = "line",
                        episodes: int = 20, seed_offset: int = 0, split: str = "test",
                        residual: dict[str, Any] | None = None, **env_kwargs: Any) -> dict[str, Any]:
    """Run ``episodes`` test-seed episodes in parallel (one vector env; steps after an episode ends are ignored).

    ``env_kwargs`` must include the policy's interface (``observation_memory``, ...); ``residual``
    (``policy.json``'s) composes the agent with its classical base (``asv_gym.policy.residual``).
    """
    env = ASVTrackingVectorEnv(episodes, sea_state=sea_state, trajectory=trajectory,
                               autoreset_mode=AutoresetMode.NEXT_STEP, **env_kwargs)
    policy.check_env(env) if hasattr(policy, "check_env") else None
    if residual is not None:
        policy = residual_policy(policy, env, residual)
    if split == "test":
        seeds, seed_desc = test_seeds(episodes, seed_offset), f"test_seeds({episodes}, {seed_offset})"
    elif split == "validation":
        first = validation_seed(SELECTION_OFFSET + seed_offset, episodes)
        seeds, seed_desc = [first + k for k in range(episodes)], f"validation {first}..{first + episodes - 1}"
    else:
        raise ValueError(f"split {split!r}; valid: test, validation")
    obs, _ = env.reset(seed=seeds)
    active = np.ones(episodes, dtype=bool)
    sq, n, ret = np.zeros(episodes), np.zeros(episodes), np.zeros(episodes)
    terminated_any = np.zeros(episodes, dtype=bool)
    state, start = None, np.ones(episodes, dtype=bool)
    while active.any():
        act, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start[:] = False
        act = np.where(active[:, None], act, 0.0)
        obs, r, term, trunc, info = env.step(act)
        e = info["tracking_error"]
        sq[active] += e[active] ** 2
        n[active] += 1
        ret[active] += r[active]
        terminated_any |= term & active
        active &= ~(term | trunc)
    env.close()
    rms = np.sqrt(sq / np.maximum(n, 1))
    return {"sea_state": sea_state, "trajectory": trajectory, "episodes": episodes,
            "rms_tracking_error_mean": float(rms.mean()), "rms_tracking_error_median": float(np.median(rms)),
            "rms_tracking_error_max": float(rms.max()), "return_mean": float(ret.mean()),
            "terminated": int(terminated_any.sum()), "seeds": seed_desc}


def build_parser() -> argparse.ArgumentParser:
    from .__main__ import HelpFormatter

    p = argparse.ArgumentParser(prog="python -m train.check_policy", description=__doc__.split("\n")[0],
                                formatter_class=HelpFormatter)
    p.add_argument("policy", help="exported policy folder, policy.json or policy.safetensors")
    p.add_argument("--sea-state", default="3", help="sea state: WMO code 0-6, paper or paper_consistent (default: 3)")
    p.add_argument("--trajectory", nargs="+", default=["line"],
                   help="trajectories, one evaluation each (default: line)")
    p.add_argument("--episodes", type=int, default=20, help="episodes per trajectory, run in parallel (default: 20)")
    p.add_argument("--split", choices=("test", "validation"), default="test",
                   help="seed split: test (report numbers) or validation (choose between policies) (default: test)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not 1 <= args.episodes <= 10_000:
        parser.error(f"--episodes {args.episodes} must be in [1, 10000]")
    sea: Any = int(args.sea_state) if args.sea_state.isdigit() else args.sea_state
    try:  # a missing or bad policy folder, sea state, trajectory or count: exit 2 with the reason
        policy = load_policy(args.policy)
        trained = policy.meta.get("env_kwargs") or {}
        iface = {k: trained[k] for k in INTERFACE_KEYS if k in trained}
        for traj in args.trajectory:
            print(json.dumps(evaluate_policy_rms(policy, sea, traj, args.episodes, split=args.split,
                                                 residual=policy.meta.get("residual"), **iface)))
    except (ValueError, TypeError) as e:  # PolicyFileError is a ValueError
        parser.error(str(e))
    return 0


if __name__ == "__main__":
    sys.exit(main())
