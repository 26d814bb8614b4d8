"""Shared by the pybullet variants: silence the C library's chatter, map world points to render pixels.

pybullet prints ``pybullet build time: ...`` (stderr) when imported and ``argv[0]=`` (stdout)
whenever a client connects, from C, below Python's ``sys.stdout``: neither ``contextlib``'s
redirects nor a notebook's output capture can filter them, so they are silenced at the file
descriptor, exactly around those two moments.
"""
from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import sys
import threading
from collections.abc import Iterator

import numpy as np

_libc = ctypes.CDLL(None)


#: Per silenced file descriptor: how many blocks hold it silenced, and the original it restores.
#: Threads that connect pybullet clients at once share one silencing: the first saves and
#: redirects, the last restores. (Each saving its own copy would let a thread save /dev/null
#: as the "original" and restore it, silencing the process's stdout for good.)
_SILENCED: dict[int, list[int]] = {}  # fd -> [depth, saved duplicate]
_SILENCE_LOCK = threading.Lock()


@contextlib.contextmanager
def quiet_c_output(fds: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Send what C code writes to ``fds`` (1: stdout, 2: stderr) within the block to /dev/null.
    Safe from several threads at once: the descriptors come back when the last block ends."""
    with _SILENCE_LOCK:
        fresh = [fd for fd in fds if fd not in _SILENCED]
        if fresh:
            for stream in (sys.stdout, sys.stderr):
                with contextlib.suppress(Exception):
                    stream.flush()
            _libc.fflush(None)
            devnull = os.open(os.devnull, os.O_WRONLY)
            for fd in fresh:
                _SILENCED[fd] = [0, os.dup(fd)]
                os.dup2(devnull, fd)
            os.close(devnull)
        for fd in fds:
            _SILENCED[fd][0] += 1
    try:
        yield
    finally:
        with _SILENCE_LOCK:
            done = [fd for fd in fds if _SILENCED[fd][0] == 1]
            if done:
                _libc.fflush(None)  # C's buffered output goes to /dev/null, not to whoever reads fd 1 next
            for fd in fds:
                _SILENCED[fd][0] -= 1
            for fd in done:
                saved = _SILENCED.pop(fd)[1]
                os.dup2(saved, fd)
                os.close(saved)


with quiet_c_output():
    import pybullet  # noqa: E402,F401  (prints its build time on import)
from pybullet_utils.bullet_client import BulletClient  # noqa: E402


class OwnedBulletClient(BulletClient):
    """A ``BulletClient`` that disconnects only its own connection when garbage collected.

    A copy of an env (``copy.deepcopy``, as gymnasium's env checker and SB3 model copies make)
    copies its ``BulletClient`` with the same client id; when the copy is collected, the stock
    ``__del__`` disconnects that id, which by then may belong to another env. This one remembers
    which object connected and lets copies go quietly.

    It also keeps each pybullet function it hands out (the function bound to this client's id):
    the stock ``__getattr__`` builds a new ``functools.partial`` on every call, several hundred
    times per step. ``disconnect`` drops them all, so none outlives the connection it was bound to.
    """

    def __del__(self):
        if self.__dict__.get("_owner") == id(self):
            super().__del__()

    def __getattr__(self, name: str):
        attribute = super().__getattr__(name)
        if name == "disconnect":
            for key in [k for k, v in self.__dict__.items() if isinstance(v, functools.partial)]:
                del self.__dict__[key]
        elif isinstance(attribute, functools.partial) and self._client >= 0:
            self.__dict__[name] = attribute  # found before __getattr__ from now on
        return attribute


class PybulletFixes:
    """Mixin for pybullet-envs-gymnasium envs, fixing what breaks a long session or a notebook:

    - the reset that connects a client prints nothing (no ``argv[0]=`` lines);
    - its client is an ``OwnedBulletClient`` (a collected copy disconnects nobody);
    - ``camera_adjust`` runs only for ``render_mode="human"``: it only moves the GUI's debug camera
      (``rgb_array`` renders compute their own view matrix), and pybullet's
      ``getDebugVisualizerCamera`` raises "Not connected to physics server" for every client once
      client 0 has disconnected, i.e. as soon as a session's first env is closed.
    """

    def camera_adjust(self):
        if getattr(self, "render_mode", None) == "human":
            super().camera_adjust()

    def reset(self, *args, **kwargs):
        if getattr(self, "physicsClientId", 0) < 0:  # this reset connects
            with quiet_c_output((1,)):
                out = super().reset(*args, **kwargs)
            self._p.__class__ = OwnedBulletClient
            self._p._owner = id(self._p)
            return out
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
