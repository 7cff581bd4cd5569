"""Physics the simulated cell must get right (issue 2), with real MuJoCo trials.

Each trial is the full protocol: pregrasp, descend, close at the set force, lift, hold,
2 vertical end-effector moves, wrist-1 and wrist-2 shakes (about 0.1 s of wall time).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bayesgrasp.sim import Cell, CellConfig, Grasp
from bayesgrasp.sim.camera import world_to_pixel
from bayesgrasp.sim.cell import StabilityConfig
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.protocol import ProtocolConfig
from bayesgrasp.sim.record import DROP_NONE
from bayesgrasp.sim.tactile import VALUES_PER_CONTACT, TactileConfig, strip_contacts, taxel_counts

CENTRE = np.array([[0.5, 0.0, 0.0]])  # workspace centre, yaw 0


def _pixel(cell: Cell, x_m: float, y_m: float) -> tuple[float, float]:
    u, v = world_to_pixel(cell.config.camera, np.array([x_m, y_m, 0.0]), 0.0)[:2]
    return float(u), float(v)


def _cfg(**gripper) -> CellConfig:
    cfg = CellConfig()
    return dataclasses.replace(cfg, gripper=dataclasses.replace(cfg.gripper, **gripper)) if gripper else cfg


@pytest.fixture(scope="module")
def box_cell():
    cell = Cell([get_object("box")])
    return cell, cell.new_scene(0, CENTRE)


@pytest.fixture(scope="module")
def box_centred(box_cell):
    """Centred grasp on the 200 g box, fingers along world x (across its 60 mm side)."""
    cell, scene = box_cell
    u, v = _pixel(cell, 0.5, 0.0)
    return cell.run_trial(scene, Grasp(u, v, 90.0), seed=1)


def test_no_contact_reads_zero():
    quiet = TactileConfig(noise_n=0.0)
    assert np.all(taxel_counts(np.zeros(0), np.zeros(0), quiet) == 0)
    # an empty sensor block (every slot "not found") as the strip reports it in free air
    block = np.zeros((36, VALUES_PER_CONTACT))
    c = strip_contacts(block, np.zeros(3), np.eye(3), "left")
    assert np.all(taxel_counts(c.normal_n, c.s_m, quiet) == 0)
    # with the default reading noise (0.01 N), an unloaded strip reads a few counts at most
    noisy = taxel_counts(np.zeros((100, 1)), np.zeros((100, 1)), TactileConfig(), np.random.default_rng(0))
    assert noisy.max() <= 2 and noisy.sum(axis=-1).max() < 10  # below the metric's failure threshold


def test_grasp_beside_the_object_is_not_lifted_and_reads_zero(box_cell):
    cell, scene = box_cell
    u, v = _pixel(cell, 0.5, 0.09)  # 90 mm to the side of the box centre: only air between the fingers
    rec = cell.run_trial(scene, Grasp(u, v, 90.0), seed=1)
    assert rec.valid, rec.invalid_reason
    assert not rec.truth.lifted
    assert rec.truth.grasped_object == ""
    assert rec.tactile_counts.sum(axis=1).max() < 10  # reading noise only (0.01 N)
    assert np.all(rec.pad_channels[:, :3] == 0) and np.all(np.isnan(rec.pad_channels[:, 3]))


def test_centred_box_reads_symmetric_about_the_middle_taxel():
    """The 70 mm face covers the whole strip: all five taxels loaded, the middle three alike, the
    ends a little lower (the rubber's spread reaches past them) and within 15 % of each other.
    Not exactly equal: how the weight splits between the two pads is statically indeterminate,
    and the noslip solver keeps the split the lift left (here 64 % on the strip), whose moment
    about the pad's width axis tilts the pressure along the strip a little.

    With the original timing (``ProtocolConfig.full()``): the fast protocol closes the fingers
    while the arm still settles from its 0.3 s approach, and noslip then keeps the friction
    couple of that motion (9 N of shear on the strip, the load on taxels 3-4 only; a 0.2 s
    settle before closing removes it): docs/design-notes/physics.md."""
    cell = Cell([get_object("box")], dataclasses.replace(CellConfig(), protocol=ProtocolConfig.full()))
    scene = cell.new_scene(0, CENTRE)
    rec = cell.run_trial(scene, Grasp(*_pixel(cell, 0.5, 0.0), 90.0), seed=1)
    row0 = rec.tactile_counts[0].astype(float)
    assert row0.sum() > 100 and row0.min() > 0.5 * row0.max()
    assert abs(row0[0] - row0[4]) <= 0.15 * row0.max()
    assert abs(row0[1] - row0[3]) <= 0.08 * row0.max()
    assert row0[2] >= max(row0[0], row0[4])


def test_box_grasped_at_its_centre_of_mass_is_stable(box_centred):
    t = box_centred.truth
    print("box at COM: rotation_deg", t.rotation_deg, "slide_mm", t.slide_mm)
    assert box_centred.valid, box_centred.invalid_reason
    assert t.lifted and t.grasped_object == "box"
    assert t.drop_phase == DROP_NONE and t.held.all()
    assert np.all(t.rotation_deg < 2.0)
    assert np.all(t.slide_mm < 2.0)


def test_total_reading_grows_linearly_with_grip_force():
    forces = np.array([20.0, 40.0, 80.0])
    totals = []
    for f in forces:
        cell = Cell([get_object("box")], _cfg(grip_force_n=float(f)))
        scene = cell.new_scene(0, CENTRE)
        u, v = _pixel(cell, 0.5, 0.0)
        rec = cell.run_trial(scene, Grasp(u, v, 90.0), seed=1)
        assert rec.valid and rec.truth.lifted
        totals.append(rec.tactile_counts[0].sum())
    totals = np.array(totals, dtype=float)
    slope, intercept = np.polyfit(forces, totals, 1)
    fit = slope * forces + intercept
    print("grip force", forces, "row-0 total counts", totals)
    assert slope > 0
    assert np.max(np.abs(fit - totals)) < 0.02 * totals.max()
    assert abs(intercept) < 0.05 * totals.max()  # proportional, not just monotone


def test_bar_grasped_50_mm_off_its_centre_of_mass_rotates_or_drops():
    bar = get_object("heavy_bar")
    assert abs(bar.mass_kg - 0.300) < 1e-9 and abs(bar.axial_size_m - 0.130) < 1e-9
    cell = Cell([bar])
    scene = cell.new_scene(0, CENTRE)
    com_x = 0.5 + bar.com_m[0]  # the bar lies along world x at yaw 0
    u, v = _pixel(cell, com_x - 0.050, 0.0)
    rec = cell.run_trial(scene, Grasp(u, v, 0.0), seed=1)  # fingers across the bar
    t = rec.truth
    print("bar 50 mm off COM: rotation_deg", t.rotation_deg, "drop_phase", t.drop_phase)
    assert rec.valid, rec.invalid_reason
    assert t.grasped_object == "heavy_bar"
    dropped = t.drop_phase != DROP_NONE
    assert dropped or np.nanmax(t.rotation_deg) > 10.0


def test_same_seed_gives_bit_identical_tactile_image_and_truth(box_centred):
    cell = Cell([get_object("box")])
    scene = cell.new_scene(0, CENTRE)
    u, v = _pixel(cell, 0.5, 0.0)
    again = cell.run_trial(scene, Grasp(u, v, 90.0), seed=1)
    assert np.array_equal(again.tactile_counts, box_centred.tactile_counts)
    assert again.truth.to_dict() == box_centred.truth.to_dict()
    np.testing.assert_array_equal(again.truth.slide_mm, box_centred.truth.slide_mm)


def test_batched_trials_equal_single_trials(box_cell):
    """Each trial settles on its own measured criterion: neither the batch it runs in nor the
    number of threads changes a bit (a failure beside the box ends its settles early)."""
    cell, scene = box_cell
    grasps = [
        Grasp(*_pixel(cell, 0.5, 0.0), 90.0),
        Grasp(*_pixel(cell, 0.515, 0.01), 60.0),
        Grasp(*_pixel(cell, 0.5, 0.09), 90.0),
    ]
    seeds = [3, 4, 5]
    together = cell.run_trials([scene] * 3, grasps, seeds, nthread=1)
    threaded = cell.run_trials([scene] * 3, grasps, seeds, nthread=2)
    assert len({r.n_steps for r in together}) > 1  # the trials really ran for different lengths
    for g, s, rec, rec2 in zip(grasps, seeds, together, threaded):
        alone = cell.run_trial(scene, g, seed=s)
        for other in (alone, rec2):
            assert np.array_equal(other.tactile_counts, rec.tactile_counts)
            assert other.truth.to_dict() == rec.truth.to_dict()
            assert other.n_steps == rec.n_steps


def test_persistent_batch_gives_the_bits_of_a_batch_that_reloads_the_state_rows(box_cell, monkeypatch):
    """Cell.start_batch keeps one MjData per trial (persistent, faster); a batch that loads each
    trial's state row into a per-thread MjData at every call must give the same bits: the rows
    hold everything the next step depends on (warm start included)."""
    import mujoco.batch

    cell, scene = box_cell
    grasps = [Grasp(*_pixel(cell, 0.5, 0.0), 90.0), Grasp(*_pixel(cell, 0.52, 0.03), 70.0)]
    persistent = cell.run_trials([scene] * 2, grasps, [7, 8], nthread=1)
    real = mujoco.batch.Batch
    made = []

    def reloading(model, nsim, nthread=0, persistent=False):
        made.append(persistent)
        return real(model, nsim, nthread, False)

    monkeypatch.setattr(mujoco.batch, "Batch", reloading)
    reloaded = cell.run_trials([scene] * 2, grasps, [7, 8], nthread=1)
    assert made == [True]
    for a, b in zip(persistent, reloaded):
        assert np.array_equal(a.tactile_counts, b.tactile_counts)
        np.testing.assert_array_equal(a.pad_channels, b.pad_channels)
        assert a.truth.to_dict() == b.truth.to_dict()
        assert a.n_steps == b.n_steps


def test_trials_beyond_one_batch_run_in_several_with_the_same_bits(box_cell, monkeypatch):
    import bayesgrasp.sim.cell as cell_module

    cell, scene = box_cell
    grasps = [
        Grasp(*_pixel(cell, 0.5, 0.0), 90.0),
        Grasp(*_pixel(cell, 0.5, 0.09), 90.0),
        Grasp(*_pixel(cell, 0.51, 0.0), 80.0),
    ]
    one = cell.run_trials([scene] * 3, grasps, [1, 2, 3], nthread=1)
    made = []
    real = cell._simulate
    monkeypatch.setattr(cell_module, "MAX_BATCH_TRIALS", 2)
    monkeypatch.setattr(cell, "_simulate", lambda sc, *a: made.append(len(sc)) or real(sc, *a))
    split = cell.run_trials([scene] * 3, grasps, [1, 2, 3], nthread=1)
    assert made == [2, 1]
    for a, b in zip(one, split):
        assert np.array_equal(a.tactile_counts, b.tactile_counts)
        assert a.truth.to_dict() == b.truth.to_dict()


def test_tactile_noise_is_seeded():
    cfg = dataclasses.replace(CellConfig(), tactile=TactileConfig(noise_n=0.05))
    cell = Cell([get_object("box")], cfg)
    scene = cell.new_scene(0, CENTRE)
    g = Grasp(*_pixel(cell, 0.5, 0.0), 90.0)
    a, b, c = (cell.run_trial(scene, g, seed=s) for s in (5, 5, 6))
    assert np.array_equal(a.tactile_counts, b.tactile_counts)
    assert not np.array_equal(a.tactile_counts, c.tactile_counts)


def test_creep_of_a_stable_grasp_over_a_2_s_hold_stays_below_half_a_mm_per_s():
    cfg = CellConfig()
    cfg = dataclasses.replace(cfg, protocol=dataclasses.replace(cfg.protocol, hold_s=2.0))
    cell = Cell([get_object("box")], cfg)
    scene = cell.new_scene(0, CENTRE)
    rec = cell.run_trial(scene, Grasp(*_pixel(cell, 0.5, 0.0), 90.0), seed=1)
    creep = rec.truth.creep_mm_per_s
    print(f"creep over a 2 s hold: {creep:.4f} mm/s")
    assert rec.truth.lifted
    assert 0.0 <= creep < 0.5


@pytest.mark.parametrize(
    "stability, reason, y_m",
    [
        # the box resting on the table (grasp beside it) sinks microns into it at every read
        (StabilityConfig(max_penetration_m=1e-6), "penetration", 0.09),
        (StabilityConfig(max_speed_m_s=1e-4), "object speed", 0.0),
    ],
)
def test_instability_limits_mark_the_trial_invalid(stability, reason, y_m):
    """The detector is live: with limits tighter than any real trial, the trial is flagged."""
    cell = Cell([get_object("box")], dataclasses.replace(CellConfig(), stability=stability))
    scene = cell.new_scene(0, CENTRE)
    rec = cell.run_trial(scene, Grasp(*_pixel(cell, 0.5, y_m), 90.0), seed=1)
    assert not rec.valid
    assert reason in rec.invalid_reason


def test_global_image_maps_workspace_to_pixels_with_the_arm_out_of_view():
    cell = Cell([get_object("box")])
    x, y = 0.55, -0.08
    scene = cell.new_scene(0, np.array([[x, y, 0.0]]))
    assert scene.rgb.shape == (300, 400, 3) and scene.depth.shape == (300, 400)
    # the box's top face (70 mm up, seen at depth camera height - 70 mm) is a 50 x 60 mm
    # rectangle centred on the projection of its centre: 1 px = 1 mm at the table, and
    # 0.924 / 0.854 px per mm at the top face's height (pinhole)
    top_z = get_object("box").extents_m[2]
    cam_h = cell.config.camera.height_m
    top = (scene.object_mask == 1) & (np.abs(scene.depth - (cam_h - top_z)) < 1e-3)
    vs, us = np.nonzero(top)
    u_exp, v_exp = world_to_pixel(cell.config.camera, np.array([x, y, top_z]), 0.0)
    assert abs(us.mean() - u_exp) < 1.0 and abs(vs.mean() - v_exp) < 1.0
    scale = cam_h / (cam_h - top_z)
    assert abs((us.max() - us.min() + 1) - 50 * scale) <= 2 and abs((vs.max() - vs.min() + 1) - 60 * scale) <= 2
    # everything that is not the object is the table, at the camera height (no arm in view)
    table = scene.object_mask == 0
    assert np.allclose(scene.depth[table], cam_h, atol=2e-3)
    box_top = cam_h - get_object("box").extents_m[2]
    assert abs(float(np.median(scene.depth[~table])) - box_top) < 3e-3


def test_torch_can_be_imported_after_rendering():
    """Mesa's LLVM (EGL software rendering) and triton's clash unless triton loads first;
    Cell preloads it (bayesgrasp.sim.gl.preload_conflicting_llvm). Without that this segfaults."""
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from sim import Cell\n"
        "from bayesgrasp.sim.objects.registry import get_object\n"
        "c = Cell([get_object('box')]); c.new_scene(0, np.array([[0.5, 0.0, 0.0]]))\n"
        "import torch._dynamo\n"
        "print('ok')\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip().endswith("ok"), proc.stderr[-2000:]
