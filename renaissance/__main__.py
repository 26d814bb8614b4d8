"""Command line: ``python -m renaissance {fuse,sweep} ...`` (``--help`` on each)."""
from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m renaissance", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    sw = sub.add_parser("sweep", help="run (or resume) a task's full protocol; finished jobs are skipped")
    sw.add_argument("task", choices=["reacher"])
    sw.add_argument("--scale", default=None, help="smoke or full (default: $RENAISSANCE_SCALE or full)")
    sw.add_argument("--workers", type=int, default=2, help="parallel jobs (default 2: both cores)")

    mf = sub.add_parser("manifest", help="write (or --check) MANIFEST.json of a results directory")
    mf.add_argument("root")
    mf.add_argument("--check", action="store_true", help="verify instead of writing")

    fu = sub.add_parser("fuse", help="fuse SB3 PPO zips into one PPO zip")
    fu.add_argument("parents", nargs="+", help="two or more SB3 PPO model zips")
    fu.add_argument("--method", choices=["ot", "average"], default="ot")
    fu.add_argument("--weights", type=float, nargs="+", help="one non-negative weight per parent, summing to 1")
    fu.add_argument("--vecnormalize", nargs="+", help="the parents' VecNormalize pickles, in the same order")
    fu.add_argument("--out", required=True, help="fused model zip to write (never overwritten without --force)")
    fu.add_argument("--out-vecnormalize", help="where to write the merged VecNormalize pickle")
    fu.add_argument("--actor-only", action="store_true",
                    help="the paper author's variant: fuse only the actor's weight matrices into a fresh PPO")
    fu.add_argument("--force", action="store_true", help="overwrite existing output files")

    args = parser.parse_args(argv)
    if args.command == "fuse":
        try:
            return fuse_command(args)
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    if args.command == "manifest":
        from .cache import verify_manifest, write_manifest

        if args.check:
            problems = verify_manifest(args.root)
            print("\n".join(problems) or f"{args.root}: every file matches its manifest")
            return 1 if problems else 0
        print(f"wrote {write_manifest(args.root)}")
        return 0
    if args.command == "sweep":
        from . import experiment, tasks
        from .scale import get_scale

        scale = args.scale or get_scale()
        config = tasks.for_scale({"reacher": tasks.ReacherConfig}[args.task](), scale)
        results = experiment.run_sweep(config, scale, max_workers=args.workers)
        print(f"{args.task} ({scale}): {len(results)}/{len(config.seeds)} seeds complete")
    return 0


def fuse_command(args: argparse.Namespace) -> int:
    import pickle
    from pathlib import Path

    from .policies import ObsStats, actor_layers, critic_layers, fuse_policies, load_ppo_zip

    out = Path(args.out)
    outs = [out] + ([Path(args.out_vecnormalize)] if args.out_vecnormalize else [])
    for o in outs:
        if o.exists() and not args.force:
            raise ValueError(f"{o} exists; pass --force to overwrite it")
    if args.vecnormalize and not args.out_vecnormalize:
        raise ValueError("--vecnormalize needs --out-vecnormalize (the fused model reads merged statistics)")
    if args.out_vecnormalize and not args.vecnormalize:
        raise ValueError("--out-vecnormalize needs the parents' --vecnormalize files")
    models = [load_ppo_zip(p) for p in args.parents]
    normalizers = None
    if args.vecnormalize:
        normalizers = []
        for p in args.vecnormalize:
            try:
                with open(p, "rb") as f:
                    normalizers.append(pickle.load(f))
            except (OSError, pickle.UnpicklingError, EOFError, AttributeError) as e:
                raise ValueError(f"{p}: not a VecNormalize pickle ({e})") from e
            ObsStats.of(normalizers[-1])  # clear error if it is not one
    fused, stats = fuse_policies(models, method=args.method, weights=args.weights, normalizers=normalizers,
                                 actor_only=args.actor_only)
    out.parent.mkdir(parents=True, exist_ok=True)
    fused.save(out)
    shapes = lambda layers: " -> ".join(str(tuple(w.shape)) for w, _ in layers)  # noqa: E731
    print(f"fused {len(models)} PPO parents with method={args.method}"
          f"{' (actor weights only, fresh PPO)' if args.actor_only else ''}, weights={args.weights or 'uniform'}")
    for p in args.parents:
        print(f"  parent: {p}")
    print(f"  actor : {shapes(actor_layers(fused))}")
    print(f"  critic: {shapes(critic_layers(fused))}")
    print(f"  log_std: {'averaged' if not args.actor_only else 'fresh'} -> {fused.policy.log_std.detach().numpy().round(3)}")
    print(f"wrote {out}")
    if stats is not None:
        merged = normalizers[0]
        merged.obs_rms.mean, merged.obs_rms.var, merged.obs_rms.count = stats.mean, stats.var, stats.count
        # An unpickled VecNormalize lacks what its __getstate__ drops; restore placeholders so that
        # it pickles again exactly as VecNormalize.save writes it.
        for attr, value in (("venv", None), ("class_attributes", {}), ("returns", None)):
            merged.__dict__.setdefault(attr, value)  # not hasattr: VecEnvWrapper forwards to venv
        with open(args.out_vecnormalize, "wb") as f:
            pickle.dump(merged, f)
        print(f"wrote {args.out_vecnormalize} (observation statistics pooled over {stats.count:.0f} samples)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
