"""Tables and figures shared by the notebooks: mean +- spread, learning-curve bands, confusion matrices."""
from __future__ import annotations

import re
import warnings
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns
from scipy import stats

from .verdicts import bimodal


def mean_std(values: Sequence[float], scale: float = 1.0, digits: int = 2) -> str:
    """``"m ± s"`` over seeds (sample std, ddof=1; just ``m`` for one value)."""
    v = np.asarray(values, dtype=float) * scale
    if len(v) == 1:
        return f"{v[0]:.{digits}f}"
    return f"{v.mean():.{digits}f} ± {v.std(ddof=1):.{digits}f}"


class FullTable:
    """A ``pandas.DataFrame`` shown whole: no cell cut at pandas' 50 characters, in HTML (JupyterLab,
    nbconvert) and in plain text (a terminal, a text output) alike. ``.frame`` is the frame."""

    def __init__(self, frame: "pd.DataFrame", caption: str = ""):
        self.frame = frame
        self.caption = caption
        """Markdown shown above the table (a claims table's legend)"""

    def _repr_html_(self) -> str:
        head = ""
        if self.caption:
            import html

            items = "".join(f"<li>{html.escape(line.lstrip('- ')).replace('**', '')}</li>"
                            for line in self.caption.splitlines() if line.strip())
            head = f"<ul>{items}</ul>"
        return head + self.frame.to_html(index=False, na_rep="—")

    def __repr__(self) -> str:
        """One block per row, a line per column: long cells read whole without a padded grid."""
        if not len(self.frame):
            return "(no rows)"
        blocks = [self.caption.replace("**", "")] if self.caption else []
        for _, row in self.frame.iterrows():
            blocks.append("\n".join(f"{col}: {'—' if v is None or v != v else v}" for col, v in row.items()))
        return "\n\n".join(blocks)

    def __len__(self) -> int:
        return len(self.frame)


ARM_COLORS = dict(zip(("new", "fused", "original 1", "original 2", "naive averaging"),
                      sns.color_palette("colorblind", 5)))
"""each arm's colour in every notebook; MNIST's retrained parents take their RL counterparts'"""
ARM_COLORS |= {"original 0s": ARM_COLORS["original 1"], "original 1s": ARM_COLORS["original 2"]}


def arm_colors(arms: Sequence[str]) -> dict[str, tuple]:
    """``ARM_COLORS`` for the arms it names; any other name (a user's arm, "SB3 loop") takes the
    palette's next colours, in order, so two figures with the same names agree."""
    spare = iter(sns.color_palette("colorblind", 10)[5:] + sns.color_palette("dark", 10))
    return {a: ARM_COLORS[a] if a in ARM_COLORS else next(spare) for a in arms}


def plot_bands(ax: plt.Axes, x: np.ndarray, runs: Mapping[str, np.ndarray], ylabel: str,
               xlabel: str, ours: Sequence[str] = (), threshold: float | None = None,
               threshold_label: str = "the paper's threshold") -> None:
    """One line per arm: mean over seeds with a 95 % t band (mean ± t(0.975, n - 1) s.e., n the seeds
    with an episode ending in the window: at 5 seeds the quantile is 2.78, not 1.96), clipped to the
    seeds' own range; where the seeds' final values split in two (``verdicts.bimodal``), each seed's
    curve is drawn faint behind the mean, which is then no run's.

    ``runs[arm]`` has shape ``(n_seeds, len(x))``; arms named in ``ours`` (not in the paper)
    are drawn dashed and labelled "(ours)". ``threshold``: a dotted line, named in the legend.
    Lines added to ``ax`` after this call reach the legend with ``ax.legend()``.
    """
    colors = arm_colors(list(runs))
    for arm, y in runs.items():
        y = np.asarray(y, dtype=float)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # windows where no episode ended: NaN, not drawn
            m = np.nanmean(y, axis=0)
            n = np.sum(np.isfinite(y), axis=0)
            se = np.nanstd(y, axis=0, ddof=1) / np.sqrt(n) if len(y) > 1 else None
            half = None if se is None else stats.t.ppf(0.975, np.maximum(n - 1, 1)) * np.where(n > 1, se, np.nan)
        label = f"{arm} (ours)" if arm in ours else arm
        ax.plot(x, m, color=colors[arm], ls="--" if arm in ours else "-", label=label)
        if half is not None:
            # clipped to the seeds' own range: a band for the mean beyond every run (above a reward's
            # maximum, say, where seeds split into two modes) says nothing about them
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = np.nanmin(y, axis=0), np.nanmax(y, axis=0)
            ax.fill_between(x, np.maximum(m - half, lo), np.minimum(m + half, hi), color=colors[arm], alpha=0.2, lw=0)
            ends = [row[np.isfinite(row)][-1] for row in y if np.isfinite(row).any()]
            if bimodal(ends) is not None:  # seeds split in two: the mean line is no run's, so draw each, faint
                for run in y:
                    ax.plot(x, run, color=colors[arm], lw=0.6, alpha=0.35)
    if threshold is not None:
        ax.axhline(threshold, color="grey", lw=0.8, ls=":", label=f"{threshold_label} ({threshold:g})")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if np.nanmax(np.abs(x)) >= 10_000:  # timesteps: 100k, not 100000
        ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v / 1000:.0f}k"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def plot_confusion(ax: plt.Axes, matrix: np.ndarray, labels: Sequence[str] = ("yes", "no"),
                   title: str = "") -> None:
    """Heatmap of a normalised confusion matrix (rows: true label, columns: predicted)."""
    sns.heatmap(np.asarray(matrix), annot=True, fmt=".3f", cmap="Blues", vmin=0, vmax=1, cbar=False,
                xticklabels=labels, yticklabels=labels, ax=ax)
    ax.set_xlabel("predicted label")
    ax.set_ylabel("true label")
    ax.set_title(title)


