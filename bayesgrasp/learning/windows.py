"""Grasp-region-estimation (GRE) windows: the twenty 100 x 100 px candidates of a global image.

Geometry (paper Sec. IV.A: "twenty image candidates by sliding window with stride of (80, 78)",
size 100 x 100, global image 400 x 300 px):

- Along u (width 400, stride 80): origins 0, 80, 160, 240 fit; 320 would end at 420 > 400, so
  the fifth and last window is clamped to the border, x0 = 400 - 100 = 300.
- Along v (height 300, stride 78): origins 0, 78, 156 fit; 234 would end at 334 > 300, so the
  fourth and last window is clamped to the border, y0 = 300 - 100 = 200.
- 5 columns x 4 rows = 20 windows, row-major (index = row * 5 + column), which matches the
  paper's count and covers every pixel.

Window index ``k`` covers pixel columns ``x0 .. x0 + 99`` and rows ``y0 .. y0 + 99``. Pixel
centres are at integer coordinates (docs/dataset_schema.md), so in continuous coordinates a
window spans ``[x0 - 0.5, x0 + 99.5)``.

Labels (GRE, paper: '1' score > 0, '0' score = 0 or no object). The stable-configuration phase
searches a 3 x 3 grid at offsets 24.5, 49.5, 74.5 px inside the window (``patches.py``); the
window's *central region* is the union of the nine 25 px cells around those grid points,
offsets ``[12, 87]`` in both directions (75 x 75 px). For one scene, window k is labelled

- ``1`` (POSITIVE) when some valid grasp of the scene with score > 0 has its (u, v) in the
  central region: the second phase would have a successful grasp to find;
- ``0`` (NEGATIVE) when the window holds no object pixel (``/scenes/object_mask`` all 0), or
  when it holds object pixels and grasps were tried in its central region but all scored 0
  (the paper's '0' = score 0);
- ``-1`` (EXCLUDED) when it holds object pixels but no grasp was tried in its central region:
  the dataset does not say whether that object part is graspable, and calling it 0 would teach
  the network that visible objects are ungraspable merely because the sampler missed them.
"""

from __future__ import annotations

import numpy as np

from bayesgrasp.core.window_geometry import (  # noqa: F401 - defined in the core, re-exported here
    CENTRAL_REGION_PX,
    WINDOW_PX,
    WINDOW_STRIDE_PX,
    axis_origins,
    in_central_region,
    target_windows,
    window_origins,
)

POSITIVE, NEGATIVE, EXCLUDED = 1, 0, -1


def crop_windows(image: np.ndarray, origins: np.ndarray, window_px: int = WINDOW_PX) -> np.ndarray:
    """(K, window_px, window_px, ...) crops of ``image`` (H, W, ...) at ``origins`` (K, 2)."""
    return np.stack([image[y : y + window_px, x : x + window_px] for x, y in origins])


def resize_windows(windows: np.ndarray, input_px: int) -> np.ndarray:
    """(K, input_px, input_px, 3) uint8: windows resized (area interpolation) to the net input."""
    if windows.shape[1] == input_px:
        return np.ascontiguousarray(windows)
    import cv2  # here, so that the window geometry needs no OpenCV (Table I's reference policies)

    interp = cv2.INTER_AREA if input_px < windows.shape[1] else cv2.INTER_LINEAR
    return np.stack([cv2.resize(w, (input_px, input_px), interpolation=interp) for w in windows])


def label_windows(
    object_mask: np.ndarray,
    u_px: np.ndarray,
    v_px: np.ndarray,
    score: np.ndarray,
    origins: np.ndarray,
    window_px: int = WINDOW_PX,
) -> np.ndarray:
    """(K,) int8 GRE labels (POSITIVE, NEGATIVE or EXCLUDED, see the module docstring) of one scene.

    ``object_mask`` is the scene's (H, W) mask; ``u_px``, ``v_px``, ``score`` are its valid grasps.
    """
    u_px, v_px, score = (np.asarray(a, dtype=np.float64).reshape(-1) for a in (u_px, v_px, score))
    labels = np.empty(len(origins), dtype=np.int8)
    for k, (x, y) in enumerate(origins):
        inside = in_central_region(u_px, v_px, (int(x), int(y)))
        if np.any(score[inside] > 0.0):
            labels[k] = POSITIVE
        elif not np.any(object_mask[y : y + window_px, x : x + window_px]):
            labels[k] = NEGATIVE
        elif np.any(inside):
            labels[k] = NEGATIVE
        else:
            labels[k] = EXCLUDED
    return labels
