"""Physics fidelity of the contact model (issue 13): pads, friction, twist, pad channels, randomisation.

Real MuJoCo trials (the full protocol) on the library objects; about 40 s in all.
"""

from __future__ import annotations

import numpy as np
import pytest

from bayesgrasp.core.constants import PAD_CHANNELS, RANDOMIZATION_PARAMETERS
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import TwistMetricConfig, score_tactile, score_tactile_twist
from bayesgrasp.sim import Cell, CellConfig, Grasp
from bayesgrasp.sim.camera import world_to_pixel
from bayesgrasp.sim.gripper import GripperConfig
from bayesgrasp.sim.objects.materials import MATERIALS, rubber_friction
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.randomize import DomainSample, RandomizationConfig, applied
from bayesgrasp.sim.scene import element_torsional_m

CENTRE = np.array([[0.5, 0.0, 0.0]])  # workspace centre, yaw 0: objects lie along world x


def _grasp_at(cell: Cell, scene, along_m: float, angle_deg: float = 0.0) -> Grasp:
    """A grasp ``along_m`` from the object's centre of mass along its axis (world x at yaw 0)."""
    obj = cell.cell_model.objects[0]
    p = scene.object_poses[0]
    u, v = world_to_pixel(cell.config.camera, p[:3] + np.array([obj.com_m[0] + along_m, 0.0, 0.0]), 0.0)[:2]
    return Grasp(float(u), float(v), angle_deg)


@pytest.fixture(scope="module")
def bar():
    cell = Cell([get_object("metal_bar")])
    scene = cell.new_scene(0, CENTRE)
    offsets = (-0.03, 0.0, 0.03, 0.06)
    recs = cell.run_trials([scene] * len(offsets), [_grasp_at(cell, scene, o) for o in offsets], [0, 1, 2, 3])
    return cell, scene, dict(zip(offsets, recs))


# --------------------------------------------------------------------------- the pad model
def test_element_grid_twist_lever_matches_a_uniformly_pressed_patch():
    """A flat 22 x 21 mm patch (the 25 mm bar's face on the pad) resists a twist with the mean
    lever arm of its pressure; the plain pad's elements under it reproduce it to 10 %, where
    the corners of the overlap (MuJoCo's box-box contact points) overstate it by 85 %."""
    cfg = GripperConfig()
    el = cfg.element_positions_m(strip=False)
    lo, hi = -0.002, 0.019  # the face's extent along the pad at the lowest grasp (s, m)
    on = el[(el[:, 1] >= lo - 1e-9) & (el[:, 1] <= hi + 1e-9)]
    c = on.mean(axis=0)
    grid = np.mean(np.linalg.norm(on - c, axis=1))
    xs, ss = np.meshgrid(np.linspace(-0.011, 0.011, 221), np.linspace(lo, hi, 211))
    uniform = np.mean(np.hypot(xs - xs.mean(), ss - ss.mean()))
    corners = np.hypot(0.011, (hi - lo) / 2)
    print(
        f"mean lever arm: uniform patch {uniform * 1e3:.2f} mm, elements {grid * 1e3:.2f} mm, corners {corners * 1e3:.2f} mm"
    )
    assert abs(grid - uniform) < 0.1 * uniform
    assert corners > 1.7 * uniform


def test_strip_elements_cover_the_taxels_on_a_narrow_band():
    cfg = GripperConfig()
    strip = cfg.element_positions_m(strip=True)
    assert np.allclose(np.unique(strip[:, 1]), np.arange(-0.016, 0.0161, 0.004))
    assert np.all(np.abs(strip[:, 0]) <= cfg.strip_width_m / 2)
    assert len(cfg.element_positions_m(strip=False)) == 15


def test_torsional_friction_follows_mu_and_the_contact_spot():
    mu, rho, margin = 0.7, 0.008, 0.001
    flat = element_torsional_m(mu, rho, margin, float("inf"))
    assert flat == pytest.approx(2 / 3 * mu * np.sqrt(rho * margin))
    assert element_torsional_m(2 * mu, rho, margin, float("inf")) == pytest.approx(2 * flat)
    curved = element_torsional_m(mu, rho, margin, 0.010)  # a 20 mm barrel: a smaller spot
    assert curved < flat


