"""Random, non-overlapping object placements in the workspace (seeded)."""

from __future__ import annotations

import numpy as np

from sim.errors import InputError
from sim.objects.model import ObjectModel


def _corners(center: np.ndarray, half: np.ndarray, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * half
    return center + local @ rot.T


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test of two convex polygons (4, 2)."""
    for poly in (a, b):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def sample_placement(
    objects: tuple[ObjectModel, ...],
    center_xy_m: tuple[float, float],
    size_xy_m: tuple[float, float],
    rng: np.random.Generator,
    margin_m: float = 0.010,
    max_tries: int = 2000,
) -> np.ndarray:
    """(n, 3) planar poses (x [m], y [m], yaw [rad]) of the objects' footprints.

    Each footprint (the bounding box in the resting pose, plus ``margin_m``) lies wholly
    inside the workspace and overlaps no other. Raises InputError when no placement is
    found in ``max_tries`` draws (the objects do not fit).
    """
    poses: list[np.ndarray] = []
    polys: list[np.ndarray] = []
    cx, cy = center_xy_m
    hx, hy = size_xy_m[0] / 2, size_xy_m[1] / 2
    for obj in objects:
        half = np.asarray(obj.extents_m[:2], float) / 2 + margin_m
        for _ in range(max_tries):
            yaw = rng.uniform(-np.pi, np.pi)
            xy = np.array([rng.uniform(cx - hx, cx + hx), rng.uniform(cy - hy, cy + hy)])
            poly = _corners(xy, half, yaw)
            if np.any(np.abs(poly[:, 0] - cx) > hx) or np.any(np.abs(poly[:, 1] - cy) > hy):
                continue
            if any(_overlap(poly, p) for p in polys):
                continue
            poses.append(np.array([xy[0], xy[1], yaw]))
            polys.append(poly)
            break
        else:
            raise InputError(
                f"could not place {len(objects)} objects without overlap in the "
                f"{size_xy_m[0] * 1e3:.0f} x {size_xy_m[1] * 1e3:.0f} mm workspace; use fewer objects"
            )
    return np.array(poses)
