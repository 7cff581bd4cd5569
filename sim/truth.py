"""The simulator's ground truth of one trial, from its reads (issue 26: Cell's truth, as public
API): which object was grasped, whether it was lifted, when it dropped, its rotation and slide in
the grip through the actions and its creep during the hold (``bayesgrasp.sim.record.Truth``); the
truth classes are ``bayesgrasp.core.truth_class``."""

from __future__ import annotations

import math

import numpy as np

from bayesgrasp.sim.protocol import READS, ProtocolConfig
from bayesgrasp.sim.reading import SimRead
from bayesgrasp.sim.record import DROP_LIFT, DROP_NONE, Truth


def trial_truth(
    reads: dict[str, SimRead], object_names: tuple[str, ...], protocol: ProtocolConfig
) -> tuple[Truth, np.ndarray]:
    """The trial's ``Truth`` and its (5, 5) int32 tactile counts (rows: the ``READS``), from its
    reads by name (``SimResult.reads``) in a cell holding ``object_names``."""
    close = reads["close"]
    k = grasped_index(close)
    rows = [reads[r] for r in READS]
    counts = np.stack([r.counts for r in rows]).astype(np.int32)
    nan4 = np.full(4, np.nan)
    if k < 0:
        truth = Truth(False, "", DROP_NONE, nan4, nan4.copy(), float("nan"), np.zeros(5, bool))
        return truth, counts
    held = np.array([r.pad_contact[k].any() for r in rows])
    # lifted: at the row-0 read the object touches a pad and the material point that was
    # under the TCP when the fingers closed has come up at least half the lift height: the
    # gripper carried the grasped part, whether the object hangs below it (a grasp far from
    # the centre of mass pivots in the lift), or one end still rests on the table. (The
    # height of the object's origin, tested before, called such grasps "not lifted" even
    # when the strip read them and they fell only during the actions, which eq. 1 calls a
    # fall.) An object the fingers slid off, or left on the table, is not lifted.
    local = close.obj_rot[k].T @ (close.tcp_pos - close.obj_pos[k])
    grasped_point_z = (rows[0].obj_pos[k] + rows[0].obj_rot[k] @ local)[2]
    rise = grasped_point_z - close.tcp_pos[2]
    lifted = bool(held[0] and rise > 0.5 * protocol.lift_height_m)

    def rel(rd: SimRead) -> tuple[np.ndarray, np.ndarray]:
        r_rel = rd.tcp_rot.T @ rd.obj_rot[k]
        p_rel = rd.tcp_rot.T @ (rd.obj_pos[k] - rd.tcp_pos)
        return r_rel, p_rel

    def slide_of(rd: SimRead, ref: SimRead) -> float:
        # the material point that was under the TCP at ``ref``
        r0, p0 = rel(ref)
        local = r0.T @ (-p0)
        r1, p1 = rel(rd)
        return float(np.linalg.norm(p1 + r1 @ local))

    rot, slide = nan4.copy(), nan4.copy()
    drop = DROP_NONE
    creep = float("nan")
    if not lifted:
        drop = DROP_LIFT
    else:
        r0, _ = rel(rows[0])
        for a in range(4):
            if not held[a + 1]:
                drop = a + 1
                break
            r1, _ = rel(rows[a + 1])
            rot[a] = rotation_angle_deg(r1 @ r0.T)
            slide[a] = 1e3 * slide_of(rows[a + 1], rows[0])
        hold_s = protocol.hold_s
        if hold_s > 0:
            creep = 1e3 * slide_of(rows[0], reads["hold_start"]) / hold_s
    name = object_names[k]
    return Truth(lifted, name, drop, rot, slide, creep, held), counts


def grasped_index(close: SimRead) -> int:
    """The object (0-based) the fingers closed on, read at the close: among the objects touching
    both pads, the one nearest the TCP; -1 for none."""
    both = close.pad_contact.all(axis=1)
    if not both.any():
        return -1
    cand = np.nonzero(both)[0]
    dist = np.linalg.norm(close.obj_pos[cand] - close.tcp_pos, axis=1)
    return int(cand[np.argmin(dist)])


def rotation_angle_deg(r: np.ndarray) -> float:
    """The angle [deg] of rotation matrix ``r``."""
    c = (np.trace(r) - 1.0) / 2.0
    return math.degrees(math.acos(min(1.0, max(-1.0, float(c)))))  # scalar: the C library (core/fpmath.py)
