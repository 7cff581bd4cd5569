"""Choose MuJoCo's OpenGL backend before ``mujoco`` is imported.

MuJoCo reads ``MUJOCO_GL`` when it first creates a rendering context. With no display
(servers, CI, laptops over ssh) the only backend that works is EGL, which here runs on
Mesa's software renderer. A value the user set is never overridden.
"""

import os


def default_gl_backend() -> str:
    """Set ``MUJOCO_GL=egl`` when it is unset and no display exists; return the backend."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and not os.environ.get(
        "WAYLAND_DISPLAY"
    ):
        os.environ["MUJOCO_GL"] = "egl"
        # PyOpenGL must use the same platform as MuJoCo's context.
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    return os.environ.get("MUJOCO_GL", "glfw")
