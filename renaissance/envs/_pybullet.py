"""Shared by the pybullet variants: silence the C library's chatter, map world points to render pixels.

pybullet prints ``pybullet build time: ...`` (stderr) when imported and ``argv[0]=`` (stdout)
whenever a client connects, from C, below Python's ``sys.stdout``: neither ``contextlib``'s
redirects nor a notebook's output capture can filter them, so they are silenced at the file
descriptor, exactly around those two moments.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator

import numpy as np

_libc = ctypes.CDLL(None)


@contextlib.contextmanager
def quiet_c_output(fds: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Send what C code writes to ``fds`` (1: stdout, 2: stderr) within the block to /dev/null."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    _libc.fflush(None)
    saved = [os.dup(fd) for fd in fds]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        yield
    finally:
        _libc.fflush(None)  # C's buffered output goes to /dev/null, not to whoever reads fd 1 next
        for fd, s in zip(fds, saved):
            os.dup2(s, fd)
            os.close(s)
        os.close(devnull)


with quiet_c_output():
    import pybullet  # noqa: E402,F401  (prints its build time on import)


class QuietConnect:
    """Mixin for pybullet-envs-gymnasium envs: the reset that connects a client prints nothing."""

    def reset(self, *args, **kwargs):
        if getattr(self, "physicsClientId", 0) < 0:  # this reset connects
            with quiet_c_output((1,)):
                return super().reset(*args, **kwargs)
        return super().reset(*args, **kwargs)


def world_to_pixels(env, points: np.ndarray) -> np.ndarray:
    """Pixel coordinates ``(n, 2)`` (column, row) in ``env.render()``'s image of world points ``(n, 3)``.

    Uses the camera of pybullet-envs-gymnasium's ``render`` (the same matrices it computes).
    """
    e = env.unwrapped
    base = list(getattr(e.robot, "body_real_xyz", [0, 0, 0])) if hasattr(e, "robot") else [0, 0, 0]
    view = np.array(e._p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=base, distance=e._cam_dist, yaw=e._cam_yaw, pitch=e._cam_pitch, roll=0, upAxisIndex=2,
    )).reshape(4, 4).T  # pybullet's matrices are column-major
    proj = np.array(e._p.computeProjectionMatrixFOV(
        fov=60, aspect=float(e._render_width) / e._render_height, nearVal=0.1, farVal=100.0,
    )).reshape(4, 4).T
    pts = np.c_[np.asarray(points, dtype=float), np.ones(len(points))]
    clip = pts @ (proj @ view).T
    ndc = clip[:, :2] / clip[:, 3:4]
    return np.c_[(ndc[:, 0] + 1) / 2 * e._render_width, (1 - ndc[:, 1]) / 2 * e._render_height]