def test_materials_give_every_library_object_its_surface_friction():
    for name, (material, mu) in {
        "screw": ("steel", 0.7),
        "metal_bar": ("aluminium", 0.7),
        "yogurt": ("plastic", 0.8),
        "lays": ("paperboard", 0.6),
        "shaving_foam": ("tinplate", 0.7),
    }.items():
        obj = get_object(name)
        assert obj.material == material and obj.friction[0] == mu == MATERIALS[material].mu_rubber, name
    with pytest.raises(InputError, match="unknown material 'glass'"):
        rubber_friction("glass")


# --------------------------------------------------------------------------- grasps
def test_centred_grasp_holds_still_and_a_far_one_pivots(bar):
    _, _, recs = bar
    centred, far = recs[0.0].truth, recs[0.06].truth
    print("bar centred: rotation", centred.rotation_deg, "slide", centred.slide_mm, "; 60 mm off:", far.rotation_deg)
    assert centred.lifted and np.nanmax(centred.rotation_deg) < 1.0
    assert np.nanmax(centred.slide_mm) < 1.0  # the stiffer pad contact: under 1 mm over the 4 actions
    assert far.lifted and np.nanmax(far.rotation_deg) > 10.0


def test_misaligned_centred_grasp_of_a_tube_does_not_ratchet():
    """With the noslip solver a contact loaded below its friction limit sticks: a tennis tube
    grasped at its centre of mass with the fingers 5 or 12 deg off across turns < 2 deg (it
    twisted 10 deg, a bit more with every shake, with soft contacts alone)."""
    cell = Cell([get_object("tennis_container")])
    scene = cell.new_scene(0, CENTRE)
    recs = cell.run_trials([scene] * 2, [_grasp_at(cell, scene, 0.0, a) for a in (5.0, 12.0)], [0, 1])
    for r in recs:
        assert r.valid and r.truth.lifted
        assert np.nanmax(r.truth.rotation_deg) < 2.0, r.truth.rotation_deg
        assert abs(r.truth.creep_mm_per_s) < 0.05


def test_pad_channels_see_the_twist_of_an_off_centre_grasp(bar):
    """The twist about the pad normal carries the load torque: about zero at the centre of mass,
    of opposite signs 30 mm either side, never more than m g d."""
    cell, _, recs = bar
    w = cell.cell_model.objects[0].mass_kg * 9.81
    rows = {k: r.pad_channels for k, r in recs.items()}
    for r in rows.values():
        assert r.shape == (5, len(PAD_CHANNELS)) and r.dtype == np.float32
    i = PAD_CHANNELS.index("twist_n_mm")
    assert np.all(np.abs(rows[0.0][:, i]) < 5.0)
    lo, hi = rows[-0.03][:, i], rows[0.03][:, i]
    assert np.all(np.sign(lo) == -np.sign(hi)) and np.all(np.abs(lo) > 10.0) and np.all(np.abs(hi) > 10.0)
    assert np.all(np.abs(lo) < 1e3 * w * 0.03)  # never more than the whole load torque
    # how the weight splits between the two pads is statically indeterminate (the strip's share
    # may even be negative while the other pad carries more than the weight); what physics fixes
    # is that the strip's shear stays inside its friction cone: |shear| < mu x grip force
    mu, grip = cell.cell_model.objects[0].friction[0], cell.config.gripper.grip_force_n
    for r in rows.values():
        shear = np.hypot(r[:, PAD_CHANNELS.index("shear_along_n")], r[:, PAD_CHANNELS.index("shear_across_n")])
        assert np.all(shear < mu * grip * 1.05)
    assert np.all(np.abs(rows[0.0][:, PAD_CHANNELS.index("cop_across_mm")]) < 2.0)


