"""The two protocol configurations, the pre-opening from the depth image and the measured
settles (real cell, real MuJoCo)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bayesgrasp.sim import Cell, CellConfig, Grasp
from bayesgrasp.sim.camera import world_to_pixel
from bayesgrasp.sim.gripper import STROKE_M
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.protocol import PROTOCOLS, ProtocolConfig

CENTRE = np.array([[0.5, 0.0, 0.0]])


def _pixel(cell: Cell, x_m: float, y_m: float) -> tuple[float, float]:
    u, v = world_to_pixel(cell.config.camera, np.array([x_m, y_m, 0.0]), 0.0)[:2]
    return float(u), float(v)


@pytest.fixture(scope="module")
def box():
    cells = {
        name: Cell([get_object("box")], dataclasses.replace(CellConfig(), protocol=p)) for name, p in PROTOCOLS.items()
    }
    return cells, cells["fast"].new_scene(0, CENTRE)


def test_registry_names_the_default_and_the_original_timing():
    assert PROTOCOLS["fast"] == ProtocolConfig() == ProtocolConfig.fast()
    full = PROTOCOLS["full"]
    assert full == ProtocolConfig.full() and not full.measured and ProtocolConfig().measured
    assert (full.start, full.preopen, full.approach_height_m, full.settle_min_s, full.settle_max_s) == (
        "home",
        False,
        0.10,
        0.3,
        0.3,
    )


def test_full_protocol_keeps_the_original_segment_lengths(box):
    """5474 physics steps: 2.5 s joint move + 0.3 s, 1 s approach + 0.3 s, 1.25 s close, 1 s lift
    + 0.3 s, 0.5 s hold, two 0.3 s moves + 0.3 s, two 1 s shakes + 0.3 s (2 ms steps)."""
    cells, scene = box
    cell = cells["full"]
    plan, _ = cell.plan(scene, Grasp(*_pixel(cell, 0.5, 0.0), 90.0))
    lengths = {s.name: s.n_max for s in plan.segments}
    assert lengths == {
        "pregrasp": 700,
        "descend": 325,
        "close": 312,
        "lift": 325,
        "hold": 125,
        "ee_move_1": 150,
        "ee_move_2": 150,
        "shake_1": 325,
        "shake_2": 325,
    }
    rec = cell.run_trial(scene, Grasp(*_pixel(cell, 0.5, 0.0), 90.0), seed=1)
    assert rec.n_steps == 5474 and rec.valid


def test_fast_protocol_reads_the_same_stable_grasp(box):
    """Same grasp, same class by the truth and by eq. 1, the same total load on the strip, the
    same slide. Not the same pressure profile: with contacts that stick (noslip, issue 13) a held
    object keeps the friction its loading history left, and the fast protocol closes while the
    arm still settles from its approach, which leaves the centred box's load on taxels 3-4
    (docs/design-notes/physics.md, "A note for the protocol")."""
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.core.truth_class import truth_class_of

    cells, scene = box
    g = Grasp(*_pixel(cells["fast"], 0.5, 0.0), 90.0)
    fast, full = (cells[n].run_trial(scene, g, seed=1) for n in ("fast", "full"))
    assert fast.valid and fast.truth.lifted and fast.truth.drop_phase == -1
    assert fast.n_steps < 0.45 * full.n_steps
    assert int(truth_class_of(fast.truth)) == int(truth_class_of(full.truth)) == 3
    assert score_tactile(fast.tactile_counts).cls == score_tactile(full.tactile_counts).cls == 3
    totals = fast.tactile_counts.sum(axis=1), full.tactile_counts.sum(axis=1)
    assert np.all(np.abs(totals[0] - totals[1]) <= 0.05 * totals[1])
    assert np.max(np.abs(fast.truth.slide_mm - full.truth.slide_mm)) < 0.5


def test_pre_opening_fits_the_box_seen_in_the_depth_image(box):
    """Across the 60 mm side: the pads open to 60 mm plus the margin a side (the depth image
    resolves the top face to a pixel); across the 50 mm side to 50 mm; beside the box: only
    twice the margin; the pregrasp then needs no raise."""
    cells, scene = box
    cell = cells["fast"]
    margin = cell.config.protocol.preopen_margin_m
    for angle, width in ((90.0, 0.060), (0.0, 0.050)):
        plan, pose = cell.plan(scene, Grasp(*_pixel(cell, 0.5, 0.0), angle))
        assert plan.opening.object_width_m == pytest.approx(width, abs=0.003)
        assert plan.opening.width_m == pytest.approx(plan.opening.object_width_m + 2 * margin, abs=1e-9)
        assert plan.opening.pregrasp_z_min_m < pose[2]
        assert plan.finger_start_m == pytest.approx((STROKE_M - plan.opening.width_m) / 2)
    plan, _ = cell.plan(scene, Grasp(*_pixel(cell, 0.5, 0.09), 90.0))
    assert plan.opening.object_width_m == 0.0 and plan.opening.width_m == pytest.approx(2 * margin)


def test_clamped_opening_raises_the_pregrasp_over_what_is_under_a_finger(box):
    """A grasp 80 mm beyond the box centre with the fingers along x: one open finger straddles
    the box's edge (70 mm tall, not a flat surface under it, so the grasp stays low), so the
    fingers open fully and the arm starts with the fingertips above the box."""
    cells, scene = box
    cell = cells["fast"]
    g = Grasp(*_pixel(cell, 0.5 + 0.080, 0.0), 90.0)
    plan, pose = cell.plan(scene, g)
    assert plan.opening.width_m == STROKE_M
    tip_above_box = plan.opening.pregrasp_z_min_m - cell.config.gripper.pad_length_m / 2 - 0.070
    assert tip_above_box == pytest.approx(cell.config.protocol.fingertip_clearance_m, abs=0.002)
    p_start, _ = cell.kinematics.fk(plan.q_start)
    assert p_start[2] >= plan.opening.pregrasp_z_min_m - 1e-9
    assert pose[2] < 0.03  # the grasp itself is low, beside the box
    rec = cell.run_trial(scene, g, seed=1)
    assert rec.valid, rec.invalid_reason


def test_measured_settles_end_early_when_at_rest_and_at_the_cap_otherwise(box):
    cells, scene = box
    cell = cells["fast"]
    proto = cell.config.protocol
    cap = int(round(proto.settle_max_s / cell.model.opt.timestep))
    plan, _ = cell.plan(scene, Grasp(*_pixel(cell, 0.5, 0.0), 90.0))
    res = cell._simulate([scene], [plan], [1], 1, None)[0]
    seg = {s.name: s for s in plan.segments}
    settles = {name: length - seg[name].n_motion * proto.control_substeps for name, (_, length) in res.segments.items()}
    assert settles["shake_2"] < cap  # a held box comes to rest after the shake
    assert all(0 <= settles[n] <= cap for n in ("descend", "lift", "ee_move_1", "ee_move_2", "shake_1"))
    strict = dataclasses.replace(proto, settle_object_m_s=0.0)  # nothing is ever at rest: every settle capped
    cell2 = Cell([get_object("box")], dataclasses.replace(CellConfig(), protocol=strict))
    plan2, _ = cell2.plan(scene, Grasp(*_pixel(cell2, 0.5, 0.0), 90.0))
    res2 = cell2._simulate([scene], [plan2], [1], 1, None)[0]
    seg2 = {s.name: s for s in plan2.segments}
    for name in ("descend", "ee_move_1", "shake_2"):
        assert res2.segments[name][1] == seg2[name].n_max * proto.control_substeps


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"start": "table"}, "start must be one of"),
        ({"settle_min_s": 0.3, "settle_max_s": 0.2}, "settle_max_s"),
        ({"approach_scaling": 2.0}, "approach_scaling"),
        ({"preopen_margin_m": -0.001}, "preopen_margin_m"),
        ({"swing_start_deg": (45.0, -110.0, 110.0)}, r"swing_start_deg must be None or six joint angles"),
        ({"swing_start_deg": (45.0, -110.0, 110.0, -90.0, -90.0, float("nan"))}, "got"),
    ],
)
def test_config_rejects_bad_values(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ProtocolConfig(**kwargs)
