"""Every sweep folder on disk, the paper's results and one's own runs, as ``python -m renaissance runs`` lists them."""
from __future__ import annotations

from typing import Any

from renaissance.rl import taskconfig
from renaissance.sweeps import cache


def list_sweeps() -> list[dict[str, Any]]:
    """Every sweep folder on disk (the paper's results and one's own runs): task, scale, key,
    seeds with every job finished, jobs finished, the folder, and the config class when a
    ``config.json`` says it."""
    out = []
    for root in dict.fromkeys((cache.results_dir(), cache.runs_dir())):
        for d in sorted(root.glob("*/*/*/")):
            if not d.is_dir() or not any(d.glob("seed*")):
                continue
            seeds = sorted(d.glob("seed*"))
            config = cache.read_json(d / "config.json") if (d / "config.json").exists() else {}
            fields = config.get("config", {})
            # a seed's jobs: N parents, then arms_of's new, fused, N originals, naive averaging and extras
            n_parents = len(fields.get("parent_kwargs", ()))
            per_seed = 2 * n_parents + 3 + len(fields.get("extra_arms", ()))
            finished = {s: sum((j / "result.json").exists() for j in s.iterdir() if j.is_dir()) for s in seeds}
            # MNIST keeps a seed's whole run in one result.json: one job a seed
            whole = {s for s in seeds if (s / "result.json").exists()}
            complete = [s for s in seeds if s in whole or finished[s] >= per_seed]
            differs = [f"{k}={fields[k]}" for k, default in taskconfig.PROTOCOL_DEFAULTS.items()
                       if k in fields and fields[k] != default]
            what = ("as published" if len(differs) == len(taskconfig.PROTOCOL_DEFAULTS) else
                    ", ".join(differs) if differs else "ours") if fields else "—"
            if fields.get("trainer") and fields["trainer"] != "sb3":
                what += f"; trainer {fields['trainer']}"
            out.append({"task": d.parent.parent.name, "scale": d.parent.name, "key": d.name,
                        "seeds complete": len(complete), "jobs finished": sum(finished.values()) + len(whole),
                        "config": config.get("class", "—"), "protocol": what, "folder": str(d)})
    return out


__all__ = ["list_sweeps"]
