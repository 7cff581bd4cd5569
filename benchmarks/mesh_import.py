"""Importing user meshes: how long, how accurate, cold and cached (issue 11).

Four household-like meshes made here (so the benchmark needs no files): a mug with a
handle (about 8k faces), a bottle with a neck (revolved profile), a bar of soap with a
shallow label recess (nearly convex: the fast path) and a hammer (head and handle). Each is
imported with ``load_user_mesh`` twice in a fresh hull cache (cold: CoACD runs; warm: the
cached hulls are read), once with the library's CoACD settings (``DEFAULT_PARAMS``, every
face, no nearly-convex fast path: how user meshes were imported before) and once with the
user-mesh settings (``USER_MESH_PARAMS``, decimation to ``USER_MESH_MAX_FACES`` and the
``NEARLY_CONVEX_RATIO`` fast path). Reported per mesh and setting:
cold and warm time, the number of hulls, the hull-volume error (sum of the hulls' volumes
against the mesh's volume: what the collision shape adds or misses) and the settle test of
``tests/test_objects_settle.py`` (placed by ``Cell.new_scene``, then a further second: no
sinking beyond 1 mm, drift under 1 mm, speed under 1 mm/s, spin under 0.01 rad/s).

    python -m bayesgrasp.benchmarks.mesh_import [--out results/benchmarks] [--skip-default]

Target: a mesh of up to 10k faces imported in at most 20 s cold. Prints and saves
``OUT/mesh_import.json``; times depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from bayesgrasp.benchmarks.result_file import write_results
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir

TARGET_COLD_S = 20.0
EXTRA_S = 1.0
LIMITS = {"penetration_m": 1e-3, "drift_m": 1e-3, "speed_m_s": 1e-3, "spin_rad_s": 1e-2}


def meshes() -> dict:
    """name -> (trimesh.Trimesh in metres, mass [g])."""
    import trimesh

    c = trimesh.creation
    outer = c.cylinder(radius=0.040, height=0.095, sections=256)
    inner = c.cylinder(radius=0.036, height=0.095, sections=256)
    inner.apply_translation([0, 0, 0.006])
    handle = c.torus(major_radius=0.028, minor_radius=0.006, major_sections=96, minor_sections=32)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    handle.apply_translation([0.046, 0, 0])
    mug = trimesh.boolean.union([trimesh.boolean.difference([outer, inner]), handle])
    profile = np.array(
        [[0, -0.10], [0.032, -0.10], [0.035, -0.097], [0.035, 0.02], [0.016, 0.06], [0.013, 0.08], [0.0, 0.08]]
    )
    bottle = c.revolve(profile, sections=128)
    soap = trimesh.boolean.difference(
        [c.box(extents=[0.090, 0.060, 0.030]), c.box(extents=[0.050, 0.030, 0.002]).apply_translation([0, 0, 0.0145])]
    )
    head = c.box(extents=[0.110, 0.030, 0.030])
    shaft = c.cylinder(radius=0.012, height=0.28, sections=128)
    shaft.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    shaft.apply_translation([0, 0.14, 0])
    hammer = trimesh.boolean.union([head, shaft])
    return {"mug": (mug, 350.0), "bottle": (bottle, 500.0), "soap": (soap, 120.0), "hammer": (hammer, 450.0)}


def _settle(obj) -> dict:
    """The settle test's figures for two placements (worst of both)."""
    import mujoco

    from bayesgrasp.core.errors import SimulationError
    from bayesgrasp.sim import Cell, CellConfig
    from bayesgrasp.sim.cell import STATE_SPEC

    cell = Cell([obj], CellConfig())
    m = cell.model
    body, dof = cell.index.object_bodies[0], cell.index.object_dof_adr[0]
    table = m.geom("table").id
    own = m.geom_bodyid == body
    worst = {k: 0.0 for k in LIMITS}
    for seed in (0, 1):
        try:
            scene = cell.new_scene(seed)
        except SimulationError as exc:
            return {"passed": False, "reason": str(exc), **worst}
        d = mujoco.MjData(m)
        mujoco.mj_setState(m, d, scene.state, STATE_SPEC)
        mujoco.mj_forward(m, d)
        p0 = d.xpos[body].copy()
        for _ in range(int(round(EXTRA_S / m.opt.timestep))):
            mujoco.mj_step(m, d)
            con = d.contact[: d.ncon]
            if d.ncon:
                g = con.geom
                on = ((g[:, 0] == table) & own[g[:, 1]]) | ((g[:, 1] == table) & own[g[:, 0]])
                if on.any():
                    worst["penetration_m"] = max(worst["penetration_m"], float(-con.dist[on].min()))
            worst["speed_m_s"] = max(worst["speed_m_s"], float(np.linalg.norm(d.qvel[dof : dof + 3])))
            worst["spin_rad_s"] = max(worst["spin_rad_s"], float(np.linalg.norm(d.qvel[dof + 3 : dof + 6])))
        worst["drift_m"] = max(worst["drift_m"], float(np.linalg.norm(d.xpos[body][:2] - p0[:2])))
    return {"passed": all(worst[k] < LIMITS[k] for k in LIMITS), **worst}


