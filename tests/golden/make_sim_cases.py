"""Write ``tests/golden/sim_cases.json``: seeded simulated grasp trials and their expected results.

Regenerate with (from the repository root)::

    .venv/bin/python tests/golden/make_sim_cases.py tests/golden/sim_cases.json
    .venv/bin/python tests/golden/make_sim_cases.py tests/golden/sim_cases_paper.json --world paper

Each case is one trial of the default cell (``CellConfig()``, the ``text`` world; the second file
holds ``PAPER_CASES`` in the ``paper`` world, the one the main job uses): one object placed at
``place_xyyaw`` (x, y [m], yaw [rad]; no random placement), a grasp (u, v [px], angle [deg])
in the scene's global image, and a trial seed. The file stores the tactile image the trial
produced, its eq. 1 result (score, class, fall row, x), the simulator's truth and the truth
class (``bayesgrasp/core/truth_class.py``). ``tests/test_golden_sim.py`` reruns every case.
On the floating-point path the file was made on (``float_path``: CPU SIMD level, FMA, libc,
MuJoCo and NumPy versions; ``bayesgrasp.core.provenance.float_path``) it demands the same
tactile image bit for bit. Elsewhere a last-bit difference can legitimately move a borderline
trial (an edge fall, a pivot), so each case also stores its *margin* (``margins``): the case is
rerun with the grasp nudged by 1e-6 and 1e-3 px (far below anything physical) and a case that no
nudge moves in class, fall row, validity or truth class is *robust* and gets tolerances of three
times the largest change seen (floors: score 0.01, 4 counts, 0.5 deg/mm). On another float path
only the robust cases are compared, within those tolerances; the borderline ones are listed.

Each case also names the metric class it is meant to show (``intended_class``); the script
refuses to write if a trial no longer shows it (pass ``--force`` to write anyway, after
checking why), so a regenerated file is never a silent copy of changed behaviour.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np

# name, object, placement (x, y [m], yaw [rad]), grasp (u, v [px], angle [deg]), seed,
# intended metric class, note. Image v runs along world -x: the objects lie along x at yaw 0,
# so v moves the grasp along the object; angle 0 puts the finger line across it.
CASES = [
    (
        "box_centred",
        "box",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        0,
        "stable",
        "200 g box grasped at its centre of mass across its 60 mm side: holds (the load on taxels 3-4: "
        "the fast protocol closes while the arm still settles, docs/design-notes/physics.md)",
    ),
    (
        "box_edge_fall",
        "box",
        (0.5, 0.0, 0.0),
        (199.5, 186.0, 0.0),
        1,
        "falling",
        "pads 4.5 mm over the box's edge: lifted, lost during action 4 (fall row 4, score 0.4)",
    ),
    (
        "box_beside_failure",
        "box",
        (0.5, 0.0, 0.0),
        (199.5, 209.5, 0.0),
        2,
        "failure",
        "60 mm beside the box centre: only air between the pads, nothing read",
    ),
    (
        "metal_bar_centred",
        "metal_bar",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        3,
        "stable",
        "222.6 g aluminium bar grasped at its centre: patch contact, x about 40",
    ),
    (
        "heavy_bar_off_com_pivot",
        "heavy_bar",
        (0.5, 0.0, 0.0),
        (199.5, 186.0, 0.0),
        4,
        "slippery",
        "300 g bar grasped 36.5 mm from its middle, 54 mm from its centre of mass: pivots 37 deg and slides "
        "8 mm along the narrow strip, which sees the load move (score 0.835; truth slippery; 3.5 mm further "
        "out the same pivot reads 0.896, stable: the strip sees such pivots only in part)",
    ),
    (
        "yogurt_towards_cap_slip",
        "yogurt",
        (0.5, 0.0, 0.0),
        (199.5, 125.0, 0.0),
        5,
        "slippery",
        "yogurt bottle grasped 33 mm from its centre of mass towards the cap: turns 57 deg in the lift and the "
        "first action, the strip sees the load move (nearer the cap the pads wedge on the shoulder and hold)",
    ),
    (
        "tennis_lid_missed_pivot",
        "tennis_container",
        (0.5, 0.0, 0.0),
        (199.5, 95.0, 0.0),
        6,
        "stable",
        "tennis tube grasped 55 mm from its centre of mass towards its lid: pivots 24 deg about the grasp "
        "without sliding along the strip (truth slippery), so the strip reads it as stable: a known miss",
    ),
    (
        "flashlight_towards_tail",
        "flashlight",
        (0.5, 0.0, 0.0),
        (199.5, 200.0, 0.0),
        3,
        "stable",
        "flashlight grasped 40 mm from the image centre towards its tail: holds through every action "
        "(a robust case: no margin nudge moves it)",
    ),
    (
        "screw_off_centre_missed_slip",
        "screw",
        (0.5, 0.0, 0.0),
        (199.5, 120.0, 0.0),
        3,
        "stable",
        "screw grasped 24 mm off the image centre: turns a few degrees (truth slippery) while the strip "
        "reads a steady load, stable by eq. 1 (a robust miss: no margin nudge moves it)",
    ),
]

# The world the main job uses (``reproduce``: ``paper``, the authors' protocol at 1 ms steps):
# its own cases, in ``sim_cases_paper.json``.
PAPER_CASES = [
    (
        "paper_flashlight_centred",
        "flashlight",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        0,
        "stable",
        "flashlight across its middle: the contact line between taxels 3 and 4 stays put through the swings",
    ),
    (
        "paper_metal_bar_centred",
        "metal_bar",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        1,
        "stable",
        "metal bar at its centre: patch contact on taxels 2-4",
    ),
    (
        "paper_screw_centred",
        "screw",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        2,
        "stable",
        "the heavy screw at its centre of mass",
    ),
    (
        "paper_tennis_centred",
        "tennis_container",
        (0.5, 0.0, 0.0),
        (199.5, 149.5, 0.0),
        3,
        "stable",
        "tennis tube at its middle: the load on taxel 2",
    ),
    (
        "paper_box_beside_failure",
        "box",
        (0.5, 0.0, 0.0),
        (199.5, 194.5, 0.0),
        4,
        "failure",
        "45 mm along the box from its centre, past its end: only air between the pads",
    ),
    (
        "paper_screw_off_centre_pivot",
        "screw",
        (0.5, 0.0, 0.0),
        (199.5, 104.5, 0.0),
        5,
        "slippery",
        "the screw 45 mm off centre: the swings turn it about the grasp (about 70 deg) and the strip sees it",
    ),
    (
        "paper_yogurt_towards_cap_slip",
        "yogurt",
        (0.5, 0.0, 0.0),
        (199.5, 119.5, 0.0),
        6,
        "slippery",
        "yogurt bottle 30 mm towards the cap: turns about 50 deg in the grip",
    ),
    (
        "paper_heavy_bar_far_fall",
        "heavy_bar",
        (0.5, 0.0, 0.0),
        (199.5, 79.5, 0.0),
        7,
        "falling",
        "300 g bar 70 mm from its middle: holds through three actions and falls in the last swing",
    ),
    (
        "paper_flashlight_far_slip",
        "flashlight",
        (0.5, 0.0, 0.0),
        (199.5, 79.5, 0.0),
        8,
        "slippery",
        "flashlight 70 mm towards its head: pivots in the swings",
    ),
]

WORLD_CASES = {"text": CASES, "paper": PAPER_CASES}
"""The golden cases of each world with a golden file."""

GOLDEN_FILES = {"text": "sim_cases.json", "paper": "sim_cases_paper.json"}
"""The golden file of each world (in tests/golden/)."""


def world_cell_config(world: str):
    """The cell configuration of ``world`` (``text``: ``CellConfig()``, the default cell)."""
    from bayesgrasp.sim.worlds import get_world

    return get_world(world).cell


HEADER = (
    "Golden simulated grasp trials (default cell) with their tactile images, eq. 1 results and "
    "truth. Made by '.venv/bin/python tests/golden/make_sim_cases.py tests/golden/sim_cases.json'; "
    "checked by tests/test_golden_sim.py: bit for bit on the float path recorded here (float_path), "
    "elsewhere the robust cases (margin.robust) within their margin's tolerances."
)


NUDGES_PX = ((1e-6, 0.0), (-1e-6, 0.0), (0.0, 1e-6), (0.0, -1e-6))
"""Grasp offsets (du, dv) [px] of the margin runs that set the tolerances: 1e-6 px is about 1e-9 m
at the table, far below anything physical, so what it changes is what a last-bit difference in
floating point can change (measured: on the AVX-512 path, before ``core/fpmath``, the yogurt and
tennis cases moved by 0.010 and 0.046 in score and 4.6 and 4.0 deg; these nudges moved them by
0.010 and 0.046, 4.8 and 4.0 deg)."""
WIDE_NUDGES_PX = ((1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-3), (0.0, -1e-3))
"""Larger offsets (about 1 um) that only decide robustness: a case one of them moves in class,
fall row, validity or truth class is borderline."""

SCORE_TOL_FLOOR = 0.01
"""The smallest score tolerance a robust case gets on another floating-point path."""
COUNT_TOL_FLOOR = 4
"""The smallest tactile-count tolerance (per cell, raw counts) of a robust case elsewhere."""
TRUTH_TOL_FLOOR = 0.5
"""The smallest tolerance of a robust case's truth floats (deg, mm, mm/s) elsewhere."""
MARGIN_FACTOR = 3.0
"""A robust case's tolerance is this many times the largest change its margin runs showed."""


