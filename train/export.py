"""``python -m train.export RUN_DIR [--out DIR] [--which best|final|latest]``: export a training run's model.

Picks the run's ``best`` (EvalCallback), ``final`` or ``latest`` (checkpoint) model and its
VecNormalize statistics and writes the pickle-free policy file format of ``asv_gym.policy``
(``policy.safetensors`` + ``policy.json``; ``asv_gym.policy.export.export_policy``). Loading is
``asv_gym.policy.load_policy`` (also ``train.load_policy``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from asv_gym.policy.export import export_policy


def export_run(run_dir: str | Path, out_dir: str | Path | None = None, which: str = "best") -> Path:
    """Export a training run's ``best`` (EvalCallback), ``final`` or ``latest`` (checkpoint) model."""
    from .callbacks import latest_checkpoint
    from .common import custom_objects, make_eval_env
    from .config import ALGOS, load_yaml

    run = Path(run_dir)
    cfg = load_yaml(run / "config.yaml")
    candidates = {"best": (run / "eval" / "best_model.zip", run / "eval" / "best_vecnormalize.npz"),
                  "final": (run / "model.zip", run / "vecnormalize.npz")}
    ck = latest_checkpoint(run / "checkpoints")
    if ck is not None:
        candidates["latest"] = (run / "checkpoints" / ck["model"], run / "checkpoints" / ck.get("vecnormalize", "-"))
    order = [which] + [w for w in ("best", "final", "latest") if w != which]
    for w in order:
        zip_path, vn_path = candidates.get(w, (None, None))
        if zip_path is not None and zip_path.exists():
            break
        if w == which:
            print(f"no {which} model in {run}; trying the others", file=sys.stderr)
    else:
        raise FileNotFoundError(f"{run} holds no model to export")
    model = ALGOS[cfg["algo"]].load(zip_path, device="cpu", custom_objects=custom_objects(cfg))
    vn = None
    if vn_path is not None and vn_path.exists():
        from .callbacks import load_vecnormalize_stats

        vn = make_eval_env({**cfg, "eval_envs": 1, "eval_episodes": 1})
        load_vecnormalize_stats(vn, vn_path)
    out = export_policy(model, vn, out_dir or run / f"export_{w}", cfg, source=str(zip_path))
    print(f"exported {w} model {zip_path} ({model.num_timesteps} steps) -> {out}")
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m train.export", description=__doc__.split("\n")[0])
    p.add_argument("run_dir", help="training run folder (holds config.yaml)")
    p.add_argument("--out", help="output folder (default RUN_DIR/export_<which>)")
    p.add_argument("--which", choices=("best", "final", "latest"), default="best",
                   help="best validation model (default), final model or latest checkpoint")
    args = p.parse_args(argv)
    if not (Path(args.run_dir) / "config.yaml").exists():
        p.error(f"{args.run_dir} is not a training run (no config.yaml)")
    export_run(args.run_dir, args.out, args.which)
    return 0


if __name__ == "__main__":
    sys.exit(main())