def _import(path: Path, mass_g: float, settings: str, cache: Path) -> dict:
    from scipy.spatial import ConvexHull

    from bayesgrasp.sim.objects.hulls import DEFAULT_PARAMS, NEARLY_CONVEX_RATIO, USER_MESH_MAX_FACES, USER_MESH_PARAMS
    from bayesgrasp.sim.objects.user_mesh import load_user_mesh

    if settings == "default":
        params, ratio, max_faces = DEFAULT_PARAMS, None, None
    else:
        params, ratio, max_faces = USER_MESH_PARAMS, NEARLY_CONVEX_RATIO, USER_MESH_MAX_FACES
    times = []
    for _ in range(2):  # cold, then warm from the cache
        t = time.perf_counter()
        obj = load_user_mesh(
            path,
            mass_g,
            params=params,
            cache_dir=cache,
            progress=False,
            nearly_convex_ratio=ratio,
            max_faces=max_faces,
        )
        times.append(time.perf_counter() - t)
    mesh = obj.visual[0].mesh
    hull_volume = sum(ConvexHull(s.vertices).volume for s in obj.collision)
    return {
        "cold_s": times[0],
        "warm_s": times[1],
        "hulls": len(obj.collision),
        "hull_volume_error": hull_volume / float(mesh.volume) - 1.0,
        "settle": _settle(obj),
    }


def run(skip_default: bool = False) -> dict:
    out = {}
    with tempfile.TemporaryDirectory(prefix="mesh_import_") as tmp:
        folder = Path(tmp)
        for name, (mesh, mass) in meshes().items():
            path = folder / f"{name}.stl"
            mesh.export(path)
            row = {
                "faces": int(len(mesh.faces)),
                "volume_over_hull": float(mesh.volume / mesh.convex_hull.volume),
            }
            for settings in ("user", "default"):
                if settings == "default" and skip_default:
                    continue
                row[settings] = _import(path, mass, settings, folder / f"cache_{name}_{settings}")
            out[name] = row
    return out


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="results/benchmarks", help="folder for mesh_import.json")
    p.add_argument("--skip-default", action="store_true", help="skip the slow library settings")
    a = p.parse_args(argv)

    def body() -> int:
        out = check_dir(a.out)  # refused now, not after minutes of measuring
        res = run(a.skip_default)
        print(
            f"{'mesh':<8}{'faces':>7}{'V/hull':>8}  {'settings':<9}{'cold s':>8}{'warm s':>8}{'hulls':>6}{'vol err':>9}  settle"
        )
        for name, r in res.items():
            for settings in ("user", "default"):
                if settings not in r:
                    continue
                x = r[settings]
                print(
                    f"{name:<8}{r['faces']:>7}{r['volume_over_hull']:>8.3f}  {settings:<9}{x['cold_s']:>8.1f}"
                    f"{x['warm_s']:>8.2f}{x['hulls']:>6}{100 * x['hull_volume_error']:>8.1f}%  "
                    f"{'pass' if x['settle']['passed'] else 'FAIL'}"
                )
        worst = max(r["user"]["cold_s"] for r in res.values())
        print(
            f"slowest cold import with the user-mesh settings: {worst:.1f} s (target <= {TARGET_COLD_S:g} s: "
            f"{'met' if worst <= TARGET_COLD_S else 'NOT met'})"
        )
        write_results(out, "mesh_import.json", a, res)
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.mesh_import", body)


if __name__ == "__main__":
    raise SystemExit(main())
