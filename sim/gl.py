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


def preload_conflicting_llvm() -> None:
    """Load triton's LLVM before Mesa's, if triton is installed and not yet loaded.

    Mesa's software renderer (llvmpipe, behind EGL here) and triton (installed with CUDA
    builds of PyTorch, imported lazily by ``torch._dynamo``, e.g. from the optimizers) each
    bring their own LLVM. Loaded in the order Mesa first, triton second, the process
    segfaults inside triton's import; the other order works. Called right before the first
    ``mujoco.Renderer`` is created; costs about 0.1 s once, nothing when triton is absent.
    """
    if "triton" in sys.modules or os.environ.get("MUJOCO_GL") not in ("egl", "osmesa"):
        return
    import importlib.util

    try:
        if importlib.util.find_spec("triton") is None:
            return
        import triton._C.libtriton  # noqa: F401
    except Exception:  # pragma: no cover - a broken triton is torch's problem, not ours
        return
