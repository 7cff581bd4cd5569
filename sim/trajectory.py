"""Joint-space reference trajectories sampled at the control period.

Every segment returns (q (n, 6) [rad], qd (n, 6) [rad/s]) for n control samples after its
start. Segments are smooth (minimum-jerk or Hann-windowed sines) so that the references the
servos track have continuous velocity, and each is checked against the UR5's 180 deg/s
joint speed limit by :func:`check_speed`.
"""

from __future__ import annotations

import math

import numpy as np

from bayesgrasp.core import fpmath
from bayesgrasp.core.errors import SimulationError
from bayesgrasp.sim.kinematics import ArmKinematics
from bayesgrasp.sim.ur5 import SPEED_LIMIT_RAD_S


def _n(duration_s: float, dt_s: float) -> int:
    return max(1, int(round(duration_s / dt_s)))


def min_jerk(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-jerk phase s (n,) in (0, 1] and its rate ds/dtau for tau = 1/n ... 1."""
    tau = np.arange(1, n + 1) / n
    # fpmath.power: NumPy's own ``**`` for exponents other than 2 is CPU-dependent (core/fpmath.py)
    t3, t4, t5 = fpmath.power(tau, 3), fpmath.power(tau, 4), fpmath.power(tau, 5)
    s = 10 * t3 - 15 * t4 + 6 * t5
    ds = 30 * tau**2 - 60 * t3 + 30 * t4
    return s, ds


def trapezoid(length: float, accel: float, speed: float, dt_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The UR controller's profile for a move of ``length`` (m or rad, > 0) at acceleration
    ``accel`` and speed ``speed`` (``movel``/``movej``'s a and v): constant acceleration, cruise,
    constant deceleration (a triangle when the move is too short to reach ``speed``).

    Returns (s (n,) phase in (0, 1] at t = dt ... T, ds/dt (n,) [1/s], T [s]); T is rounded up to
    whole control periods and the profile stretched to it (acceleration at most ``accel``)."""
    if not (length > 0 and accel > 0 and speed > 0):
        raise ValueError(f"trapezoid needs length, accel, speed > 0, got {length}, {accel}, {speed}")
    t_acc = speed / accel
    if accel * t_acc * t_acc >= length:  # triangle: never reaches the cruise speed
        t_acc = math.sqrt(length / accel)
        total = 2 * t_acc
    else:
        total = 2 * t_acc + (length - accel * t_acc * t_acc) / speed
    n = max(1, int(math.ceil(total / dt_s - 1e-9)))
    scale = total / (n * dt_s)  # <= 1: the stretched profile is a little slower
    t = np.arange(1, n + 1) * dt_s * scale
    v_peak = accel * t_acc
    pos = np.where(
        t < t_acc,
        0.5 * accel * t * t,
        np.where(
            t <= total - t_acc,
            0.5 * accel * t_acc * t_acc + v_peak * (t - t_acc),
            length - 0.5 * accel * (total - t) ** 2,
        ),
    )
    vel = np.where(t < t_acc, accel * t, np.where(t <= total - t_acc, v_peak, accel * (total - t)))
    pos[-1] = length
    return pos / length, vel * scale / length, n * dt_s


def joint_swing(
    q0: np.ndarray, joint: int, target_rad: float, accel: float, speed: float, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """One joint from q0[joint] to ``target_rad`` on the ``trapezoid`` profile (a ``movej`` of
    one joint at a [rad/s^2], v [rad/s]); (q (n, 6), qd (n, 6))."""
    q0 = np.asarray(q0, float)
    delta = float(target_rad - q0[joint])
    s, ds, _ = trapezoid(abs(delta), accel, speed, dt_s)
    q = np.repeat(q0[None], len(s), 0)
    qd = np.zeros_like(q)
    q[:, joint] += s * delta
    qd[:, joint] = ds * delta
    return q, qd


def hold(q: np.ndarray, duration_s: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Stay at q (6,) for ``duration_s``."""
    n = _n(duration_s, dt_s)
    return np.repeat(np.asarray(q, float)[None], n, 0), np.zeros((n, len(q)))


def joint_move(q0: np.ndarray, q1: np.ndarray, duration_s: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-jerk move from q0 to q1 (6,) in ``duration_s``."""
    n = _n(duration_s, dt_s)
    s, ds = min_jerk(n)
    dq = np.asarray(q1, float) - np.asarray(q0, float)
    return q0 + s[:, None] * dq, (ds[:, None] * dq) / duration_s


def cartesian_lines(
    kin: ArmKinematics,
    q_start: np.ndarray,
    waypoints: list[np.ndarray],
    rot: np.ndarray,
    durations_s: list[float | tuple[float, float]],
    dt_s: float,
    turns_rad: list[float] | None = None,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """TCP along straight lines waypoints[0] -> waypoints[1] -> ... [m] with fixed orientation,
    each with minimum-jerk timing over its duration, or, where ``durations_s`` holds a pair
    (accel [m/s^2], speed [m/s]), on the UR controller's ``trapezoid`` profile (``movel``); one
    (q, qd) per line.

    ``turns_rad`` (one per line, optional): the tool turns about the world's vertical by that
    angle along the line, in step with the position (a ``movel`` to a pose of another yaw
    interpolates the orientation on the same phase); each line starts at the orientation the
    line before ended with (``rot`` turned by the turns so far). For a top-down tool the TCP lies
    on the wrist-3 axis, so a turn moves wrist 3 alone.

    ``q_start`` must be the configuration at waypoints[0]. Every sample of every line is solved
    in closed form in one vectorised call (vertical lines: ``ArmKinematics.ik_vertical``,
    anchored at ``q_start``), on the branch
    of ``q_start`` (the configuration at waypoints[0]) and wrapped to within pi of it: the TCP
    is on the lines to rounding error (tests: 1e-9 m), not just at a few knots. Velocities are
    backward differences of the solutions, the first of each line from the end of the one
    before (of the first from ``q_start``).
    """
    turns = [0.0] * (len(waypoints) - 1) if turns_rad is None else [float(t) for t in turns_rad]
    if len(turns) != len(waypoints) - 1:
        raise ValueError(f"turns_rad: one per line ({len(waypoints) - 1}), got {len(turns)}")
    pts, sizes, yaws, yaw0 = [], [], [], 0.0
    for p0, p1, dur, turn in zip(waypoints[:-1], waypoints[1:], durations_s, turns):
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        if isinstance(dur, tuple):
            s, _, _ = trapezoid(float(np.linalg.norm(p1 - p0)), dur[0], dur[1], dt_s)
        else:
            s, _ = min_jerk(_n(dur, dt_s))
        pts.append(p0[None] + s[:, None] * (p1 - p0)[None])
        yaws.append(yaw0 + s * turn)
        yaw0 += turn
        sizes.append(len(s))
    pts = np.concatenate(pts)
    start = np.asarray(waypoints[0], float)
    if any(turns):
        yaw = np.concatenate(yaws)
        c, sn = np.cos(yaw), np.sin(yaw)
        rz = np.zeros((len(yaw), 3, 3))
        rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, -sn, sn, c, 1.0
        q_all = kin.ik_batch(pts, rz @ np.asarray(rot, float), q_start)
    elif np.all(pts[:, :2] == start[:2]):  # vertical lines from q_start: planar joints only
        q_all = kin.ik_vertical(np.vstack([start, pts]), rot, q_start, q_first=q_start)[1:]
    else:
        q_all = kin.ik_batch(pts, rot, q_start)
    out, prev, i = [], np.asarray(q_start, float), 0
    for n in sizes:
        q = q_all[i : i + n]
        out.append((q, np.diff(np.vstack([prev, q]), axis=0) / dt_s))
        prev, i = q[-1], i + n
    return out


def cartesian_line(
    kin: ArmKinematics,
    q_start: np.ndarray,
    p0: np.ndarray,
    p1: np.ndarray,
    rot: np.ndarray,
    duration_s: float,
    dt_s: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One straight line p0 -> p1 (``cartesian_lines``); (q (n, 6), qd (n, 6))."""
    return cartesian_lines(kin, q_start, [p0, p1], rot, [duration_s], dt_s)[0]


def joint_shake(
    q0: np.ndarray, joint: int, amplitude_rad: float, frequency_hz: float, cycles: int, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Oscillate one joint about q0: A sin(2 pi f t) under a Hann window, ``cycles`` periods.

    The window makes the shake start and end at rest; the peak speed is below 2 pi f A.
    """
    duration = cycles / frequency_hz
    n = _n(duration, dt_s)
    t = np.arange(1, n + 1) * dt_s
    w = 0.5 * (1 - np.cos(2 * np.pi * t / duration))
    dw = 0.5 * (2 * np.pi / duration) * np.sin(2 * np.pi * t / duration)
    om = 2 * np.pi * frequency_hz
    x = amplitude_rad * np.sin(om * t) * w
    xd = amplitude_rad * (om * np.cos(om * t) * w + np.sin(om * t) * dw)
    q = np.repeat(np.asarray(q0, float)[None], n, 0)
    qd = np.zeros_like(q)
    q[:, joint] += x
    qd[:, joint] = xd
    return q, qd


def check_speed(qd: np.ndarray, what: str, limit_rad_s: float = SPEED_LIMIT_RAD_S) -> None:
    """Raise SimulationError if any reference joint speed exceeds the limit."""
    peak = float(np.max(np.abs(qd))) if qd.size else 0.0
    if peak > limit_rad_s * (1 + 1e-9):
        raise SimulationError(
            f"{what}: reference joint speed {np.degrees(peak):.0f} deg/s exceeds the UR5 limit "
            f"{np.degrees(limit_rad_s):.0f} deg/s; make the motion slower"
        )
