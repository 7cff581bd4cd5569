"""Golden simulated trials (tests/golden/sim_cases.json in the ``text`` world, the default cell;
tests/golden/sim_cases_paper.json in the ``paper`` world, the main job's): rerun each and compare.

On the floating-point path the file was made on (``float_path_id``, see
``bayesgrasp.core.provenance.float_path``) tactile images and metric results must match exactly;
the truth's floats (rotation, slide, creep, stored rounded to 4 decimals) within 0.01. On another
path (another CPU SIMD level, libc or library version) the robust cases must keep their class,
fall row, validity and truth class, with score, counts and truth floats within the tolerances
their margin runs gave (``make_sim_cases.margins``); the borderline cases are named, not compared.
A failure prints every case that changed,
with the expected and the new tactile image side by side (changed counts marked ``*``), and
the metric and truth fields that moved. If the change
is intended, regenerate the file (the command is in tests/golden/make_sim_cases.py) and
review the diff of the JSON. About 4 s.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

GOLDEN_DIR = Path(__file__).parent / "golden"
REGENERATE = {
    "text": ".venv/bin/python tests/golden/make_sim_cases.py tests/golden/sim_cases.json",
    "paper": ".venv/bin/python tests/golden/make_sim_cases.py tests/golden/sim_cases_paper.json --world paper",
}
TRUTH_TOL = 0.01  # [deg, mm, mm/s]: far below any threshold of the truth classes (5 mm, 10 deg)

sys.path.insert(0, str(GOLDEN_DIR))
import make_sim_cases  # noqa: E402

from bayesgrasp.core.expectations import image_diff as _image_diff  # noqa: E402


@pytest.fixture(scope="module", params=sorted(make_sim_cases.GOLDEN_FILES))
def world(request) -> str:
    return request.param


@pytest.fixture(scope="module")
def golden(world) -> dict:
    doc = json.loads((GOLDEN_DIR / make_sim_cases.GOLDEN_FILES[world]).read_text())
    assert doc.get("world", "text") == world
    return doc


@pytest.fixture(scope="module")
def cases(world) -> list:
    return make_sim_cases.WORLD_CASES[world]


@pytest.fixture(scope="module")
def rerun(golden, world) -> dict:
    specs = [
        (
            c["name"],
            c["object"],
            tuple(c["place_xyyaw"]),
            (c["grasp"]["u_px"], c["grasp"]["v_px"], c["grasp"]["angle_deg"]),
            c["seed"],
            c["intended_class"],
            c["note"],
        )
        for c in golden["cases"]
    ]
    return {c["name"]: c for c in make_sim_cases.run_cases(specs, world=world)}


def _case_diff(want: dict, got: dict) -> list[str]:
    """What moved, bit for bit (the golden file's float path)."""
    out = []
    if want["tactile_counts"] != got["tactile_counts"]:
        out.append("  tactile image differs:\n" + _image_diff(want["tactile_counts"], got["tactile_counts"]))
    for key, a in want["expected"].items():
        b = got["expected"][key]
        same = (
            a == b
            if isinstance(a, (str, int)) and not isinstance(a, float)
            else math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)
        )
        if not same:
            out.append(f"  {key}: expected {a!r}, got {b!r}")
    for key in ("valid", "truth_class"):
        if want[key] != got[key]:
            out.append(f"  {key}: expected {want[key]!r}, got {got[key]!r}")
    for key, a in want["truth"].items():
        if not _truth_close(a, got["truth"][key]):
            out.append(f"  truth.{key}: expected {a!r}, got {got['truth'][key]!r}")
    return out


def _robust_diff(want: dict, got: dict) -> list[str]:
    """What moved beyond a robust case's margin tolerances (another float path)."""
    m = want["margin"]
    out = []
    counts_a, counts_b = want["tactile_counts"], got["tactile_counts"]
    worst = max(abs(x - y) for ra, rb in zip(counts_a, counts_b) for x, y in zip(ra, rb))
    if worst > m["count_tol"]:
        out.append(
            f"  tactile image differs by up to {worst} counts (tolerance {m['count_tol']}):\n"
            + _image_diff(counts_a, counts_b)
        )
    for key in ("class", "fall_row"):
        if want["expected"][key] != got["expected"][key]:
            out.append(f"  {key}: expected {want['expected'][key]!r}, got {got['expected'][key]!r}")
    d = abs(want["expected"]["score"] - got["expected"]["score"])
    if d > m["score_tol"]:
        out.append(
            f"  score: expected {want['expected']['score']:.4f}, got {got['expected']['score']:.4f} "
            f"(tolerance {m['score_tol']:.4f})"
        )
    for key in ("valid", "truth_class"):
        if want[key] != got[key]:
            out.append(f"  {key}: expected {want[key]!r}, got {got[key]!r}")
    for key, a in want["truth"].items():
        if not _truth_close(a, got["truth"][key], m["truth_tol"]):
            out.append(f"  truth.{key}: expected {a!r}, got {got['truth'][key]!r} (tolerance {m['truth_tol']:.3g})")
    return out


def compare(golden: dict, rerun: dict, bit_for_bit: bool) -> tuple[list[str], list[str]]:
    """(report lines of the cases that changed, names of the cases not compared)."""
    report, skipped = [], []
    for want in golden["cases"]:
        got = rerun[want["name"]]
        if bit_for_bit:
            diff = _case_diff(want, got)
        elif want["margin"]["robust"]:
            diff = _robust_diff(want, got)
        else:
            skipped.append(want["name"])
            continue
        if diff:
            g = want["grasp"]
            report.append(
                f"{want['name']} ({want['object']} at {want['place_xyyaw']}, grasp u={g['u_px']} "
                f"v={g['v_px']} angle={g['angle_deg']}, seed {want['seed']}):\n" + "\n".join(diff)
            )
    return report, skipped