def run_cases(
    cases=CASES, cell_config=None, friction_scale: float = 1.0, nudge_px=(0.0, 0.0), world: str = "text"
) -> list[dict]:
    """Run every case (grouped by object, one batch each); return the JSON entries.

    ``cell_config`` (default: the cell of ``world``; ``text``: ``CellConfig()``), ``friction_scale`` (multiplies the objects'
    sliding friction against the pads) and ``nudge_px`` (added to every grasp's u, v) are for the
    margin runs and for the test that checks the golden test catches a real change."""
    import dataclasses

    from bayesgrasp.core.metric import CLASS_NAMES, score_tactile
    from bayesgrasp.core.truth_class import truth_class_of
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects.registry import get_object

    out: dict[str, dict] = {}
    by_obj: dict[str, list] = {}
    for c in cases:
        by_obj.setdefault(c[1], []).append(c)
    for obj, group in by_obj.items():
        model = get_object(obj)
        if friction_scale != 1.0:
            f = model.friction
            model = dataclasses.replace(model, friction=(f[0] * friction_scale, f[1], f[2]))
        cell = Cell([model], cell_config or world_cell_config(world))
        scenes = {}
        for c in group:
            if c[2] not in scenes:
                scenes[c[2]] = cell.new_scene(0, np.array([c[2]]))
        grasps = [Grasp(c[3][0] + nudge_px[0], c[3][1] + nudge_px[1], c[3][2]) for c in group]
        recs = cell.run_trials([scenes[c[2]] for c in group], grasps, [c[4] for c in group])
        for c, rec in zip(group, recs):
            name, _, place, grasp, seed, intended, note = c
            m = score_tactile(rec.tactile_counts)
            out[name] = {
                "name": name,
                "source": "sim",
                "object": obj,
                "note": note,
                "place_xyyaw": list(place),
                "grasp": {"u_px": grasp[0], "v_px": grasp[1], "angle_deg": grasp[2]},
                "seed": seed,
                "intended_class": intended,
                "tactile_counts": rec.tactile_counts.astype(int).tolist(),
                "expected": {
                    "score": float(m.score),
                    "class": CLASS_NAMES[int(m.cls)],
                    "fall_row": int(m.fall_row),
                    "slip_x": float(m.slip_x),
                },
                "valid": bool(rec.valid),
                "invalid_reason": rec.invalid_reason,
                "truth": rec.truth.to_dict(),
                "truth_class": CLASS_NAMES[int(truth_class_of(rec.truth))],
            }
    return [out[c[0]] for c in cases]


