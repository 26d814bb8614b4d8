"""Headless renders of agents and domains: frames of an episode, and where a domain's targets fall.

An environment may define ``render_marks()``: world points worth circling in its frames (the
Reacher target). Frames come with those points already mapped to pixels.

Which episode to show (``representative_episodes``): the evaluation episode whose return is the
median of an arm's episodes in the seed whose mean is the median over seeds, and, when that
seed's returns fall into two modes, the median episode of each mode. Rendering replays that very
episode (same policy, same reset seed), and ``Frames.reward`` lets a notebook check that the
render earned the return the evaluation recorded.

Animations (``Animation``) are animated PNGs (APNG) shown as ``image/png``: JupyterLab,
``jupyter nbconvert --to html``, nbviewer and code-hosting sites' notebook views all keep
``image/png`` outputs and browsers play APNG, where ``image/gif`` display data is dropped by
nbconvert. Frames are downsampled by pixel picking (no smoothing) and reduced to a small palette
without dithering, so a 1000-step Walker2d episode at a frame per 3 steps takes about 150 KB.
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from stable_baselines3 import PPO

from renaissance.envs._pybullet import world_to_pixels
from renaissance.fusion.observations import ObsStats
from renaissance.rl.episodes import make_env, normalize_obs, play_episode
from renaissance.rl.results import Results
from renaissance.rl.seeds import eval_base, new_domain_episodes, own_variant_episodes
from renaissance.rl.taskconfig import FUSED, parent_index
from renaissance.rl.training import one_thread


@dataclass
class Frames:
    """RGB ``images`` ``(H, W, 3)`` uint8 taken at ``steps``, and per image the pixel
    coordinates ``(n, 2)`` (column, row) of the env's ``render_marks()`` (empty when it has none)."""

    images: list[np.ndarray]
    steps: list[int]
    marks: list[np.ndarray]
    reward: float | None = None
    """the episode's return (``render_episode``), to check it against the evaluation's"""

    def until(self, step: int) -> "Frames":
        """The frames taken at or before ``step``: a clip of the episode's start."""
        n = sum(s <= step for s in self.steps)
        return Frames(self.images[:n], self.steps[:n], self.marks[:n], self.reward)

    def pick(self, count: int) -> "Frames":
        """``count`` frames evenly spread from the first to the last (all of them if fewer): a filmstrip."""
        idx = sorted(set(np.linspace(0, len(self.images) - 1, min(count, len(self.images))).round().astype(int)))
        return Frames([self.images[i] for i in idx], [self.steps[i] for i in idx], [self.marks[i] for i in idx],
                      self.reward)


def _marks(env) -> np.ndarray:
    points = getattr(env.unwrapped, "render_marks", None)
    if points is None:
        return np.zeros((0, 2))
    return world_to_pixels(env, np.atleast_2d(points()))


def render_episode(model: PPO, env_id: str, env_kwargs: dict[str, Any], seed: int, stats: ObsStats | None = None,
                   every: int = 30, before: Sequence[int] = ()) -> Frames:
    """Frames (headless) every ``every`` steps of one deterministic episode reset with ``seed``.

    ``before``: reset seeds of episodes to play first in the same env, unrendered. An evaluation
    plays its episodes one after another in one env, and pybullet carries solver state from one
    episode into the next, so its ``k``-th episode replays exactly only after the ``k`` before it."""
    if every < 1:
        raise ValueError(f"every must be a positive number of steps, got {every}")
    with one_thread():  # as the sweeps evaluate: the same kernels give the same actions
        return _render_episode(model, env_id, env_kwargs, seed, stats, every, before)


def _render_episode(model, env_id, env_kwargs, seed, stats, every, before) -> Frames:
    # gymnasium's classic-control envs draw with pygame: headless SDL, no sound device to look for
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    for s in before:
        for _ in play_episode(env, model, s, stats):
            pass
    obs, _ = env.reset(seed=seed)
    out = Frames([env.render()], [0], [_marks(env)], reward=0.0)
    t, done = 0, False
    while not done:
        action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
        obs, reward, terminated, truncated, _ = env.step(action)
        out.reward += float(reward)
        t, done = t + 1, terminated or truncated
        if t % every == 0 or done:
            out.images.append(env.render())
            out.steps.append(t)
            out.marks.append(_marks(env))
    env.close()
    return out


