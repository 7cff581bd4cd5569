"""Rendering a cell's cameras (issue 26: Cell's renderers, as public API): one
``mujoco.Renderer`` per image size, made on first use (``Renderers.get``), the top camera's RGB,
depth and object mask (``Renderers.top``) and the side camera's view (``Renderers.side``)."""

from __future__ import annotations

import mujoco
import numpy as np

from bayesgrasp.sim.gl import preload_conflicting_llvm


class Renderers:
    """The renderers of one compiled ``model``, by image size."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._by_size: dict[tuple[int, int], mujoco.Renderer] = {}

    def get(self, height: int, width: int) -> mujoco.Renderer:
        """The renderer of ``height`` x ``width`` px images (made, and the GL library loaded, once)."""
        key = (height, width)
        if key not in self._by_size:
            preload_conflicting_llvm()
            self._by_size[key] = mujoco.Renderer(self.model, height, width)
        return self._by_size[key]

    def top(
        self, d: mujoco.MjData, camera: int, height: int, width: int, geom_object: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """RGB (H, W, 3) uint8, depth (H, W) float32 [m] and object mask (H, W) uint8 (object k's
        pixels k + 1, ``geom_object`` mapping geoms to objects) from camera id ``camera``."""
        r = self.get(height, width)
        r.update_scene(d, camera=camera)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(d, camera=camera)
        depth = r.render().astype(np.float32).copy()
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(d, camera=camera)
        seg = r.render()[..., 0].copy()
        r.disable_segmentation_rendering()
        mask = np.zeros(seg.shape, dtype=np.uint8)
        hit = seg >= 0
        objk = np.full(seg.shape, -1)
        objk[hit] = geom_object[seg[hit]]
        mask[objk >= 0] = objk[objk >= 0] + 1
        return rgb, depth, mask

    def side(self, d: mujoco.MjData, camera: int, height: int = 360, width: int = 480) -> np.ndarray:
        """RGB (H, W, 3) uint8 from camera id ``camera`` (the side view of videos)."""
        r = self.get(height, width)
        r.update_scene(d, camera=camera)
        return r.render().copy()
