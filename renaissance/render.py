"""Headless renders of agents and domains: frames of an episode, and where a domain's targets fall.

An environment may define ``render_marks()``: world points worth circling in its frames (the
Reacher target). Frames come with those points already mapped to pixels.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from stable_baselines3 import PPO

from .envs._pybullet import world_to_pixels
from .policies import ObsStats
from .protocol import make_env, normalize_obs


@dataclass
class Frames:
    """RGB ``images`` ``(H, W, 3)`` uint8 taken at ``steps``, and per image the pixel
    coordinates ``(n, 2)`` (column, row) of the env's ``render_marks()`` (empty when it has none)."""

    images: list[np.ndarray]
    steps: list[int]
    marks: list[np.ndarray]


def _marks(env) -> np.ndarray:
    points = getattr(env.unwrapped, "render_marks", None)
    if points is None:
        return np.zeros((0, 2))
    return world_to_pixels(env, np.atleast_2d(points()))


def render_episode(model: PPO, env_id: str, env_kwargs: dict[str, Any], seed: int, stats: ObsStats | None = None,
                   every: int = 30) -> Frames:
    """Frames (headless) every ``every`` steps of one deterministic episode reset with ``seed``."""
    if every < 1:
        raise ValueError(f"every must be a positive number of steps, got {every}")
    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    out = Frames([env.render()], [0], [_marks(env)])
    t, done = 0, False
    while not done:
        action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        t, done = t + 1, terminated or truncated
        if t % every == 0 or done:
            out.images.append(env.render())
            out.steps.append(t)
            out.marks.append(_marks(env))
    env.close()
    return out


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


__all__ = ["Frames", "animation_gif", "domain_picture", "render_episode"]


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