def world_outline(env_id: str, env_kwargs: dict[str, Any], radius: float, points: int = 120,
                  height: float = 0.01) -> np.ndarray:
    """Pixel points ``(points, 2)`` in ``env.render()``'s image of the circle of ``radius`` around the
    world origin at ``height`` (the Reacher arm's reach: ``envs.reacher.reach_radius``)."""
    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    env.reset(seed=0)
    t = np.linspace(0, 2 * np.pi, points)
    pixels = world_to_pixels(env, np.c_[radius * np.cos(t), radius * np.sin(t), np.full(points, height)])
    env.close()
    return pixels


def domain_picture(env_id: str, env_kwargs: dict[str, Any], resets: int = 200, seed: int = 0) -> Frames:
    """One render of the domain after its first reset, with the marks of ``resets`` resets
    (seeds ``seed``, ``seed + 1``, ...) in pixels: where the domain's targets fall."""
    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    env.reset(seed=seed)
    image = env.render()
    marks = [_marks(env)]
    for k in range(1, resets):
        env.reset(seed=seed + k)
        marks.append(_marks(env))
    env.close()
    return Frames([image], [0], [np.concatenate(marks)])


@dataclass(frozen=True)
class Pick:
    """One evaluation episode worth showing: sweep ``seed``, episode ``index`` among the
    evaluation's, the env ``reset_seed`` that replays it, its recorded ``reward``, and why it was
    picked (``label``)."""

    seed: int
    index: int
    reset_seed: int
    reward: float
    label: str

    @property
    def before(self) -> range:
        """The reset seeds of the evaluation's episodes before this one (``render_episode(before=...)``)."""
        return range(self.reset_seed - self.index, self.reset_seed)


#: Two modes: the widest gap between sorted returns is over half their range, with at least this
#: many episodes on each side.
MODE_SIZE = 2


def modes(returns: np.ndarray) -> list[np.ndarray] | None:
    """The indices of each of two modes of ``returns`` (lower first), or None when they form one."""
    order = np.argsort(returns, kind="stable")
    r = np.asarray(returns, dtype=float)[order]
    if len(r) < 2 * MODE_SIZE or r[-1] == r[0]:
        return None
    gaps = np.diff(r)
    cut = int(np.argmax(gaps)) + 1
    if gaps[cut - 1] <= 0.5 * (r[-1] - r[0]) or min(cut, len(r) - cut) < MODE_SIZE:
        return None
    return [order[:cut], order[cut:]]


