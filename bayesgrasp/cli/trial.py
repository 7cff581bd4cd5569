"""``bayesgrasp trial``: run one simulated grasp trial and print its tactile image and truth."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from bayesgrasp.cli.object_args import add_object_args, resolve_object
from bayesgrasp.cli.world_args import add_world_arg, world_name
from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Run one grasp trial in the simulated cell: the object lies alone at the workspace centre
(or at --place X Y YAW), settled and imaged by the top-down camera; the grasp (u, v, angle)
in that 400 x 300 px image is executed with the shake protocol (lift, 2 fast end-effector
moves, 2 wrist shakes), and the 5 x 5 TakkStrip tactile image (raw counts; rows = reads,
columns = taxels), the simulator's ground truth and the eq. 1 score are printed.
The image centre (199.5, 149.5) is the workspace centre; 1 px = 1 mm on the table; u runs
along world -y, v along world -x; the angle is that of the finger line, from +u towards -v."""

EPILOG = """\
--json prints one JSON object with the keys:
  object          object name
  grasp           {u_px, v_px, angle_deg} as given
  pose_world      TCP target (x, y, z [m], qw, qx, qy, qz)
  tactile_counts  5 x 5 list of ints (row 0 after the lift, rows 1-4 after each action)
  truth           {lifted, grasped_object, drop_phase (-1 never, 0 lift, 1-4 action),
                   rotation_deg[4], slide_mm[4], creep_mm_per_s, held[5]}
  metric          {score, class, fall_row, slip_x}
  valid, invalid_reason, seed, scene_seed, sim_time_s, wall_time_s, n_steps
  config          the full cell configuration used

regression checks (pin a lab's cell; README, "Regression-testing metric behaviour"):
  --record F.json   write the trial (object or mesh, grasp, seed, placement, grip force), its
                    tactile image, eq. 1 score, class, fall row, slip x, validity and truth,
                    with the cell and metric configs, the package versions and the float path
  --expect F.json   run the same trial and compare: validity, class, fall row and the truth's
                    flags exactly; score within --score-tol (0.01), each count within
                    --count-tol (4), the truth's angles and distances within --truth-tol
                    (0.5 deg / mm); exit 1 with the differences, 0 when it held. The trial's
                    arguments must be the recorded ones (else exit 2, naming them).

exit status: 0 ran (even if the grasp failed; with --expect: and the outcome held); 1 the
simulation went unstable (invalid trial), or --expect found a difference; 2 bad input
(unknown object, pixel outside the image, non-finite angle, grip force outside 20-235 N,
unwritable --video path, a missing or malformed expectations file, other trial arguments).

examples:
  bayesgrasp trial --object box --u 199.5 --v 149.5 --angle-deg 90
  bayesgrasp trial --object heavy_bar --u 199.5 --v 182 --angle-deg 0 --json
  bayesgrasp trial --mesh mug.stl --mass-g 250 --scale 0.001 --u 200 --v 150 --angle-deg 0 --video mug.mp4"""


