"""Stable-configuration-generation (SCG) patches: one image patch per grasp configuration (u, v, angle).

A patch is the ``PATCH_PX`` x ``PATCH_PX`` square of the global image centred on the grasp point
(u, v) [px], rotated about that point so that the finger line is horizontal, and scaled to the
network input in the same affine warp (``cv2.getRotationMatrix2D`` + ``cv2.warpAffine``, bilinear,
border replicate). In the patch the grasp point is the centre ``((n - 1) / 2, (n - 1) / 2)`` of
an ``n`` px input and the fingers close along the patch's horizontal axis.

- ``PATCH_PX = 96``: 1 px = 1 mm, so the patch shows the full 85 mm stroke of the two-finger
  gripper plus a few mm, i.e. where both fingers land and how much of the object lies to each
  side of the finger line (the lever arm that makes heavy objects rotate out of the grasp).
- Angles follow the schema: ``angle_deg`` is the finger-line direction measured from +u towards
  -v (counter-clockwise as the image is viewed). Rotating the image clockwise by that angle, i.e.
  ``getRotationMatrix2D(centre, -angle_deg, scale)``, brings the finger line to +u.
- The gripper is symmetric, so angle + 180 is the same grasp; its patch is the 180-degree
  rotation of the patch at ``angle`` (exactly, up to interpolation rounding), as is the patch of
  the 180-degree-augmented image at the mapped grasp ``(W - 1 - u, H - 1 - v, angle)``.

Candidates in one GRE window (paper Sec. IV.B: 9 positions x 6 rotations = 54 patches): the 3 x 3
grid at offsets ``GRID_OFFSETS_PX`` = 24.5, 49.5, 74.5 px from the window origin (the window
centre 49.5 +- 25 px; the centres of the nine 25 px cells of its 75 px central region) and the
angles 0, 30, ..., 150 deg. Candidate index = position index * 6 + angle index, positions
row-major (v outer, u inner).
"""

from __future__ import annotations

import cv2
import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.window_geometry import (  # noqa: F401 - the candidates' geometry, re-exported here
    ANGLES_DEG,
    GRID_OFFSETS_PX,
    window_candidates,
)

PATCH_PX = 96
"""Side of the square cut around the grasp point in the global image [px] (= mm)."""


def patch_matrix(u_px: float, v_px: float, angle_deg: float, input_px: int, patch_px: int = PATCH_PX) -> np.ndarray:
    """(2, 3) affine map from global-image pixels to patch pixels for grasp (u, v, angle)."""
    scale = input_px / patch_px
    m = cv2.getRotationMatrix2D((float(u_px), float(v_px)), -float(angle_deg), scale)
    c = (input_px - 1) / 2.0
    m[0, 2] += c - u_px
    m[1, 2] += c - v_px
    return m


def extract_patch(
    image: np.ndarray, u_px: float, v_px: float, angle_deg: float, input_px: int, patch_px: int = PATCH_PX
) -> np.ndarray:
    """(input_px, input_px, C) patch of ``image`` (H, W, C) for the grasp (u, v, angle_deg).

    ``u_px``, ``v_px`` [px] are in global-image coordinates; the result has the grasp point at its
    centre and the finger line horizontal.
    """
    if image.ndim not in (2, 3):
        raise InputError(f"image must be (H, W) or (H, W, C), got shape {image.shape}")
    if not (np.isfinite(u_px) and np.isfinite(v_px) and np.isfinite(angle_deg)):
        raise InputError(f"grasp must be finite, got u={u_px!r} v={v_px!r} angle={angle_deg!r}")
    m = patch_matrix(u_px, v_px, angle_deg, input_px, patch_px)
    return cv2.warpAffine(image, m, (input_px, input_px), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def height_above_table_mm(depth_m: np.ndarray) -> np.ndarray:
    """(H, W) float32 height above the table [mm] from a top-down depth image (H, W) [m].

    The table is taken as the median depth (it fills most of every scene's image: the objects
    cover under a fifth of it), so no camera constant is needed; depths below the table plane
    (none on a flat table) give 0."""
    depth_m = np.asarray(depth_m, dtype=np.float32)
    if depth_m.ndim != 2:
        raise InputError(f"depth must be (H, W) [m], got shape {depth_m.shape}")
    return np.clip((np.median(depth_m) - depth_m) * 1000.0, 0.0, None).astype(np.float32)


def network_image(rgb: np.ndarray, depth_m: np.ndarray | None, channels: int) -> np.ndarray:
    """The image a patch network of ``channels`` inputs cuts its patches from: ``rgb`` (H, W, 3)
    uint8 itself for 3, and for 4 with the height above the table appended as a fourth uint8
    channel, 1 mm per level, clipped at 255 mm (the library's tallest object stands 110 mm); the
    depth channel of ``--depth-channel`` (``depth_m`` (H, W) [m] of the same camera is then
    required)."""
    if channels == 3:
        return rgb
    if depth_m is None:
        raise InputError("this network takes the depth channel (4 inputs): give the scene's depth image too")
    depth_m = np.asarray(depth_m)
    if depth_m.shape != rgb.shape[:2]:
        raise InputError(f"depth must be {rgb.shape[:2]} like the rgb image, got {depth_m.shape}")
    height = np.clip(np.rint(height_above_table_mm(depth_m)), 0, 255).astype(np.uint8)
    return np.concatenate([rgb, height[..., None]], axis=2)


def extract_patches(image: np.ndarray, grasps: np.ndarray, input_px: int, patch_px: int = PATCH_PX) -> np.ndarray:
    """(N, input_px, input_px, C) patches for ``grasps`` (N, 3) rows (u, v, angle_deg)."""
    grasps = np.asarray(grasps, dtype=np.float64).reshape(-1, 3)
    return np.stack([extract_patch(image, u, v, a, input_px, patch_px) for u, v, a in grasps])


def footprint_half_extent(angle_deg: float, patch_px: int = PATCH_PX) -> float:
    """Half-width [px] of the axis-aligned box around (u, v) that contains the rotated patch."""
    a = np.deg2rad(angle_deg)
    return 0.5 * patch_px * (abs(np.cos(a)) + abs(np.sin(a)))
