"""Choose MuJoCo's OpenGL backend for headless rendering.

MuJoCo reads ``MUJOCO_GL`` when ``mujoco`` is first imported. With no display (servers, CI,
laptops over ssh) the only backend that works is EGL, which here runs on Mesa's software
renderer. A value the user set is never overridden. If ``mujoco`` was imported before
``sim`` with no backend chosen and no display, its classic renderer's context class is
pointed at EGL too, so ``mujoco.Renderer`` still works.
"""

import os
import sys


def _has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def default_gl_backend() -> str:
    """Set ``MUJOCO_GL=egl`` when it is unset and no display exists; return the backend."""
    if "MUJOCO_GL" not in os.environ and not _has_display():
        os.environ["MUJOCO_GL"] = "egl"
        # PyOpenGL must use the same platform as MuJoCo's context.
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        if "mujoco" in sys.modules:
            _point_classic_renderer_at_egl()
    return os.environ.get("MUJOCO_GL", "glfw")


def _point_classic_renderer_at_egl() -> None:
    try:
        from mujoco import egl
        from mujoco.rendering.classic import gl_context
    except ImportError:  # pragma: no cover - PyOpenGL chose another platform already
        return
    gl_context.GLContext = egl.GLContext
