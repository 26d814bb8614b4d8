"""Shared by the MuJoCo variants: headless rendering by default, and a quiet import.

MuJoCo picks its OpenGL backend when it is first imported: EGL renders without a display (these
machines have none), so it is the default here unless the user chose one (``MUJOCO_GL``).
gymnasium-robotics prints a note about Adroit environments when imported; it does not concern
FetchReach, and it would land in every notebook output.
"""
from __future__ import annotations

import contextlib
import io
import os

os.environ.setdefault("MUJOCO_GL", "egl")
with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
    import gymnasium_robotics  # noqa: F401
