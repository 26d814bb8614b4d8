"""Command line: ``python -m renaissance {fuse,sweep,confirm,runs,costs,bench,manifest} ...`` (``--help`` on each).

Every error is one line on stderr naming the file (or argument) and the problem, with exit
status 2; nothing is written unless everything checked out.

Length: one parser and one short function per subcommand, each a few calls into the package;
splitting the commands apart would scatter one ``--help``.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

DESCRIPTION = ("Optimal-transport policy fusion (Renaissance Robot): fuse SB3 policies, run a task's sweep, "
               "list the runs on disk, benchmark the trainers, write or check a results manifest. `python -m renaissance COMMAND --help` "
               "tells more.")


def build_parser() -> argparse.ArgumentParser:
    from renaissance.paper.configs import PUBLISHED_ENV_KWARGS, PUBLISHED_FIELDS
    from renaissance.paper.sections import SECTIONS
    from renaissance.rl.taskconfig import ONE_SHOT_VARIANTS
    from renaissance.rl.tasks import TASKS

    parser = argparse.ArgumentParser(prog="python -m renaissance", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)

    sw = sub.add_parser("sweep", help="run (or resume) a task's full protocol; finished jobs are skipped")
    sw.add_argument("task", nargs="?", choices=sorted(TASKS), help="one of the paper's sections (or give --config)")
    sw.add_argument("--config", metavar="MODULE:ATTR",
                    help="your own task: a TaskConfig (or a function making one) in an importable module")
    sw.add_argument("--scale", default=None, help="smoke or full (default: $RENAISSANCE_SCALE or full)")
    sw.add_argument("--workers", type=int, default=2,
                    help="parallel jobs (default 2: both cores); with --dask local, the number of worker processes")
    sw.add_argument("--trainer", choices=["sb3", "population"], default=None,
                    help="sb3: SB3's loop, one job per process; population: the pending parents, then the pending "
                         "arms, trained in lockstep populations split over the workers (the same PPO, several times "
                         "faster; results go under their own cache key). Default: the task config's (sb3 for "
                         "reacher's own protocol, population otherwise)")
    sw.add_argument("--protocol", choices=["ours", "published"], default="ours",
                    help="ours (default), or published: the paper's own protocol as reconstructed from the "
                         "author's notebook and the printed numbers (renaissance.paper.configs.as_published)")
    sw.add_argument("--only", action="append", default=None, metavar="DIFFERENCE",
                    help="with --protocol published: take only this of the paper's differences, ours for the rest "
                         "(repeatable; under its own cache key), to isolate which one moves a result: "
                         f"{', '.join(PUBLISHED_FIELDS)}, and the env keywords "
                         + "; ".join(f"{t}: {', '.join(k for k, _ in kw)}" for t, kw in PUBLISHED_ENV_KWARGS.items()))
    sw.add_argument("--extra-arm", action="append", default=[], metavar="VARIANT", choices=sorted(ONE_SHOT_VARIANTS),
                    help="also retrain an arm that starts from this one-shot fusion (beyond the paper; repeatable; "
                         f"one of: {', '.join(sorted(ONE_SHOT_VARIANTS))}). The five arms' finished jobs are reused")
    sw.add_argument("--parents-only", action="store_true",
                    help="train only the parents (Table IV): a look at a variant's parents before spending the arms' "
                         "compute; a later run without it trains the arms from them")
    sw.add_argument("--max-population", type=int, default=None, metavar="K",
                    help="the largest population unit (default: none; see sweep_units)")
    sw.add_argument("--dask", metavar="ADDRESS",
                    help="run the jobs on a Dask cluster: a scheduler's address (tcp://host:8786), or 'local' to "
                         "start a LocalCluster of --workers processes on this machine. Workers need this package "
                         "installed, not the results folder: only this process reads and writes the cache")

    co = sub.add_parser("confirm", help="run (or resume) the pre-registered confirmatory seeds of a section "
                        "(data/preregistration/plan.json)")
    co.add_argument("section", choices=list(SECTIONS), help="a section of the plan")
    co.add_argument("--protocol", choices=["ours", "published"], default="ours")
    co.add_argument("--workers", type=int, default=2, help="worker processes for an RL section (default 2)")
    co.add_argument("--max-population", type=int, default=16, metavar="K",
                    help="the largest population unit (default 16, what tools/confirm_all.sh runs: a kill loses "
                         "only the rollouts since a unit's last checkpoint, about a minute of a 13-agent locomotion "
                         "unit; the cap bounds a unit's memory, checkpoint and those minutes; larger units run faster)")

    be = sub.add_parser("bench", help="steps/s of the simulator, SB3's PPO and the project's PPO, interleaved")
    be.add_argument("task", choices=sorted(TASKS))
    be.add_argument("--steps", type=int, default=16_384, help="steps per row (a multiple of n_steps=2048)")
    be.add_argument("--seed", type=int, default=0)
    be.add_argument("--json", metavar="FILE", help="also write the report as JSON")
    be.add_argument("--population", type=int, nargs="*", default=[1, 5, 10, 25], metavar="K",
                    help="population trainer rows, K agents each (default: 1 5 10 25; none: skip them)")
    be.add_argument("--stock-population", type=int, nargs="*", default=[5], metavar="K",
                    help="population rows whose envs run the stock simulator calls (default: 5, the sweeps' "
                         "old units; none: skip them)")
    be.add_argument("--separate-population", type=int, nargs="*", default=[25], metavar="K",
                    help="population rows whose agents' envs step one by one, not ahead together (default: 25, "
                         "the units before envs._lockstep; none: skip them)")

    sub.add_parser("runs", help="list every sweep folder on disk: the paper's results and your own runs")
    cs = sub.add_parser("costs", help="the paper's compute from the sweeps' recorded unit times (renaissance.paper.costs)")
    cs.add_argument("--bench", nargs="*", default=[], metavar="JSON",
                    help="bench reports (bench --json) of one run: a task whose envs step ahead together has the "
                         "speedup of its population_k25 row over population_k25_separate (others 1); its rates are "
                         "the population_k10 row and, for SB3's loop, the project row")
    cs.add_argument("--workers", type=int, default=2)
    mf = sub.add_parser("manifest", help="write (or --check) MANIFEST.json of a results directory")
    mf.add_argument("root")
    mf.add_argument("--check", action="store_true", help="verify instead of writing")

    fu = sub.add_parser("fuse", help="fuse SB3 PPO zips into one PPO zip")
    fu.add_argument("parents", nargs="+", help="two or more SB3 PPO model zips (MlpPolicy or MultiInputPolicy)")
    fu.add_argument("--method", choices=["ot", "average"], default="ot",
                    help="ot (default): align each layer's neurons to the first parent's by exact optimal "
                         "transport, then average; average: naive weight averaging, no alignment")
    fu.add_argument("--weights", type=float, nargs="+", help="one non-negative weight per parent, summing to 1")
    fu.add_argument("--vecnormalize", nargs="+", metavar="PKL",
                    help="the parents' VecNormalize pickles (VecNormalize.save), in the same order")
    fu.add_argument("--out", required=True,
                    help="fused model zip to write ('.zip' is appended to a name without a suffix, as SB3 does); "
                         "its folder must exist; never overwritten without --force")
    fu.add_argument("--out-vecnormalize", metavar="PKL",
                    help="where to write the merged VecNormalize pickle (needed with --vecnormalize); "
                         "its folder must exist")
    fu.add_argument("--actor-only", action="store_true",
                    help="the paper author's variant: fuse only the actor's weight matrices into a fresh PPO")
    fu.add_argument("--force", action="store_true", help="overwrite existing output files")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "fuse":
            return fuse_command(args)
        if args.command == "manifest":
            return manifest_command(args)
        if args.command == "sweep":
            return sweep_command(args)
        if args.command == "bench":
            return bench_command(args)
        if args.command == "confirm":
            return confirm_command(args)
        if args.command == "runs":
            return runs_command(args)
        if args.command == "costs":
            return costs_command(args)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: every finished job is cached, and population units keep their last checkpoint; "
              "run the same command again to resume", file=sys.stderr)
        return 2
    return 0


def manifest_command(args: argparse.Namespace) -> int:
    from renaissance.sweeps.cache import verify_manifest, write_manifest

    root = Path(args.root)
    if not root.is_dir():
        raise ValueError(f"{root}: no such directory")
    if args.check:
        if not (root / "MANIFEST.json").is_file():
            raise ValueError(f"{root}: no MANIFEST.json to check against")
        problems = verify_manifest(root)
        print("\n".join(problems) or f"{root}: every file matches its manifest")
        return 1 if problems else 0
    print(f"wrote {write_manifest(root)}")
    return 0


def sweep_command(args: argparse.Namespace) -> int:
    from renaissance.paper import configs
    from renaissance.rl import tasks
    from renaissance.rl.taskconfig import ONE_SHOT
    from renaissance.sweeps import executors, jobs, sweep, units
    from renaissance.sweeps.scale import get_scale

    scale = args.scale or get_scale()
    if (args.task is None) == (args.config is None):
        raise ValueError("give a task name or --config module:attr (one of them)")
    task = tasks.load_config(args.config) if args.config else args.task
    config = configs.section_config(task, scale, trainer=args.trainer, protocol=args.protocol, only=args.only)
    args.task = config.name
    if args.extra_arm:
        config = dataclasses.replace(config, extra_arms=tuple(ONE_SHOT + v for v in dict.fromkeys(args.extra_arm)))
    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")

    def log(line: str) -> None:  # one line per finished unit: what a background run's log file shows
        print(line, flush=True)

    print(units.cost_estimate(config, scale, args.workers, args.parents_only), flush=True)  # full is the default: its cost
    try:
        if args.dask:
            with executors.dask_executor(args.dask, n_workers=args.workers) as (executor, threads):
                print(f"Dask: {args.dask}, {threads} worker threads")
                results = sweep.run_sweep(config, scale, executor=executor, max_workers=threads, log=log,
                                          parents_only=args.parents_only, max_population=args.max_population)
        else:
            results = sweep.run_sweep(config, scale, max_workers=args.workers, log=log,
                                      parents_only=args.parents_only, max_population=args.max_population)
    except sweep.SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # how much is kept, counted
        print(units.kept(config, scale, args.parents_only), file=sys.stderr)
        return 2
    what = "seeds with both parents" if args.parents_only else "seeds complete"
    print(f"{args.task} ({scale}): {len(results)}/{len(config.seeds)} {what}, in {jobs.sweep_dir(config, scale)}")
    return 0


def confirm_command(args: argparse.Namespace) -> int:
    """The plan's seeds of one section under one protocol, at full scale: trained where missing
    (resumable like any sweep), then a line saying how many of them are finished."""
    from renaissance.paper import preregistration, sections
    from renaissance.sweeps import sweep

    section = sections.section(args.section)
    seeds = preregistration.planned_seeds(preregistration.read(), section.title, args.protocol)
    config = dataclasses.replace(section.config("full", args.protocol), seeds=tuple(seeds))
    print(f"{section.title}, {args.protocol}: the plan's seeds {seeds[0]}-{seeds[-1]} ({len(seeds)})", flush=True)
    options = {"max_workers": args.workers, "log": lambda line: print(line, flush=True),
               "max_population": args.max_population} if section.rl else {}
    try:
        results = section.train_or_read(config, "full", **options)
    except sweep.SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{section.title}, {args.protocol}: {len(results)} of {len(seeds)} planned seeds finished")
    return 0


def runs_command(args: argparse.Namespace) -> int:
    from renaissance.sweeps import cache
    from renaissance.sweeps.listing import list_sweeps

    runs = list_sweeps()
    if not runs:
        print(f"no sweep folders under {cache.results_dir()} or {cache.runs_dir()}")
        return 0
    width = max(len(r["task"]) for r in runs)
    for r in runs:
        seeds = f"{r['seeds complete']} seed{'' if r['seeds complete'] == 1 else 's'} complete"
        jobs = f"{r['jobs finished']} job{'' if r['jobs finished'] == 1 else 's'} finished"
        print(f"{r['task']:<{width}}  {r['scale']:<5}  {r['key']}  {seeds}, {jobs}  ({r['protocol']})  "
              f"{cache.shown_path(r['folder'])}")
    return 0


def costs_command(args: argparse.Namespace) -> int:
    import json

    from renaissance.paper import configs, costs
    from renaissance.sweeps import cache

    speedups, rates = {}, {}
    for path in args.bench:
        try:
            report = json.loads(Path(path).read_text())
            rows = report["ppo_steps_per_second"]
        except (OSError, ValueError, KeyError) as e:
            raise ValueError(f"--bench {path}: not a bench report ({e})") from None
        if report.get("steps_ahead_together") and "population_k25" in rows and "population_k25_separate" in rows:
            speedups[report["task"]] = rows["population_k25"] / rows["population_k25_separate"]
        if "population_k10" in rows:
            rates[report["task"]] = {"population": rows["population_k10"], "sb3": rows["project"]}
    every_task = set(configs.SECTION_TITLES.values()) <= set(rates)  # a bench rate for each section, or none used
    table = costs.estimate(speedups, rates if every_task else None, workers=args.workers)
    print(table.round(2).to_string(index=False))
    if "fresh / bench" in table:
        print(costs.hours_left(table))
    if (costs.RUN_LOGS / "log").exists():
        print(f"\nthe confirmatory run's sweeps, from its logs ({cache.shown_path(costs.RUN_LOGS)}):")
        print(costs.wall_times().to_string(index=False))
    return 0


def bench_command(args: argparse.Namespace) -> int:
    from renaissance.paper import configs
    from renaissance.rl import bench

    if args.json:
        _check_out_folder(Path(args.json), "--json")
    report = bench.run_bench(configs.section_config(args.task, "full"), steps=args.steps, seed=args.seed,
                             populations=tuple(args.population), stock_populations=tuple(args.stock_population),
                             separate_populations=tuple(args.separate_population))
    print(bench.format_bench(report))
    if args.json:
        bench.write_report(report, args.json)
        print(f"wrote {args.json}")
    return 0


# ---------------------------------------------------------------------------
# fuse
# ---------------------------------------------------------------------------

def _check_out_folder(path: Path, flag: str) -> None:
    if not path.parent.is_dir():
        raise ValueError(f"{path}: folder {path.parent} does not exist ({flag} does not create folders)")


def _model_out_path(out: str) -> Path:
    p = Path(out)
    return p if p.suffix else p.with_name(p.name + ".zip")  # SB3's save appends .zip the same way


def _load_vecnormalize(path: str, model, name: str):
    import pickle

    from stable_baselines3.common.vec_env import VecNormalize

    from renaissance.fusion.observations import ObsStats

    if not Path(path).is_file():
        raise ValueError(f"{path}: no such file")
    try:
        with open(path, "rb") as f:
            obj = pickle.load(f)
    except Exception as e:  # unpickling raises nearly anything on a foreign file
        raise ValueError(f"{path}: not a VecNormalize pickle ({type(e).__name__} while unpickling)") from None
    if not isinstance(obj, VecNormalize):
        raise ValueError(f"{path}: not a VecNormalize pickle (it holds a {type(obj).__name__})")
    ObsStats.of(obj, path).check(f"{path} (statistics of {name})", model.observation_space)
    return obj


def fuse_command(args: argparse.Namespace) -> int:
    import io
    import pickle

    import torch

    from renaissance.fusion.observations import merge_stats
    from renaissance.fusion.policies import actor_layers, critic_layers, fuse_policies, load_ppo_zip
    from renaissance.sweeps import cache

    # 1. the arguments, and every output path, before reading any file
    if len(args.parents) < 2:
        raise ValueError(f"fuse needs at least two parent zips, got {len(args.parents)}")
    if args.weights is not None and len(args.weights) != len(args.parents):
        raise ValueError(f"--weights: got {len(args.weights)} weights for {len(args.parents)} parents")
    if args.vecnormalize and not args.out_vecnormalize:
        raise ValueError("--vecnormalize needs --out-vecnormalize (the fused model reads merged statistics)")
    if args.out_vecnormalize and not args.vecnormalize:
        raise ValueError("--out-vecnormalize needs the parents' --vecnormalize files")
    if args.vecnormalize and len(args.vecnormalize) != len(args.parents):
        raise ValueError(f"--vecnormalize: got {len(args.vecnormalize)} pickles for {len(args.parents)} parents")
    outs = {"--out": _model_out_path(args.out)}
    if args.out_vecnormalize:
        outs["--out-vecnormalize"] = Path(args.out_vecnormalize)
    inputs = {Path(p).resolve(): p for p in list(args.parents) + list(args.vecnormalize or [])}
    if len(outs) == 2 and outs["--out"].resolve() == outs["--out-vecnormalize"].resolve():
        raise ValueError(f"{outs['--out']}: --out and --out-vecnormalize are the same file")
    for flag, o in outs.items():
        if o.resolve() in inputs:
            raise ValueError(f"{o}: {flag} would overwrite an input file")
        _check_out_folder(o, flag)
        if o.is_dir():
            raise ValueError(f"{o}: {flag} is a folder, not a file")
        if o.exists() and not args.force:
            raise ValueError(f"{o}: exists; pass --force to overwrite it")

    # 2. every input, each error naming its file
    models = [load_ppo_zip(p) for p in args.parents]
    normalizers = None
    if args.vecnormalize:
        normalizers = [_load_vecnormalize(v, m, p) for v, m, p in zip(args.vecnormalize, models, args.parents)]

    # 3. fuse (its checks name the parent files), then serialise everything in memory
    fused = fuse_policies(models, method=args.method, weights=args.weights, normalizers=normalizers,
                          actor_only=args.actor_only, names=list(args.parents))
    if not all(torch.isfinite(p).all() for p in fused.policy.parameters()):
        raise ValueError(f"{outs['--out']}: the fused parameters are not finite; nothing written")
    buf = io.BytesIO()
    fused.save(buf)
    payload = {outs["--out"]: buf.getvalue()}
    stats = None
    if normalizers is not None:
        stats = merge_stats(normalizers)
        merged = stats.apply_to(normalizers[0])
        # An unpickled VecNormalize lacks what its __getstate__ drops; restore placeholders so that
        # it pickles again exactly as VecNormalize.save writes it.
        for attr, value in (("venv", None), ("class_attributes", {}), ("returns", None)):
            merged.__dict__.setdefault(attr, value)  # not hasattr: VecEnvWrapper forwards to venv
        payload[outs["--out-vecnormalize"]] = pickle.dumps(merged)

    # 4. write: each file to a temporary name beside it, renamed into place at the end
    try:
        cache.atomic_write_files(payload)
    except OSError as e:
        raise ValueError(f"{e.filename or outs['--out']}: cannot write ({e.strerror or e})") from None

    shapes = lambda layers: " -> ".join(str(tuple(w.shape)) for w, _ in layers)  # noqa: E731
    print(f"fused {len(models)} PPO parents with method={args.method}"
          f"{' (actor weights only, fresh PPO)' if args.actor_only else ''}, weights={args.weights or 'uniform'}")
    for p in args.parents:
        print(f"  parent: {p}")
    print(f"  actor : {shapes(actor_layers(fused))}")
    print(f"  critic: {shapes(critic_layers(fused))}")
    print(f"  log_std: {'averaged' if not args.actor_only else 'fresh'} -> {fused.policy.log_std.detach().numpy().round(3)}")
    print(f"wrote {outs['--out']}")
    if stats is not None:
        print(f"wrote {outs['--out-vecnormalize']} (observation statistics pooled over {stats.count:.0f} samples)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