def same_float_path(golden: dict) -> bool:
    from bayesgrasp.core.provenance import float_path

    return golden["float_path"]["float_path_id"] == float_path()["float_path_id"]


def _truth_close(a, b, tol: float = TRUTH_TOL) -> bool:
    """Truth fields: booleans, ints and names exactly; floats (stored rounded to 4 decimals:
    deg, mm, mm/s) within ``tol``, since a last-bit change can flip the 4th decimal."""
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_truth_close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) <= tol
    return a == b and type(a) is type(b)


def test_simulated_trials_reproduce_their_golden_results(golden, rerun, world):
    import mujoco

    from bayesgrasp.core.provenance import float_path

    exact = same_float_path(golden)
    report, skipped = compare(golden, rerun, bit_for_bit=exact)
    where = golden["float_path"]
    here = float_path()
    how = (
        "bit for bit (the same float path)"
        if exact
        else f"within the robust cases' margins (made on {where['simd_level']} {where['libc']}, numpy "
        f"{where['numpy']}, MuJoCo {where['mujoco']}; this machine {here['simd_level']} {here['libc']}, numpy "
        f"{here['numpy']}, MuJoCo {mujoco.__version__}; borderline cases not compared: {', '.join(skipped)})"
    )
    if report:
        pytest.fail(
            f"{len(report)} of {len(golden['cases'])} golden simulated trials changed, compared {how}.\n\n"
            + "\n\n".join(report)
            + f"\n\nIf the change is intended, regenerate: {REGENERATE[world]}",
            pytrace=False,
        )


def test_the_robust_comparison_passes_here_and_catches_a_real_change(golden, rerun, world, cases):
    """The comparison another machine makes: it passes on this machine's own results (their
    differences are within the margins) and fails when the pads grip less (the objects' sliding
    friction against the pads x 0.6): a physics change must not hide inside the tolerances."""
    report, skipped = compare(golden, rerun, bit_for_bit=False)
    assert not report, "\n".join(report)
    robust = [c for c in golden["cases"] if c["margin"]["robust"]]
    specs = [s for s in cases if s[0] in {c["name"] for c in robust}]
    slippery_pads = {c["name"]: c for c in make_sim_cases.run_cases(specs, friction_scale=0.6, world=world)}
    changed, _ = compare({"cases": robust}, slippery_pads, bit_for_bit=False)
    assert len(changed) >= 2, f"a 40 % loss of pad friction moved only {len(changed)} robust golden case(s)"


def test_golden_file_matches_the_generator_and_covers_every_class(golden, world, cases):
    names = [c["name"] for c in golden["cases"]]
    assert names == [c[0] for c in cases], f"stale file; regenerate: {REGENERATE[world]}"
    for c, spec in zip(golden["cases"], cases):
        assert (c["object"], tuple(c["place_xyyaw"]), c["seed"]) == (spec[1], spec[2], spec[4]), c["name"]
        assert (c["grasp"]["u_px"], c["grasp"]["v_px"], c["grasp"]["angle_deg"]) == spec[3], c["name"]
        assert c["expected"]["class"] == c["intended_class"], c["name"]
    assert {c["expected"]["class"] for c in golden["cases"]} == {"failure", "falling", "slippery", "stable"}
    # Another float path compares the robust cases only: they must cover the metric's decided
    # classes (a fall in the default cell is an edge case by nature: every fall found so far is
    # borderline, so falling is checked bit for bit only) and be most of the file.
    robust = [c for c in golden["cases"] if c["margin"]["robust"]]
    assert {c["expected"]["class"] for c in robust} >= {"failure", "slippery", "stable"}
    assert len(robust) >= len(names) // 2, [c["name"] for c in robust]
    assert "float_path_id" in golden["float_path"] and golden["float_path"]["mujoco"] == golden["mujoco"]
    assert 4 <= len(names) <= 10


def test_golden_file_was_made_with_the_default_configs(golden, world):
    from bayesgrasp.core.metric import DEFAULT_CONFIG
    from bayesgrasp.sim import CellConfig

    assert golden["metric_config"] == DEFAULT_CONFIG.to_dict()
    want = make_sim_cases.world_cell_config(world).to_dict()
    if world == "text":
        assert want == CellConfig().to_dict()  # the text world is the default cell
    assert golden["cell_config"] == json.loads(json.dumps(want)), (
        f"the {world} world's cell config changed since the golden file was made; regenerate: {REGENERATE[world]}"
    )


def test_the_robust_comparison_holds_on_numpys_own_kernels(golden, world, cases, monkeypatch):
    """Another float path this machine can take: the simulator's transcendental functions through
    NumPy's own kernels (on an AVX-512 CPU, the SIMD ones ``core/fpmath`` avoids; they moved three
    of the goldens there). The robust cases must stay within their margins."""
    import numpy as np

    from bayesgrasp.core import fpmath

    for name in ("exp", "power", "arccos", "arcsin", "arctan", "arctan2"):
        monkeypatch.setattr(fpmath, name, getattr(np, name))
    robust = [c for c in golden["cases"] if c["margin"]["robust"]]
    specs = [s for s in cases if s[0] in {c["name"] for c in robust}]
    rerun = {c["name"]: c for c in make_sim_cases.run_cases(specs, world=world)}
    report, _ = compare({"cases": robust}, rerun, bit_for_bit=False)
    assert not report, "\n".join(report)