# --------------------------------------------------------------------------- randomisation
def test_randomisation_is_applied_and_restored_exactly():
    cell = Cell([get_object("yogurt")])
    m = cell.model
    before = (
        m.pair_friction.copy(),
        m.body_mass.copy(),
        m.body_inertia.copy(),
        m.body_ipos.copy(),
        m.actuator_forcerange.copy(),
    )
    config = cell.config
    s = DomainSample(
        friction_scale=1.1,
        mass_scale=1.04,
        com_offset_m=(0.003, 0, 0),
        grip_force_n=25.0,
        sensor_gain=0.9,
        sensor_noise_n=0.02,
    )
    b = cell.index.object_bodies[0]
    with applied(cell, s):
        assert m.body_mass[b] == pytest.approx(before[1][b] * 1.04)
        assert m.actuator_forcerange[cell.index.grip_act][1] == 25.0
        assert cell.config.tactile.gain == pytest.approx(0.9) and cell.config.tactile.noise_n == 0.02
        assert cell.config.gripper.grip_force_n == 25.0
        assert np.any(m.pair_friction != before[0])
    for a, b_ in zip(before, (m.pair_friction, m.body_mass, m.body_inertia, m.body_ipos, m.actuator_forcerange)):
        np.testing.assert_array_equal(a, b_)
    assert cell.config is config


def test_randomised_trials_are_seeded_and_batched_equals_single():
    cell = Cell([get_object("screw")])
    cfg = RandomizationConfig()
    s1 = cfg.draw(np.random.default_rng(3))
    assert s1 == cfg.draw(np.random.default_rng(3)) and s1 != cfg.draw(np.random.default_rng(4))
    assert s1.as_array().shape == (len(RANDOMIZATION_PARAMETERS),)
    with applied(cell, s1):
        scene = cell.new_scene(0, CENTRE)
        grasps = [_grasp_at(cell, scene, o) for o in (0.0, 0.04)]
        together = cell.run_trials([scene] * 2, grasps, [1, 2])
        alone = cell.run_trial(scene, grasps[1], seed=2)
    np.testing.assert_array_equal(alone.tactile_counts, together[1].tactile_counts)
    np.testing.assert_array_equal(alone.pad_channels, together[1].pad_channels)
    assert alone.truth.to_dict() == together[1].truth.to_dict()
    nominal = cell.run_trial(cell.new_scene(0, CENTRE), grasps[1], seed=2)
    assert not np.array_equal(nominal.pad_channels, alone.pad_channels)


def test_randomisation_ranges_are_checked():
    with pytest.raises(InputError, match="grip_force_n"):
        RandomizationConfig(grip_force_n=(10.0, 30.0))
    with pytest.raises(InputError, match="friction_scale"):
        RandomizationConfig(friction_scale=(1.2, 0.8))
    assert DomainSample.nominal(CellConfig()).as_array()[RANDOMIZATION_PARAMETERS.index("grip_force_n")] == 20.0


# --------------------------------------------------------------------------- twist metric variant
def test_twist_variant_is_eq1_plus_the_twist_change():
    images = np.tile(np.array([0, 50, 200, 50, 0]), (5, 1))[None].repeat(3, axis=0).astype(float)
    images[2, 1:] = 0  # a fall
    pad = np.zeros((3, 5, 4))
    pad[1, :, 2] = [0.0, 5.0, 5.0, -5.0, -5.0]  # 15 N mm of twist change
    base = score_tactile(images)
    var = score_tactile_twist(images, pad, twist=TwistMetricConfig(twist_counts_per_nmm=10.0))
    assert var.score[0] == base.score[0] == 1.0
    assert var.slip_x[1] == pytest.approx(base.slip_x[1] + 150.0)
    assert var.cls[2] == base.cls[2] == 1 and var.score[2] == base.score[2]
    pad[0, :, 2] = np.nan  # NaN (no load) reads as 0
    assert score_tactile_twist(images, pad).score[0] == 1.0
    with pytest.raises(InputError, match="pad_channels must have shape"):
        score_tactile_twist(images, np.zeros((3, 5, 3)))


# --------------------------------------------------------------------------- the fidelity benchmark
def _fake_row(obj, kind, dist, across, truth, metric):
    return {
        "object": obj,
        "kind": kind,
        "valid": True,
        "invalid_reason": "",
        "dist_mm": dist,
        "along_mm": dist,
        "off_across_deg": across,
        "truth_class": truth,
        "metric_class": metric,
        "twist_metric_class": metric,
        "max_rotation_deg": 0.0,
        "max_slide_mm": 0.5,
        "creep_mm_per_s": 0.0,
        "drop_phase": -1,
    }


