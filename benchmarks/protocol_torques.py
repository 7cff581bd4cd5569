"""Peak joint torques of a world's protocol against the UR5's limits (issue 21: the authors'
strokes and swings must stay inside what the arm can do).

For each known object, a centred grasp and one 30 mm off centre are run as trials; the controls
each trial was fed (``Cell.open_loop_controls``) are replayed open loop from its start state in
a plain ``MjData``, and the actuators' joint torques (``qfrc_actuator`` of the six arm joints,
position and velocity servos together) are recorded at every step. The table gives the peak
|torque| per joint and protocol segment kind, beside the UR5's limits: 150 N m (base, shoulder,
elbow) and 28 N m (the three wrist joints) (Universal Robots' UR5 technical specifications;
``shared/reference/facts.md``). The servos are stiff position controllers, so a peak above a
limit means the reference asks for more than the real arm could deliver.

    python -m bayesgrasp.benchmarks.protocol_torques --world paper --out results/torques
"""

from __future__ import annotations

import json
import sys

import numpy as np

TORQUE_LIMITS_NM = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
"""UR5 joint torque limits [N m], base to wrist 3."""

OBJECTS = ("flashlight", "metal_bar", "screw", "tennis_container", "yogurt")


def peak_torques(world: str, offsets_px: tuple[float, ...] = (0.0, 30.0), objects: tuple[str, ...] = OBJECTS) -> dict:
    """{object: {"peak_nm": (6,) list, "steps": n}} and the overall peak per joint [N m]."""
    import mujoco

    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.cell import STATE_SPEC
    from bayesgrasp.sim.objects.registry import get_object
    from bayesgrasp.sim.worlds import get_world

    cfg = get_world(world).cell
    out, overall = {}, np.zeros(6)
    for name in objects:
        cell = Cell([get_object(name)], cfg)
        scene = cell.new_scene(3, np.array([[0.5, 0.0, 0.0]]))
        grasps = [Grasp(199.5, 149.5 + dv, 0.0) for dv in offsets_px]
        plans = [cell.plan(scene, g)[0] for g in grasps]
        seeds = list(range(len(grasps)))
        controls = cell.open_loop_controls([scene] * len(grasps), plans, seeds)
        m, dof = cell.model, cell.index.arm_dof_adr
        peak = np.zeros(6)
        for plan, ctrl in zip(plans, controls):
            d = mujoco.MjData(m)
            mujoco.mj_setState(m, d, cell.start_state(scene, plan), STATE_SPEC)
            for row in ctrl:
                d.ctrl[:] = row
                mujoco.mj_step(m, d)
                peak = np.maximum(peak, np.abs(d.qfrc_actuator[dof]))
        out[name] = {"peak_nm": peak.tolist(), "steps": int(sum(len(c) for c in controls))}
        overall = np.maximum(overall, peak)
    return {"world": world, "objects": out, "peak_nm": overall.tolist(), "limits_nm": list(TORQUE_LIMITS_NM)}


def main(argv: list[str] | None = None) -> int:
    from bayesgrasp.core.options import HelpFormatter, Parser, run_guarded
    from bayesgrasp.core.outputs import atomic_write_text, check_dir
    from bayesgrasp.core.provenance import package_versions
    from bayesgrasp.sim.worlds import WORLD_NAMES

    p = Parser(
        prog="python -m bayesgrasp.benchmarks.protocol_torques", description=__doc__, formatter_class=HelpFormatter
    )
    p.add_argument("--world", choices=WORLD_NAMES, default="paper", help="the world (default: paper)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (protocol_torques.json)")
    args = p.parse_args(argv)

    def body() -> int:
        out = check_dir(args.out)
        r = peak_torques(args.world)
        joints = ("base", "shoulder", "elbow", "wrist 1", "wrist 2", "wrist 3")
        print(f"peak joint torques [N m] in the {args.world} world (centred and 30 mm off-centre grasps):")
        print(f"  {'object':<18}" + "".join(f"{j:>10}" for j in joints))
        for name, row in r["objects"].items():
            print(f"  {name:<18}" + "".join(f"{v:10.1f}" for v in row["peak_nm"]))
        print(f"  {'UR5 limit':<18}" + "".join(f"{v:10.0f}" for v in TORQUE_LIMITS_NM))
        over = [j for j, v, lim in zip(joints, r["peak_nm"], TORQUE_LIMITS_NM) if v > lim]
        print("inside every limit" if not over else f"ABOVE the limit: {', '.join(over)}")
        r["inside_limits"] = not over
        r["package_versions"] = package_versions()
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "protocol_torques.json", json.dumps(r, indent=1) + "\n")
        return 0

    return run_guarded("protocol_torques", body)


if __name__ == "__main__":
    sys.exit(main())