def plot_predictions(images: np.ndarray, y_true: np.ndarray, y_pred: np.ndarray, yes: int = 1,
                     ncols: int = 10) -> plt.Figure:
    """Grid of images titled with the prediction; false negatives (true yes, predicted no) in red."""
    n = len(images)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(1.1 * ncols, 1.3 * nrows))
    for ax in np.ravel(axes):
        ax.axis("off")
    for ax, img, t, p in zip(np.ravel(axes), images, y_true, y_pred):
        fn = t == yes and p != yes
        ax.imshow(img, cmap="gray_r")
        ax.set_title("yes" if p == yes else "no", color="red" if fn else "black", fontsize=9,
                     fontweight="bold" if fn else "normal")
    fig.tight_layout()
    return fig


def reward_table(table: Mapping[str, Mapping[str, float]], paper_rows: Mapping[str, tuple[float, float]],
                 names: Sequence[tuple[str, str]],
                 published: Mapping[str, Mapping[str, float]] | None = None) -> "pd.DataFrame":
    """Paper's "mean ± std" beside ours, for rows ``names`` = (our job name, paper's row name).

    ``table`` is ``summaries.eval_table``'s output (mean, episode_std, seed_std, n_seeds);
    ``published``, the same for the paper's own protocol (``tasks.as_published``), adds its columns.
    """
    import pandas as pd

    def cells(t: Mapping[str, float] | None, label: str) -> dict[str, object]:
        if t is None:
            return {f"{label} (mean ± episode std)": "—", f"{label}: std across seeds": "—", f"{label}: seeds": 0}
        return {f"{label} (mean ± episode std)": f"{t['mean']:.2f} ± {t['episode_std']:.2f}",
                f"{label}: std across seeds": f"{t['seed_std']:.2f}", f"{label}: seeds": t["n_seeds"]}

    rows = {}
    for name, paper_name in names:
        p = paper_rows.get(paper_name)
        rows[name] = {"paper": "—" if p is None else f"{p[0]:.2f} ± {p[1]:.2f}", **cells(table[name], "ours")}
        if published is not None:
            rows[name] |= cells(published.get(name), "as published")
    return pd.DataFrame(rows).T