def _truth_floats(truth: dict) -> list[float | None]:
    vals: list[float | None] = []
    for v in truth.values():
        for x in v if isinstance(v, list) else [v]:
            if isinstance(x, float) or x is None:
                vals.append(x)
    return vals


def _truth_spread(a: dict, b: dict) -> float:
    """Largest difference of the truth floats of two runs of a case (inf where one is missing)."""
    worst = 0.0
    for x, y in zip(_truth_floats(a), _truth_floats(b)):
        if (x is None) != (y is None):
            return math.inf
        if x is not None and not (math.isnan(x) and math.isnan(y)):
            worst = max(worst, abs(x - y))
    return worst


def margins(base: list[dict], cases=CASES, world: str = "text") -> list[dict]:
    """Each case's margin against a last-bit change: rerun it with the grasp nudged by each of
    ``NUDGES_PX`` and ``WIDE_NUDGES_PX`` and measure what moves. A case is *robust* when no nudge
    changes its validity, class, fall row or truth class; it then gets tolerances (score, counts,
    truth floats) of ``MARGIN_FACTOR`` times the largest change the ``NUDGES_PX`` runs showed, at
    least the floors. Borderline cases (a
    nudge flips something) are compared bit for bit on the golden file's floating-point path only."""
    runs = [run_cases(cases, nudge_px=d, world=world) for d in NUDGES_PX]
    wide = [run_cases(cases, nudge_px=d, world=world) for d in WIDE_NUDGES_PX]
    out = []
    for i, want in enumerate(base):
        moved, d_score, d_count, d_truth = [], 0.0, 0, 0.0
        for got in [r[i] for r in wide]:
            moved += [k for k in ("class", "fall_row") if got["expected"][k] != want["expected"][k]]
            moved += [k for k in ("valid", "truth_class") if got[k] != want[k]]
        for run in runs:
            got = run[i]
            for key in ("class", "fall_row"):
                if got["expected"][key] != want["expected"][key]:
                    moved.append(key)
            for key in ("valid", "truth_class"):
                if got[key] != want[key]:
                    moved.append(key)
            d_score = max(d_score, abs(got["expected"]["score"] - want["expected"]["score"]))
            d_count = max(
                d_count,
                int(np.abs(np.array(got["tactile_counts"]) - np.array(want["tactile_counts"])).max()),
            )
            d_truth = max(d_truth, _truth_spread(got["truth"], want["truth"]))
        robust = not moved and math.isfinite(d_truth)
        out.append(
            {
                "nudges_px": [list(d) for d in NUDGES_PX],
                "wide_nudges_px": [list(d) for d in WIDE_NUDGES_PX],
                "moved": sorted(set(moved)),
                "max_score_change": d_score,
                "max_count_change": d_count,
                "max_truth_change": d_truth if math.isfinite(d_truth) else None,
                "robust": robust,
                "score_tol": max(SCORE_TOL_FLOOR, MARGIN_FACTOR * d_score) if robust else None,
                "count_tol": max(COUNT_TOL_FLOOR, int(math.ceil(MARGIN_FACTOR * d_count))) if robust else None,
                "truth_tol": max(TRUTH_TOL_FLOOR, MARGIN_FACTOR * d_truth) if robust else None,
            }
        )
    return out


