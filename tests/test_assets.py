"""The exported files in assets/ match what the code builds (python -m bayesgrasp.sim.export_assets)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import trimesh

from bayesgrasp.sim.export_assets import export_assets
from bayesgrasp.sim.objects.registry import get_object, object_names

ASSETS = Path(__file__).resolve().parents[1] / "assets"


def test_committed_assets_match_the_code(tmp_path):
    written = export_assets(tmp_path)
    assert len(written) == len(object_names()) + 1
    stale = [
        str(p.relative_to(tmp_path))
        for p in written
        if not (ASSETS / p.relative_to(tmp_path)).is_file()
        or (ASSETS / p.relative_to(tmp_path)).read_bytes() != p.read_bytes()
    ]
    assert not stale, f"assets/ is out of date ({', '.join(stale)}): run python -m bayesgrasp.sim.export_assets"


def test_exported_cell_loads_in_mujoco_with_the_pad_pairs():
    m = mujoco.MjModel.from_xml_path(str(ASSETS / "cell_box.xml"))
    assert m.nu == 13  # 6 position + 6 velocity servos + the grip servo
    assert m.npair == (18 + 15) * 2  # (18 strip + 15 pad contact elements) x (table, box)
    # the exported top camera is the one the images come from: above the workspace centre,
    # looking straight down, with the field of view of the 400 x 300 px, 924 px focal-length image
    from bayesgrasp.sim.camera import CameraConfig

    cam, cfg = m.camera("top"), CameraConfig()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert np.allclose(d.cam_xpos[cam.id][:2], cfg.center_xy_m)
    assert np.allclose(d.cam_xmat[cam.id].reshape(3, 3)[:, 2], [0.0, 0.0, 1.0])  # looks along -z: down
    assert abs(m.cam_fovy[cam.id] - cfg.fovy_deg) < 1e-3
    # the contact sensor the strip is read from, on the left pad
    sensor = m.sensor("tactile_pad")
    assert sensor.type[0] == mujoco.mjtSensor.mjSENS_CONTACT


def test_exported_meshes_have_the_objects_size():
    for name in object_names():
        mesh = trimesh.load(ASSETS / "objects" / f"{name}.ply", force="mesh")
        ext = np.sort(mesh.extents)
        assert np.allclose(ext, np.sort(get_object(name).extents_m), atol=1.5e-3), name