def plot_frames(frames: "Frames", ncols: int = 4, crop: tuple[int, int] = (8, 8)) -> plt.Figure:
    """Grid of an episode's frames (``render.Frames``), each cropped by 1/``crop`` (rows, cols) per side;
    the env's marks (the Reacher target) circled in white."""
    images = frames.images
    nrows = int(np.ceil(len(images) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(2.8 * ncols, 2.3 * nrows), squeeze=False)  # a notebook stays under 1 MB
    for ax in axes.ravel():
        ax.axis("off")
    for ax, image, step, marks in zip(axes.ravel(), images, frames.steps, frames.marks):
        h, w = image.shape[:2]
        top, left = h // crop[0], w // crop[1]
        ax.imshow(image[top: h - top, left: w - left])
        if len(marks):
            ax.scatter(marks[:, 0] - left, marks[:, 1] - top, s=160, facecolors="none", edgecolors="white", lw=1.5)
        ax.set_title(f"step {step}", fontsize=9)
    fig.tight_layout()
    return fig


def plot_domains(ax_row: Sequence[plt.Axes], pictures: Mapping[str, "Frames"], crop: tuple[int, int] = (8, 8),
                 outline: np.ndarray | None = None, outline_label: str = "") -> None:
    """One panel per domain (``render.domain_picture``): a render, every sampled target as a dot,
    the rendered reset's target circled, and ``outline`` (pixel points ``(n, 2)`` of a closed curve,
    such as the arm's reach: ``render.world_outline``) dashed."""
    for ax, (title, pic) in zip(ax_row, pictures.items()):
        image, marks = pic.images[0], pic.marks[0]
        h, w = image.shape[:2]
        top, left = h // crop[0], w // crop[1]
        ax.imshow(image[top: h - top, left: w - left])
        ax.scatter(marks[1:, 0] - left, marks[1:, 1] - top, s=5, color="gold", label=f"{len(marks)} sampled targets")
        ax.scatter(marks[:1, 0] - left, marks[:1, 1] - top, s=160, facecolors="none", edgecolors="white", lw=1.5,
                   label="this reset's target")
        if outline is not None:
            ax.plot(outline[:, 0] - left, outline[:, 1] - top, ls="--", color="white", lw=1.2, label=outline_label)
        ax.set_xlim(0, w - 2 * left)
        ax.set_ylim(h - 2 * top, 0)
        ax.set_title(title)
        ax.axis("off")
    ax_row[0].legend(loc="lower left", fontsize=7, framealpha=0.8)


def job_colors() -> dict[str, object]:
    """Colours of every job: the parents in greys, the arms as in the retraining curves."""
    from .protocol import ARMS

    return {"parent 1": "0.25", "parent 2": "0.6", **arm_colors(ARMS)}


def plot_joint_motion(ax: plt.Axes, motion: Mapping[int, Mapping[str, Mapping[str, float]]],
                      jobs: Sequence[str] = ("parent 1", "parent 2", "new", "fused", "original 1", "original 2")) -> None:
    """Grouped bars: per joint, each job's joint-motion std (``kinematics.seed_motion``), mean over
    seeds with each seed's value as a dot. Parents are on their own variant, arms on the new domain."""
    import pandas as pd

    rows = [{"joint": joint, "job": job, "std": v, "seed": s}
            for s, m in motion.items() for job in jobs for joint, v in m[job].items()]
    df = pd.DataFrame(rows)
    palette = {j: job_colors()[j] for j in jobs}
    sns.barplot(df, x="joint", y="std", hue="job", hue_order=list(jobs), palette=palette, errorbar=None, ax=ax, alpha=0.8)
    sns.stripplot(df, x="joint", y="std", hue="job", hue_order=list(jobs), palette=palette, dodge=True, size=3,
                  color="k", legend=False, ax=ax, edgecolor="k", linewidth=0.5)
    ax.set_ylabel("std of scaled joint position")
    ax.set_xlabel("")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncols=len(jobs) // 2)


def plot_reach(ax: plt.Axes, reach: Mapping[int, Mapping[str, Mapping[str, float]]], threshold: float = 0.05) -> None:
    """FetchReach: per job, the gripper's mean final distance to the goal in each seed
    (``kinematics.seed_reach``; a dot per seed, log scale), against the env's success distance."""
    jobs, palette = list(next(iter(reach.values()))), job_colors()
    rng = np.random.default_rng(0)  # horizontal jitter only, so dots of equal value do not hide each other
    for i, job in enumerate(jobs):
        d = np.array([r[job]["final distance"] for r in reach.values()])
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(d)), d, color=palette.get(job, "k"), s=25, edgecolor="k", lw=0.4)
    ax.axhline(threshold, color="grey", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xticks(range(len(jobs)), jobs, rotation=20)
    ax.set_ylabel("final gripper-goal distance (m)")
    ax.grid(alpha=0.3, axis="y")


# ---------------------------------------------------------------------------
# Section notebooks: the tables every RL section shows
# ---------------------------------------------------------------------------

def architecture_table(config, paper_name: str | None = None) -> "pd.DataFrame":
    """Our actor's and critic's widths (input, hidden..., output), beside Table I's column for
    ``paper_name`` when it is one of the paper's tasks (``paper.ARCHITECTURE``)."""
    import pandas as pd

    from . import paper
    from .policies import actor_layers, critic_layers
    from .episodes import make_env
    from .protocol import kw
    from .training import new_ppo

    model = new_ppo(config.ppo, make_env(config.env_id, kw(config.new_kwargs)), seed=0)
    widths = lambda layers: [layers[0][0].shape[1]] + [w.shape[0] for w, _ in layers]  # noqa: E731
    actor, critic = widths(actor_layers(model)), widths(critic_layers(model))
    index = ["input", *(f"hidden {k}" for k in range(1, len(actor) - 1)), "output"]
    table = {"ours, actor": actor}
    if paper_name in paper.ARCHITECTURE and len(paper.ARCHITECTURE[paper_name]) == len(actor):
        table = {"paper (Table I)": list(paper.ARCHITECTURE[paper_name]), **table}
    critic = critic + [None] * (len(actor) - len(critic))  # the critic's output is one value
    return pd.DataFrame({**table, "ours, critic": critic[:len(actor)]}, index=index)


def coefficients_table(config) -> "pd.DataFrame":
    """The power coefficient in force on each joint of each domain, read from the simulator after a
    reset (the locomotion envs of ``renaissance.envs``); for an env without power coefficients,
    each domain's keyword arguments as they reach the env."""
    import pandas as pd

    from .episodes import make_env

    table = {}
    for title, kwargs in config.domains().items():
        env = make_env(config.env_id, kwargs)
        env.reset(seed=0)
        if not hasattr(env.unwrapped, "power_coefficients"):
            env.close()
            return pd.DataFrame({t: {k: repr(v) for k, v in kw.items()} for t, kw in config.domains().items()})
        table[title] = env.unwrapped.power_coefficients()
        env.close()
    return pd.DataFrame(table).round(2)  # 140 x 4/3 = 186.67


def before_table(before: Mapping[str, Mapping[str, float]], digits: int = 1) -> "pd.DataFrame":
    """``summaries.eval_table`` of the arms' starts as "mean ± episode std" and the std across seeds."""
    import pandas as pd

    return pd.DataFrame({arm: {"new-domain reward before retraining": f"{v['mean']:.{digits}f} ± {v['episode_std']:.{digits}f}",
                               "std across seeds": f"{v['seed_std']:.{digits}f}"} for arm, v in before.items()}).T


def throughput_tables(results, config) -> tuple["pd.DataFrame", "pd.DataFrame | None"]:
    """Steps/s of each job as it ran (and of its population), and the committed ``bench.json`` of
    the task against the simulator (None when there is none)."""
    import json

    import pandas as pd

    from .cache import results_dir
    from .protocol import ARMS, PARENTS

    jobs = pd.DataFrame({name: {"steps/s of this job": np.mean([r[name]["steps_per_second"] for r in results.values()]),
                                "agent-steps/s of its population": np.mean(
                                    [r[name].get("population_steps_per_second", np.nan) for r in results.values()])}
                         for name in PARENTS + ARMS}).T.round(0)
    path = results_dir() / config.name / "bench.json"
    if not path.exists():
        return jobs, None
    b = json.loads(path.read_text())
    def order(k: str) -> tuple:
        m = re.match(r"population_k(\d+)(_stock_env)?$", k)
        return (k != "sb3_defaults", k != "project", bool(m and m.group(2)), int(m.group(1)) if m else 0)

    rows = {**({"physics alone": b["physics_steps_per_second"]} if "physics_steps_per_second" in b else {}),
            "simulator, random actions": b["simulator_steps_per_second"],
            **({"simulator, stock calls": b["simulator_stock_steps_per_second"]}
               if "simulator_stock_steps_per_second" in b else {}),
            "simulator + a policy forward per step": b["simulator_in_loop_steps_per_second"],
            **{f"PPO: {k}": b["ppo_steps_per_second"][k] for k in sorted(b["ppo_steps_per_second"], key=order)}}
    sim, sb3 = b["simulator_steps_per_second"], b["ppo_steps_per_second"]["sb3_defaults"]
    bench = pd.DataFrame({"steps/s": rows, "x SB3 defaults": {k: v / sb3 for k, v in rows.items()},
                          "x simulator": {k: v / sim for k, v in rows.items()}}).round(2)
    return jobs, bench


def plot_goal_regions(ax_row: Sequence[plt.Axes], config, resets: int = 300) -> None:
    """FetchReach: per domain, the goals of ``resets`` resets in the camera's view coordinates
    (h to the right, v up; ``renaissance.envs.fetch``), with the domain's region drawn."""
    from matplotlib.patches import Rectangle

    from .envs.fetch import view_coordinates
    from .episodes import make_env

    for ax, (title, kwargs) in zip(ax_row, config.domains().items()):
        env = make_env(config.env_id, kwargs)
        goals = []
        for s in range(resets):
            obs, _ = env.reset(seed=s)
            goals.append(obs["desired_goal"] - env.unwrapped.initial_gripper_xpos)
        u = env.unwrapped
        hv = view_coordinates(np.array(goals))
        for (h0, h1), (v0, v1) in u.include:
            ax.add_patch(Rectangle((h0, v0), h1 - h0, v1 - v0, color="tab:green", alpha=0.15, lw=0))
        for (h0, h1), (v0, v1) in u.exclude:
            ax.add_patch(Rectangle((h0, v0), h1 - h0, v1 - v0, color="tab:red", alpha=0.15, lw=0))
        ax.scatter(hv[:, 0], hv[:, 1], s=5, color="black")
        ax.set_xlim(-1, 1)
        ax.set_ylim(-1, 1)
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xlabel("h: left to right in the camera's view")
        env.close()
    ax_row[0].set_ylabel("v: bottom to top (z)")


def config_table(config) -> "pd.DataFrame":
    """A task config as a short table (one row per field; the variants' keyword arguments as
    ``name=value`` lists, floats to 4 significant digits, PPO's fields flattened), for a notebook's
    opening instead of the dataclass's one-line repr."""
    import dataclasses

    import pandas as pd

    def is_pairs(value) -> bool:
        return isinstance(value, tuple) and bool(value) and all(
            isinstance(p, tuple) and len(p) == 2 and isinstance(p[0], str) for p in value)

    def text(value, top: bool = False) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        if is_pairs(value):
            inner = ", ".join(f"{k}={text(v)}" for k, v in value)
            return inner if top else "{" + inner + "}"
        if isinstance(value, tuple):
            return "(" + ", ".join(text(v) for v in value) + ")"
        return str(value)

    rows = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if dataclasses.is_dataclass(value):
            rows |= {f"{f.name}.{g.name}": text(getattr(value, g.name)) for g in dataclasses.fields(value)}
        elif f.name == "parent_kwargs":
            rows |= {f"parent {i + 1}": text(p, top=True) for i, p in enumerate(value)}
        else:
            rows[f.name] = text(value, top=True)
    return pd.DataFrame({"value": rows})


def show_renders(config, scale: str, results, arm: str = "fused", every: int = 3, clip: int | None = 300,
                 strip: int = 8, ncols: int = 4, moves=None, verb: str = "walk", **animation) -> None:
    """Render ``arm``'s representative evaluation episodes, each replayed as the evaluation played
    it: a line with the recorded and replayed returns, a filmstrip of ``strip`` frames spread over
    the whole episode, and an animation of its first ``clip`` steps (all of it for None). With
    ``moves`` (``behaviour.of_jobs``), an arm whose episodes both walk and stand shows one of each
    (``render.episodes_by_gait``); otherwise the median episode, or one per return mode
    (``render.representative_episodes``)."""
    from IPython.display import display

    from . import render, sweep
    from .protocol import kw

    picks = render.episodes_by_gait(results, moves, arm, verb=verb) if moves else None
    for pick in picks or render.representative_episodes(results, arm):
        model, stats = sweep.load_job_model(config, scale, pick.seed, arm)
        episode = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed,
                                        stats=stats, every=every, before=pick.before)
        print(f"{pick.label}: evaluation episode {pick.index}, return {pick.reward:.2f}; replayed here "
              f"{episode.reward:.2f} ({episode.reward / pick.reward - 1:+.1%}), {episode.steps[-1]} steps")
        plot_frames(episode.pick(strip), ncols=ncols)
        plt.suptitle(f"{arm} after retraining, {pick.label}: return {pick.reward:.2f}", y=1.02)
        plt.show()
        display(render.Animation(episode if clip is None else episode.until(clip), **animation))