def main(argv: list[str]) -> int:
    force = "--force" in argv
    args = [a for a in argv if a != "--force"]
    world = "text"
    if len(args) == 3 and args[1] == "--world" and args[2] in WORLD_CASES:
        world = args[2]
        args = args[:1]
    if len(args) != 1:
        print(f"usage: make_sim_cases.py OUTPUT.json [--world {'|'.join(WORLD_CASES)}] [--force]", file=sys.stderr)
        return 2
    import mujoco

    from bayesgrasp.core.metric import DEFAULT_CONFIG

    world_cases = WORLD_CASES[world]
    cases = run_cases(world_cases, world=world)
    wrong = [
        f"{c['name']}: intended {c['intended_class']}, got {c['expected']['class']}"
        for c in cases
        if c["expected"]["class"] != c["intended_class"] or not c["valid"]
    ]
    if wrong and not force:
        print("trials no longer show their intended class (or are invalid); not writing:", file=sys.stderr)
        print("\n".join(wrong), file=sys.stderr)
        return 1
    from bayesgrasp.core.provenance import float_path

    for c, margin in zip(cases, margins(cases, world_cases, world)):
        c["margin"] = margin
    doc = {
        "about": HEADER,
        "world": world,
        "mujoco": mujoco.__version__,
        "float_path": float_path(),
        "metric_config": DEFAULT_CONFIG.to_dict(),
        "cell_config": world_cell_config(world).to_dict(),
        "cases": cases,
    }
    text = json.dumps(doc, indent=1)
    text = re.sub(
        r"\[\s+([-+.eE\d,\s]+?)\s+\]", lambda m: "[" + ", ".join(v.strip() for v in m.group(1).split(",")) + "]", text
    )
    Path(args[0]).write_text(text + "\n")
    print(f"wrote {len(cases)} simulated cases in {args[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