def test_fidelity_analysis_counts_near_far_centred_and_falls():
    from bayesgrasp.benchmarks.physics_fidelity import FidelityConfig, analyse

    rows = [
        _fake_row("a", "on", 5.0, 3.0, "stable", "stable"),
        _fake_row("a", "on", 12.0, 40.0, "stable", "slippery"),
        _fake_row("a", "on", 40.0, 3.0, "slippery", "stable"),
        _fake_row("a", "on", 50.0, 3.0, "falling", "falling"),
        _fake_row("a", "centred", 4.0, 20.0, "slippery", "slippery"),  # not across: not centred
        _fake_row("a", "centred", 4.0, 2.0, "stable", "stable"),
    ]
    s = analyse(rows, FidelityConfig(objects=("box",)))
    e = s["per_object"]["a"]
    assert e["near_n"] == 2 and e["far_n"] == 2  # the centred kind is left out of the signal check
    assert e["near_stable_truth"] == 1.0 and e["far_stable_truth"] == 0.0 and e["gap_points_truth"] == 100.0
    assert e["near_stable_metric"] == 0.5 and e["far_stable_metric"] == 0.5 and e["gap_points_metric"] == 0.0
    assert e["centred_n"] == 2 and e["centred_stable_truth"] == 1.0  # dist <= 10 mm and across <= 15 deg
    assert s["falls"]["n"] == 1 and s["falls"]["share_of_valid"] == pytest.approx(1 / 6)
    assert s["metric_eq1"]["confusion_rows_truth_cols_metric"][2][3] == 1


def test_fidelity_benchmark_runs_and_writes_its_outputs(tmp_path):
    from bayesgrasp.benchmarks.physics_fidelity import FidelityConfig, analyse, collect_simulated, write_outputs

    cfg = FidelityConfig(objects=("box",), scenes=1, on_per_scene=2, centred_per_scene=1)
    rows = collect_simulated(cfg, seed=0, progress=False)
    assert len(rows) == 3 and {r["kind"] for r in rows} == {"on", "centred"}
    s = analyse(rows, cfg)
    write_outputs(tmp_path, rows, s, "test")
    for f in ("summary.json", "grasps.csv", "trials.npz", "pivot.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    z = np.load(tmp_path / "trials.npz")
    assert z["pad_channels"].shape == (3, 5, 4) and z["tactile_counts"].shape == (3, 5, 5)


def test_datagen_randomize_records_one_draw_per_scene(tmp_path):
    import h5py

    from bayesgrasp.datagen.config import DatagenConfig, RunOptions
    from bayesgrasp.datagen.factory import generate

    cfg = DatagenConfig(objects=("screw",), grasps_per_object=4, grasps_per_scene=2, randomize=RandomizationConfig())
    out = tmp_path / "r.h5"
    generate(cfg, out, RunOptions(progress=False))
    with h5py.File(out, "r") as f:
        r = f["grasps/randomization"][()]
        si = f["grasps/scene_index"][()]
        assert list(f["grasps/randomization"].attrs["parameters"]) == list(RANDOMIZATION_PARAMETERS)
        assert "randomize" in f.attrs["config_json"]
    assert r.shape == (4, len(RANDOMIZATION_PARAMETERS))
    for s in np.unique(si):  # one draw per scene, shared by its grasps, different between scenes
        assert np.all(r[si == s] == r[si == s][0])
    assert not np.array_equal(r[si == 0][0], r[si == 1][0])
    lo = np.array([0.8, 0.95, -0.005, 0.0, 0.0, 20.0, 0.85, 0.005])
    hi = np.array([1.2, 1.05, 0.005, 0.0, 0.0, 30.0, 1.15, 0.02])
    assert np.all(r >= lo - 1e-6) and np.all(r <= hi + 1e-6)
    assert cfg.to_dict() != DatagenConfig(objects=("screw",), grasps_per_object=4, grasps_per_scene=2).to_dict()
    assert "randomize" not in DatagenConfig(objects=("screw",), grasps_per_object=4).to_dict()
