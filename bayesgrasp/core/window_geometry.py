"""The geometry of the policy's search, in the global image: the twenty GRE windows and the 54
SCG candidates of a window (paper Sec. IV; ``bayesgrasp.learning.windows`` and
``bayesgrasp.learning.patches`` re-export these and document them in full).

Here, in the NumPy-only core, because the dataset factory draws grasps where the policy looks (the
``windows`` sampler, ``datagen/sampling.py``) and may not import the learning stack. Values:
windows 100 x 100 px at strides (80, 78), the last of each axis clamped to the border (20 windows
for 400 x 300 px, row-major); a window's central region offsets [12, 87] px; candidates at
offsets 24.5, 49.5, 74.5 px (3 x 3, row-major: v outer, u inner) x angles 0, 30, ..., 150 deg,
candidate index = position index * 6 + angle index.
"""

from __future__ import annotations

import numpy as np

from bayesgrasp.core.errors import InputError

WINDOW_PX = 100
"""Side of a GRE window [px]."""

WINDOW_STRIDE_PX = (80, 78)
"""Stride (along u, along v) [px], paper Sec. IV.A."""

CENTRAL_REGION_PX = (12.0, 87.0)
"""Offsets [px] inside a window (both axes, inclusive) of the region a positive grasp must be in."""

GRID_OFFSETS_PX = (24.5, 49.5, 74.5)
"""Candidate grasp-point offsets inside a 100 px window, both axes [px]."""

ANGLES_DEG = (0.0, 30.0, 60.0, 90.0, 120.0, 150.0)
"""Candidate finger-line angles [deg]; 6 angles cover the 180 deg of a symmetric gripper."""

CANDIDATES_PER_WINDOW = len(GRID_OFFSETS_PX) ** 2 * len(ANGLES_DEG)
"""Candidates of a window (3 x 3 positions x 6 angles = 54, ``window_candidates``)."""


def axis_origins(length_px: int, window_px: int = WINDOW_PX, stride_px: int = 80) -> np.ndarray:
    """Window origins along one axis: multiples of the stride, the last clamped to the border.

    ``axis_origins(400, 100, 80) -> [0, 80, 160, 240, 300]``;
    ``axis_origins(300, 100, 78) -> [0, 78, 156, 200]``.
    """
    if length_px < window_px:
        raise InputError(f"image side must be >= the window side {window_px} px, got {length_px}")
    if stride_px <= 0:
        raise InputError(f"window stride must be > 0 px, got {stride_px}")
    last = length_px - window_px
    origins = list(range(0, last + 1, stride_px))
    if origins[-1] != last:
        origins.append(last)
    return np.asarray(origins, dtype=np.int64)


def window_origins(
    width_px: int = 400,
    height_px: int = 300,
    window_px: int = WINDOW_PX,
    stride_px: tuple[int, int] = WINDOW_STRIDE_PX,
) -> np.ndarray:
    """(K, 2) int array of window origins (x0, y0) [px], row-major; K = 20 for the paper's image."""
    xs = axis_origins(width_px, window_px, stride_px[0])
    ys = axis_origins(height_px, window_px, stride_px[1])
    return np.asarray([(x, y) for y in ys for x in xs], dtype=np.int64)


def in_central_region(
    u_px: np.ndarray, v_px: np.ndarray, origin: tuple[int, int], region: tuple[float, float] = CENTRAL_REGION_PX
) -> np.ndarray:
    """Boolean mask: which points (u, v) [px] lie in the central region of the window at ``origin``."""
    du = np.asarray(u_px, dtype=np.float64) - origin[0]
    dv = np.asarray(v_px, dtype=np.float64) - origin[1]
    lo, hi = region
    return (du >= lo) & (du <= hi) & (dv >= lo) & (dv <= hi)


def target_windows(object_mask: np.ndarray, k: int) -> np.ndarray:
    """(20,) bool: the windows whose central region (where the candidates lie) holds a pixel of
    object ``k`` (0-based; mask label ``k + 1``) of the scene's ``object_mask`` (300, 400); if none
    does, those holding any pixel of it."""
    mask = np.asarray(object_mask) == k + 1
    origins = window_origins(mask.shape[1], mask.shape[0])
    vs, us = np.nonzero(mask)
    wpx = WINDOW_PX
    central = np.array([in_central_region(us, vs, tuple(o)).any() for o in origins], dtype=bool)
    if central.any():
        return central
    return np.array([mask[o[1] : o[1] + wpx, o[0] : o[0] + wpx].any() for o in origins], dtype=bool)


def window_candidates(origin: tuple[int, int]) -> np.ndarray:
    """(54, 3) float array of candidate grasps (u, v, angle_deg) in global pixels for a window origin."""
    x0, y0 = float(origin[0]), float(origin[1])
    rows = [(x0 + du, y0 + dv, a) for dv in GRID_OFFSETS_PX for du in GRID_OFFSETS_PX for a in ANGLES_DEG]
    return np.asarray(rows, dtype=np.float64)