def _median_index(returns: np.ndarray, among: np.ndarray) -> int:
    """The index (in ``returns``) of the lower-middle of ``among`` by return: an episode that happened."""
    ranked = among[np.argsort(np.asarray(returns)[among], kind="stable")]
    return int(ranked[(len(ranked) - 1) // 2])


def representative_episodes(results: Results, arm: str = FUSED,
                            key: str = "eval_after") -> list[Pick]:
    """The episodes of ``arm``'s evaluation ``key`` to render (see the module docstring): the
    median episode of the median seed, or one per mode when its returns have two."""
    seeds = sorted(results, key=lambda s: (np.mean(results[s][arm].returns(key)), s))
    seed = seeds[(len(seeds) - 1) // 2]
    returns = np.asarray(results[seed][arm].returns(key), dtype=float)
    if key in ("eval_before", "eval_after", "eval_new"):
        first = new_domain_episodes(seed)
    elif key == "eval_own":  # parent k's own variant
        first = own_variant_episodes(seed, parent_index(arm))
    else:
        first = eval_base(seed)
    groups = modes(returns)
    if groups is None:
        k = _median_index(returns, np.arange(len(returns)))
        return [Pick(seed, k, first + k, float(returns[k]), f"median episode of the median seed (seed {seed})")]
    picks = []
    for name, g in zip(("lower", "upper"), groups):
        k = _median_index(returns, g)
        picks.append(Pick(seed, k, first + k, float(returns[k]),
                          f"{name} mode of the median seed (seed {seed}): {len(g)} of {len(returns)} episodes"))
    return picks


def episodes_by_gait(results: Results, moves: dict[int, dict[str, list[dict[str, Any]]]],
                     arm: str = FUSED, gaits: Sequence[str] = ("walks", "stands"), verb: str = "walk") -> list[Pick] | None:
    """Where ``arm``'s evaluation episodes after retraining (``moves``: ``behaviour.of_jobs``, one
    row per episode with its ``gait`` and ``metres``) hold more than one of ``gaits``, one episode
    of each: the median-return episode of that gait over every seed, labelled with its gait and
    metres; None when they hold one gait or none (then ``representative_episodes`` picks)."""
    found = {g: [(float(results[s][arm].eval_after[k]), s, k, e["metres"])
                 for s in sorted(moves) if arm in moves[s] and s in results
                 for k, e in enumerate(moves[s][arm]) if e.get("gait") == g] for g in gaits}
    found = {g: sorted(v) for g, v in found.items() if v}
    if len(found) < 2:
        return None
    picks = []
    for g, episodes in found.items():
        ret, seed, k, metres = episodes[(len(episodes) - 1) // 2]
        does = f"{verb}s" if g == "walks" else g
        picks.append(Pick(seed, k, new_domain_episodes(seed) + k, ret,
                          f"an episode that {does} ({metres:.1f} m; the median return of the {len(episodes)} that do, "
                          f"seed {seed})"))
    return picks


class Animation:
    """Frames as an animated PNG, displayed as ``image/png`` (plays wherever notebooks are read;
    see the module docstring). ``every``: keep every ``every``-th frame; ``shrink``: keep every
    ``shrink``-th pixel; ``colors``: palette size; ``fps``: frames per second."""

    def __init__(self, frames: Frames, every: int = 1, shrink: int = 2, colors: int = 48, fps: int = 20):
        if not frames.images:
            raise ValueError("no frames to animate")
        if every < 1 or shrink < 1 or not 2 <= colors <= 256 or fps < 1:
            raise ValueError(f"every and shrink must be >= 1, colors in [2, 256], fps >= 1; got every={every}, "
                             f"shrink={shrink}, colors={colors}, fps={fps}")
        self.frames, self.every, self.shrink, self.colors, self.fps = frames, every, shrink, colors, fps
        self._png: bytes | None = None

    def png(self) -> bytes:
        """The APNG's bytes (cached)."""
        if self._png is None:
            import io

            from PIL import Image

            images = [Image.fromarray(np.ascontiguousarray(im[:: self.shrink, :: self.shrink]))
                      .quantize(colors=self.colors, dither=Image.Dither.NONE) for im in self.frames.images[:: self.every]]
            buf = io.BytesIO()
            images[0].save(buf, format="PNG", save_all=True, append_images=images[1:], duration=int(1000 / self.fps),
                           loop=0, optimize=True)
            self._png = buf.getvalue()
        return self._png

    def _repr_png_(self) -> bytes:
        return self.png()

    def __repr__(self) -> str:
        steps = self.frames.steps[:: self.every]
        return f"<animation: {len(steps)} frames, steps {steps[0]}-{steps[-1]}, {len(self.png()) // 1024} KB APNG>"


__all__ = ["Animation", "Frames", "Pick", "animation_gif", "domain_picture", "modes", "render_episode",
           "episodes_by_gait", "representative_episodes", "world_outline"]


def animation_gif(frames: Frames, every: int = 1, scale: float = 0.5, fps: int = 15) -> bytes:
    """The frames as an animated GIF (bytes), every ``every``-th frame, resized by ``scale``:
    ``IPython.display.Image(data=animation_gif(frames))`` plays it in a notebook."""
    import io

    import imageio.v3 as iio
    from PIL import Image

    if not frames.images:
        raise ValueError("no frames to animate")
    if every < 1 or not 0 < scale <= 1:
        raise ValueError(f"every must be >= 1 and scale in (0, 1], got every={every}, scale={scale}")
    h, w = frames.images[0].shape[:2]
    size = (max(1, int(w * scale)), max(1, int(h * scale)))
    images = [np.asarray(Image.fromarray(im).resize(size, Image.LANCZOS)) for im in frames.images[::every]]
    buf = io.BytesIO()
    iio.imwrite(buf, np.stack(images), extension=".gif", duration=1000 / fps, loop=0)
    return buf.getvalue()