def _gripper_options():
    from bayesgrasp.core.options import ConfigOptions
    from bayesgrasp.sim.gripper import GripperConfig

    return ConfigOptions(GripperConfig, only=("grip_force_n",))


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``trial`` options to its parser."""
    add_object_args(p)
    g = p.add_argument_group("grasp (in the 400 x 300 px global image)")
    g.add_argument("--u", type=float, required=True, metavar="U", help="grasp pixel column [px], 0-399")
    g.add_argument("--v", type=float, required=True, metavar="V", help="grasp pixel row [px], 0-299")
    g.add_argument("--angle-deg", type=float, required=True, metavar="A", help="finger-line angle [deg]")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="scene and trial seed (tactile noise), >= 0")
    _gripper_options().add_to(p, title="cell (sim.gripper.GripperConfig)")
    add_world_arg(p)
    p.add_argument(
        "--place",
        type=float,
        nargs=3,
        metavar=("X", "Y", "YAW"),
        default=None,
        help="object pose on the table: x, y [m] inside the workspace, yaw [rad] (default: workspace centre, yaw 0)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (keys below)")
    p.add_argument("--video", metavar="PATH", help="write an MP4 of the trial from the side camera")
    check = p.add_argument_group("regression checks").add_mutually_exclusive_group()
    check.add_argument("--record", metavar="F.json", help="write the trial's outcome to F.json")
    check.add_argument("--expect", metavar="F.json", help="rerun the recorded trial and compare (exit 1 if it moved)")
    p.add_argument(
        "--score-tol", type=float, default=None, metavar="T", help="--expect: score tolerance (default 0.01)"
    )
    p.add_argument("--count-tol", type=int, default=None, metavar="N", help="--expect: counts tolerance (default 4)")
    p.add_argument(
        "--truth-tol", type=float, default=None, metavar="T", help="--expect: truth tolerance [deg, mm] (default 0.5)"
    )
    p.set_defaults(func=run)


def check_place(place: list[float], scene_cfg) -> np.ndarray:
    """(1, 3) pose x, y [m], yaw [rad]; InputError unless finite with x, y inside the workspace."""
    x, y, yaw = place
    if not all(np.isfinite(v) for v in place):
        raise InputError(f"--place must be three finite numbers X Y YAW, got {' '.join(f'{v:g}' for v in place)}")
    (cx, cy), (sx, sy) = scene_cfg.workspace_center_xy_m, scene_cfg.workspace_size_m
    lo_x, hi_x, lo_y, hi_y = cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2
    if not (lo_x <= x <= hi_x and lo_y <= y <= hi_y):
        raise InputError(
            f"--place {x:g} {y:g}: the object must lie in the workspace, x in [{lo_x:g}, {hi_x:g}] m and "
            f"y in [{lo_y:g}, {hi_y:g}] m"
        )
    return np.array([[x, y, yaw]], dtype=float)


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.core import expectations
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.core.outputs import atomic_write_text, check_file
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.worlds import get_world

    cfg = get_world(world_name(args)).cell
    cfg = dataclasses.replace(cfg, gripper=_gripper_options().build(args, base=cfg.gripper))
    check_count("--seed", args.seed, 0, 2**63 - 1)
    grasp = Grasp(args.u, args.v, args.angle_deg).validate(cfg.camera.width_px, cfg.camera.height_px)
    cx, cy = cfg.scene.workspace_center_xy_m
    place = check_place(args.place, cfg.scene) if args.place else np.array([[cx, cy, 0.0]])
    video_path = check_file(args.video, "--video", (".mp4",)) if args.video else None
    record_path = check_file(args.record, "--record", (".json",)) if args.record else None
    tolerances = _tolerances(args)
    expected = expectations.load_expectations(args.expect, "trial") if args.expect else None
    spec = _trial_spec(args)
    if expected is not None and expected["trial"] != spec:
        differ = [
            f"{k} {expected['trial'].get(k)!r} -> {spec.get(k)!r}" for k in spec if expected["trial"].get(k) != spec[k]
        ]
        raise InputError(f"{args.expect!r} recorded another trial ({'; '.join(differ)}): give the recorded arguments")
    obj = resolve_object(args)
    cell = Cell([obj], cfg)
    scene = cell.new_scene(args.seed, place)
    frames: list[np.ndarray] = []
    record = cell.run_trial(scene, grasp, seed=args.seed, video=frames.append if video_path else None)
    res = score_tactile(record.tactile_counts)
    metric = {
        "score": round(float(res.score), 4),
        "class": str(res.class_name),
        "fall_row": int(res.fall_row),
        "slip_x": round(float(res.slip_x), 1),
    }
    if video_path:
        _write_video(video_path, frames)
    if args.json:
        out = {
            "object": obj.name,
            "world": world_name(args),
            **record.to_dict(),
            "metric": metric,
            "config": json.loads(cfg.to_json()),
        }
        print(json.dumps(out))
    else:
        _print_human(obj.name, record, metric, video_path)
    result = {
        "tactile_counts": record.tactile_counts.astype(int).tolist(),
        "class": str(res.class_name),
        "score": float(res.score),
        "fall_row": int(res.fall_row),
        "slip_x": float(res.slip_x),
        "valid": bool(record.valid),
        "truth": record.truth.to_dict(),
    }
    if record_path is not None:
        doc = expectations.record_trial(spec, result, cell_config=json.loads(cfg.to_json()))
        atomic_write_text(record_path, json.dumps(doc, indent=1) + "\n")
        print(f"recorded the trial's outcome in {record_path}", file=sys.stderr)
    if not record.valid:
        print(f"bayesgrasp trial: invalid trial: {record.invalid_reason}", file=sys.stderr)
    if expected is not None:
        check = expectations.check_trial(result, expected, *tolerances)
        print(check.report(), file=sys.stderr)
        return 0 if check.ok else 1
    return 0 if record.valid else 1


def _tolerances(args: argparse.Namespace) -> tuple[float, int, float]:
    """(score, counts, truth) tolerances of --expect; InputError for a negative or non-finite one."""
    from bayesgrasp.core import expectations

    given = {"--score-tol": args.score_tol, "--count-tol": args.count_tol, "--truth-tol": args.truth_tol}
    if not args.expect and any(v is not None for v in given.values()):
        raise InputError(
            f"{next(k for k, v in given.items() if v is not None)} is a tolerance of --expect; give --expect F.json too"
        )
    for flag, value in given.items():
        if value is not None and not (np.isfinite(value) and value >= 0):
            raise InputError(f"{flag} must be a number >= 0, got {value!r}")
    return (
        expectations.TRIAL_SCORE_TOL if args.score_tol is None else args.score_tol,
        expectations.TRIAL_COUNT_TOL if args.count_tol is None else args.count_tol,
        expectations.TRIAL_TRUTH_TOL if args.truth_tol is None else args.truth_tol,
    )


def _trial_spec(args: argparse.Namespace) -> dict:
    """What the trial is (what --expect must repeat): JSON-ready."""
    return {
        "object": args.object if not args.mesh else None,
        "mesh": Path(args.mesh).name if args.mesh else None,
        "mass_g": args.mass_g,
        "scale": getattr(args, "scale", None),
        "u_px": args.u,
        "v_px": args.v,
        "angle_deg": args.angle_deg,
        "seed": args.seed,
        "place": list(args.place) if args.place else None,
        # as given on the command line (None: the cell's default, recorded in cell_config), so a
        # changed default is an outcome that moved, not another trial
        "grip_force_n": _gripper_options().given(args).get("grip_force_n"),
        "world": world_name(args),
    }


def _write_video(path: Path, frames: list[np.ndarray]) -> None:
    import imageio.v2 as imageio

    from bayesgrasp.core.outputs import atomic_path

    try:
        with atomic_path(path) as tmp:
            with imageio.get_writer(tmp, fps=30, codec="libx264", quality=7, macro_block_size=8) as w:
                for f in frames:
                    w.append_data(f)
    except (OSError, RuntimeError) as exc:  # ffmpeg reports a failed write as either
        from bayesgrasp.core.errors import BayesgraspError

        raise BayesgraspError(f"--video {path}: writing failed: {str(exc).strip().splitlines()[-1][:200]}") from None


def _print_human(name: str, record, metric: dict, video_path: Path | None) -> None:
    t = record.truth
    g = record.grasp
    print(f"object {name}  grasp u={g.u_px:g} v={g.v_px:g} angle={g.angle_deg:g} deg  seed {record.seed}")
    print(
        "tactile image [counts] (rows: 0 after lift, 1-2 end-effector moves, 3-4 wrist shakes; cols: taxels 0-4 from the palm)"
    )
    labels = ("lift", "ee_move_1", "ee_move_2", "shake_1", "shake_2")
    for lab, row in zip(labels, record.tactile_counts):
        print(f"  {lab:<10}" + "".join(f"{int(x):6d}" for x in row))
    drop = {-1: "never", 0: "during the lift"}.get(
        t.drop_phase, f"during action {t.drop_phase} ({labels[t.drop_phase]})"
    )
    print(f"truth: lifted={t.lifted} grasped={t.grasped_object or '-'} dropped {drop}")
    fmt = lambda a: " ".join("-" if not np.isfinite(x) else f"{x:.2f}" for x in a)  # noqa: E731
    print(f"  rotation in grip after each action [deg]: {fmt(t.rotation_deg)}")
    print(f"  slide in grip after each action [mm]:     {fmt(t.slide_mm)}")
    print(f"  creep over the hold [mm/s]: {'-' if not np.isfinite(t.creep_mm_per_s) else f'{t.creep_mm_per_s:.3f}'}")
    print(
        f"metric (eq. 1): score {metric['score']:.3f}  class {metric['class']}  fall_row {metric['fall_row']}  slip_x {metric['slip_x']}"
    )
    print(
        f"valid={record.valid}{' (' + record.invalid_reason + ')' if record.invalid_reason else ''}  "
        f"sim {record.sim_time_s:.2f} s in {record.wall_time_s:.2f} s wall, {record.n_steps} steps"
    )
    if video_path:
        print(f"video: {video_path}")
