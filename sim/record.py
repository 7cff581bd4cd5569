"""Plain records of a simulated grasp: the grasp, the scene, the trial result and its truth."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bayesgrasp.core.errors import InputError

DROP_NONE = -1  # never dropped (or nothing was grasped)
DROP_LIFT = 0  # grasped at closing but not lifted


@dataclass(frozen=True)
class Grasp:
    """A grasp in the global image: pixel (u_px right, v_px down) and finger-line angle [deg].

    The angle is measured from +u towards -v; the gripper is symmetric, so it is taken
    modulo 180 (``angle_deg`` keeps the value given; ``angle_mod_deg`` is in [0, 180)).
    """

    u_px: float
    v_px: float
    angle_deg: float

    def validate(self, width_px: int, height_px: int) -> Grasp:
        """Return self, or raise InputError naming the bad value and the allowed range."""
        for name, val in (("u", self.u_px), ("v", self.v_px), ("angle-deg", self.angle_deg)):
            if not isinstance(val, (int, float, np.floating, np.integer)) or not math.isfinite(float(val)):
                raise InputError(f"grasp {name} must be a finite number, got {val!r}")
        if not 0 <= self.u_px <= width_px - 1:
            raise InputError(f"grasp u must be in [0, {width_px - 1}] px (image width {width_px}), got {self.u_px:g}")
        if not 0 <= self.v_px <= height_px - 1:
            raise InputError(
                f"grasp v must be in [0, {height_px - 1}] px (image height {height_px}), got {self.v_px:g}"
            )
        return self

    @property
    def angle_mod_deg(self) -> float:
        return float(self.angle_deg) % 180.0


@dataclass(frozen=True)
class Scene:
    """A settled placement, imaged once; many trials start from its state.

    state: (nstate,) MuJoCo mjSTATE_INTEGRATION vector (arm at home, gripper open).
    rgb: (H, W, 3) uint8. depth: (H, W) float32 camera-axis depth [m].
    object_mask: (H, W) uint8, 0 = table, k = object k-1. object_poses: (n_obj, 7) settled
    (x, y, z [m], qw, qx, qy, qz). seed: the placement seed.
    """

    state: np.ndarray
    rgb: np.ndarray
    depth: np.ndarray
    object_mask: np.ndarray
    object_poses: np.ndarray
    object_names: tuple[str, ...]
    seed: int


@dataclass(frozen=True)
class Truth:
    """What really happened, from the simulator.

    lifted: at the row-0 read the object touches a pad and the material point that was under
    the TCP at closing has come up at least half the lift height (the gripper carried the
    grasped part, even if the object hangs below it or one end still rests on the table).
    grasped_object: the object
    touching both pads when the fingers had closed ('' if none). drop_phase: -1 never
    dropped / nothing grasped, 0 lost during the lift, k = 1..4 lost during action k.
    rotation_deg, slide_mm: (4,) the object's rotation and the slide of the material point
    under the TCP, relative to the fingers, after each action compared with row 0; NaN once
    the object has dropped. creep_mm_per_s: slide rate over the hold before row 0 (NaN if
    not lifted). held: (5,) object in contact with a pad at each read.
    """

    lifted: bool
    grasped_object: str
    drop_phase: int
    rotation_deg: np.ndarray
    slide_mm: np.ndarray
    creep_mm_per_s: float
    held: np.ndarray

    def to_dict(self) -> dict:
        def _f(x):
            return None if not math.isfinite(float(x)) else round(float(x), 4)

        return {
            "lifted": bool(self.lifted),
            "grasped_object": self.grasped_object,
            "drop_phase": int(self.drop_phase),
            "rotation_deg": [_f(x) for x in self.rotation_deg],
            "slide_mm": [_f(x) for x in self.slide_mm],
            "creep_mm_per_s": _f(self.creep_mm_per_s),
            "held": [bool(x) for x in self.held],
        }


@dataclass(frozen=True)
class TrialRecord:
    """One trial: inputs, tactile image, truth, validity and timings.

    tactile_counts: (5, 5) int32, rows = reads (0 after the lift, 1-4 after each action),
    columns = taxels (0 nearest the palm). pose_world: (7,) TCP target at the grasp.
    pad_channels: (5, 4) float32, rows = the same 5 reads, columns = ``PAD_CHANNELS`` (shear
    along / across the strip [N], twist about the pad normal [N mm], centre of pressure across
    the pad [mm]); NaN where the trial was not simulated. rgb/depth: the scene's images
    (shared, not copied).
    """

    grasp: Grasp
    pose_world: np.ndarray
    tactile_counts: np.ndarray
    truth: Truth
    valid: bool
    invalid_reason: str
    seed: int
    scene_seed: int
    sim_time_s: float
    wall_time_s: float
    n_steps: int
    pad_channels: np.ndarray = field(repr=False, default=None)
    rgb: np.ndarray = field(repr=False, default=None)
    depth: np.ndarray = field(repr=False, default=None)
    off_target: str = ""
    """The object the fingers closed on instead of the trial's target, when ``Cell.run_trials``
    was given targets and stopped the trial at its close for it: its reads after the close were
    not simulated, so its tactile image and truth say nothing of the grasp past the close (Table
    I counts such an attempt as a neighbour lifted, whatever the shakes would have done); ''
    otherwise."""

    def to_dict(self) -> dict:
        """JSON-ready summary (no images)."""
        return {
            "grasp": {
                "u_px": float(self.grasp.u_px),
                "v_px": float(self.grasp.v_px),
                "angle_deg": float(self.grasp.angle_deg),
            },
            "pose_world": [round(float(x), 6) for x in self.pose_world],
            "tactile_counts": self.tactile_counts.astype(int).tolist(),
            "pad_channels": None
            if self.pad_channels is None
            else [
                [None if not math.isfinite(float(v)) else round(float(v), 4) for v in row] for row in self.pad_channels
            ],
            "truth": self.truth.to_dict(),
            "valid": bool(self.valid),
            "invalid_reason": self.invalid_reason,
            "seed": int(self.seed),
            "scene_seed": int(self.scene_seed),
            "sim_time_s": round(float(self.sim_time_s), 4),
            "wall_time_s": round(float(self.wall_time_s), 4),
            "n_steps": int(self.n_steps),
            **({"off_target": self.off_target} if self.off_target else {}),
        }
