"""Top-down RGB-D camera, RealSense D435-like, and pixel <-> world conversions.

How the global image is made: the paper's global image is 400 x 300 px over the 400 x 300
mm workspace. A D435 colour stream at 1280 x 720 has square pixels with a focal length of
about 924 px (HFOV 69.4 deg, VFOV 42.5 deg). Mounted ``height_m = 0.924`` m above the table
looking straight down, that sensor sees the table at exactly 1 px per mm, and the central
400 x 300 px crop of its image is the workspace. A pinhole crop of the centre equals a
camera with the same focal length and a smaller field of view, so we render that crop
directly: 400 x 300 px, fovy = 2 atan(150 / 924) (18.5 deg). Objects above the table
appear slightly larger (perspective), as on the real camera; grasps are deprojected with
the depth image, so this is exact.

Image axes: u (columns) grows along world -y, v (rows) along world -x: the top of the
image is the far side of the table, seen from the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from bayesgrasp.core.errors import InputError


@dataclass(frozen=True)
class CameraConfig:
    """Camera intrinsics and mounting.

    width_px, height_px: image size. focal_px: focal length [px] (square pixels).
    height_m: camera above the table top [m]. center_xy_m: the point under the camera,
    the workspace centre [m].
    """

    width_px: int = 400
    height_px: int = 300
    focal_px: float = 924.0
    height_m: float = 0.924
    center_xy_m: tuple[float, float] = (0.5, 0.0)

    def __post_init__(self) -> None:
        if self.width_px < 8 or self.height_px < 8:
            raise InputError("camera image must be at least 8 x 8 px")
        if not (self.focal_px > 0 and self.height_m > 0.11):
            raise InputError("focal_px must be > 0 and height_m above the D435's 0.11 m minimum range")

    @property
    def fovy_deg(self) -> float:
        """Vertical field of view [deg]."""
        return math.degrees(2 * math.atan(self.height_px / 2 / self.focal_px))  # the C library (core/fpmath.py)

    @property
    def principal_point_px(self) -> tuple[float, float]:
        """(cx, cy): the optical axis in pixel coordinates (pixel centres at integers)."""
        return (self.width_px - 1) / 2.0, (self.height_px - 1) / 2.0

    @property
    def mm_per_px_at_table(self) -> float:
        """Table-plane resolution [mm/px]."""
        return 1e3 * self.height_m / self.focal_px


# camera x axis (image right) = world -y, camera y axis (image up) = world +x; looks along -z
CAMERA_XYAXES = (0.0, -1.0, 0.0, 1.0, 0.0, 0.0)


def add_camera(spec: mujoco.MjSpec, cfg: CameraConfig, table_top_z_m: float, name: str = "top") -> None:
    """Add the top-down camera to the world body."""
    cx, cy = cfg.center_xy_m
    cam = spec.worldbody.add_camera(name=name, pos=[cx, cy, table_top_z_m + cfg.height_m], fovy=cfg.fovy_deg)
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = list(CAMERA_XYAXES)


def pixel_to_world(cfg: CameraConfig, u: float, v: float, depth_m: float, table_top_z_m: float) -> np.ndarray:
    """World point (3,) [m] seen at pixel (u, v) with camera-axis depth ``depth_m`` [m]."""
    cx, cy = cfg.principal_point_px
    # camera frame: x right (u), y up (-v), z backwards; the point is at -depth along z
    xc = (u - cx) * depth_m / cfg.focal_px
    yc = -(v - cy) * depth_m / cfg.focal_px
    wx = cfg.center_xy_m[0] + yc  # camera y -> world +x
    wy = cfg.center_xy_m[1] - xc  # camera x -> world -y
    wz = table_top_z_m + cfg.height_m - depth_m
    return np.array([wx, wy, wz])


def world_to_pixel(cfg: CameraConfig, point: np.ndarray, table_top_z_m: float) -> tuple[float, float]:
    """Pixel (u, v) where world point (3,) [m] appears."""
    depth = table_top_z_m + cfg.height_m - point[2]
    xc = -(point[1] - cfg.center_xy_m[1])
    yc = point[0] - cfg.center_xy_m[0]
    cx, cy = cfg.principal_point_px
    return cx + xc * cfg.focal_px / depth, cy - yc * cfg.focal_px / depth


def image_angle_to_world_yaw(angle_deg: float) -> float:
    """World yaw [rad] of the gripper x axis for a grasp angle in the image.

    The grasp angle is the finger line's direction from +u towards -v. In the world that
    line is (sin a, -cos a, 0); the gripper y (closing) axis lies on it, so its x axis
    points along (cos a, sin a, 0): yaw = a.
    """
    return float(np.deg2rad(angle_deg))
