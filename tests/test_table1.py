"""Table I benchmark (benchmarks/table1/, ``bayesgrasp table1``) with real trials."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest

from bayesgrasp.benchmarks.table1 import (
    SUCCESS_SCORE,
    Attempt,
    Table1Config,
    Table1Result,
    attribute,
    heuristic_grasp,
    mcnemar_exact,
    random_grasp,
    run_table1,
    scene_placement_seeds,
    summary_rows,
    wilson_interval,
    write_outputs,
)
from bayesgrasp.cli import main
from bayesgrasp.core.errors import InputError


def test_wilson_interval_matches_the_textbook_case():
    # 8 successes in 10: 95 % Wilson interval 0.490 .. 0.943 (Newcombe 1998, Table I)
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert all(np.isnan(wilson_interval(0, 0)))


def _bar_mask(angle_deg: float) -> np.ndarray:
    """A 100 x 20 px bar centred at (200, 150) with its long axis at ``angle_deg`` (from +u towards -v)."""
    mask = np.zeros((300, 400), np.uint8)
    vv, uu = np.mgrid[0:300, 0:400]
    a = np.deg2rad(angle_deg)
    along = (uu - 200) * np.cos(a) - (vv - 150) * np.sin(a)
    across = (uu - 200) * np.sin(a) + (vv - 150) * np.cos(a)
    mask[(np.abs(along) <= 50) & (np.abs(across) <= 10)] = 1
    return mask


@pytest.mark.parametrize("axis_deg", [0.0, 30.0, 90.0, 135.0])
def test_heuristic_grasps_the_centroid_across_the_principal_axis(axis_deg):
    u, v, angle = heuristic_grasp(_bar_mask(axis_deg), 0)
    assert abs(u - 200) < 0.6 and abs(v - 150) < 0.6
    diff = (angle - (axis_deg + 90.0)) % 180.0
    assert min(diff, 180.0 - diff) < 1.0


def test_random_grasp_lands_on_the_object():
    mask = _bar_mask(30.0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        u, v, a = random_grasp(mask, 0, rng)
        assert mask[int(v), int(u)] == 1 and 0 <= a < 180


def test_attribution_rules():
    mask = _bar_mask(0.0)
    assert attribute(mask, ["bar"], "bar", 0, 0, 30) == "bar"  # grasped wins
    assert attribute(mask, ["bar"], "", 200, 170, 30) == "bar"  # empty grasp 10 px off the bar
    assert attribute(mask, ["bar"], "", 200, 250, 30) == ""  # 90 px away: a miss


def test_bad_config_is_refused():
    with pytest.raises(InputError, match="attempts_per_object must be an integer >= 1"):
        Table1Config(attempts_per_object=0)
    with pytest.raises(InputError, match="unknown policy 'magic'"):
        Table1Config(policies=("magic",))
    with pytest.raises(InputError, match="unknown object set 'tools'"):
        Table1Config(sets=("tools",))
    with pytest.raises(InputError, match="needs trained networks"):
        run_table1(Table1Config(attempts_per_object=1, policies=("bayesian",)), progress=False)
    with pytest.raises(InputError, match="unknown candidate rule 'best'; valid: most_probable, authors"):
        Table1Config(candidate_rule="best")


def test_the_candidate_rules_are_the_policys_and_the_paper_policies_default_to_the_authors():
    from bayesgrasp.benchmarks.table1.config import CANDIDATE_RULES
    from bayesgrasp.policy import CANDIDATE_RULES as POLICY_RULES

    assert CANDIDATE_RULES == POLICY_RULES and Table1Config().candidate_rule == "authors"


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    cfg = Table1Config(
        attempts_per_object=1, sets=("known",), policies=("random", "heuristic", "oracle"), oracle_samples=3, seed=7
    )
    res = run_table1(cfg, progress=False)
    out = tmp_path_factory.mktemp("table1")
    return cfg, res, write_outputs(res, out)


def test_every_object_gets_its_attempts_and_outputs_agree(tiny):
    cfg, res, paths = tiny
    assert not res.shortfall
    rows = summary_rows(res)
    for obj in res.objects["known"]:
        for p in cfg.policies:
            r = next(x for x in rows if x["object"] == obj and x["policy"] == p)
            (a,) = res.scored("known", p, obj)  # targeted: success is a stable score on the target
            assert r["attempts"] == 1 and r["successes"] == int(a.success)
            assert a.success == (a.score > SUCCESS_SCORE and a.grasped_object == obj)
            assert r["wilson_low"] <= r["rate"] <= r["wilson_high"]
    with open(paths[".csv"]) as fh:
        csv_rows = list(csv.DictReader(fh))
    assert len(csv_rows) == len(rows)
    for a, b in zip(csv_rows, rows):
        assert a["object"] == b["object"] and int(a["successes"]) == b["successes"]
    md = paths[".md"].read_text()
    assert "**average**" in md and "heuristic" in md
    assert paths[".png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    meta = json.loads(paths["_config.json"].read_text())
    assert meta["config"]["seed"] == 7 and "mujoco" in meta["package_versions"]
    # the oracle's attempt is the best of its candidates, which include the heuristic grasp
    # (and the random policy's grasp) on the same scene: never below either
    by = {(a.scene, a.policy): a for a in res.attempts}
    scenes = sorted({s for s, p in by if p == "oracle"})
    assert scenes and all((s, "heuristic") in by and (s, "random") in by for s in scenes)
    compared = 0
    for s in scenes:
        o = by[(s, "oracle")]
        for other in (by[(s, "heuristic")], by[(s, "random")]):
            if o.valid and other.valid:
                assert o.score >= other.score
                compared += 1
    assert compared >= len(scenes)  # most attempts are valid: the check is not vacuous


def test_same_seed_reproduces_the_table_exactly(tiny):
    cfg, res, _ = tiny
    again = run_table1(cfg, progress=False)
    as_json = [json.dumps(dataclasses.asdict(a)) for a in res.attempts]  # NaN scores compare equal here
    assert [json.dumps(dataclasses.asdict(a)) for a in again.attempts] == as_json


def test_run_table1_end_to_end_with_stub_learned_policies(tmp_path):
    """The learned policies' path without networks: stubs in their place, real (tiny) simulation."""
    from bayesgrasp.learning.windows import WINDOW_PX, window_origins

    origins = window_origins(400, 300)
    calls: list[tuple[str, np.ndarray]] = []

    def stub(name: str, angle_deg: float):
        def grasp(rgb, rng, allowed, depth):
            assert rgb.shape == (300, 400, 3) and depth.shape == (300, 400)
            calls.append((name, allowed.copy()))
            u0, v0 = origins[int(np.flatnonzero(allowed)[0])]  # the first window that shows the target
            return float(u0 + WINDOW_PX / 2), float(v0 + WINDOW_PX / 2), angle_deg

        return grasp

    cfg = Table1Config(attempts_per_object=1, sets=("known",), policies=("vision_based", "bayesian", "heuristic"))
    res = run_table1(
        cfg, {"vision_based": stub("vision_based", 0.0), "bayesian": stub("bayesian", 90.0)}, progress=False
    )
    assert not res.shortfall and res.scenes_used["known"] >= len(res.objects["known"])
    learned = [a for a in res.attempts if a.policy in ("vision_based", "bayesian")]
    assert [a.policy for a in learned] == [name for name, _ in calls]  # one call per attempt, in order
    names = res.objects["known"]
    for a, (_, allowed) in zip(learned, calls):
        assert a.object_name in names and a.angle_deg == (0.0 if a.policy == "vision_based" else 90.0)
        assert allowed.shape == (20,) and allowed.any()  # the windows showing that scene's target
    # both stubs attempt in every scene: the paired test pairs their valid attempts
    (t,) = res.paired_tests()
    assert (t.policy, t.against) == ("bayesian", "vision_based")
    valid = [{a.scene for a in learned if a.valid and a.policy == p} for p in ("vision_based", "bayesian")]
    assert t.n_pairs == len(valid[0] & valid[1]) > 0
    assert t.both + t.only_policy + t.only_against + t.neither == t.n_pairs
    paths = write_outputs(res, tmp_path)
    assert "McNemar exact p" in paths[".md"].read_text()
    with open(paths["_attempts.csv"]) as fh:
        assert len(list(csv.DictReader(fh))) == len(res.attempts)


def test_the_result_goes_to_json_and_back_equal(tiny):
    cfg, res, paths = tiny
    back = Table1Result.from_json(paths["_result.json"].read_text())
    assert back.config == cfg and back.objects == res.objects and back.scenes_used == res.scenes_used
    as_json = [json.dumps(dataclasses.asdict(a)) for a in res.attempts]  # NaN scores compare equal here
    assert [json.dumps(dataclasses.asdict(a)) for a in back.attempts] == as_json
    obj = res.objects["known"][0]
    k, n = res.successes("known", "heuristic", obj)
    assert back.rate("known", "heuristic", obj) == res.rate("known", "heuristic", obj) == k / n


def test_a_policy_with_its_attempts_on_every_object_stops(tiny):
    cfg, res, _ = tiny
    names = res.objects["known"]
    for p in cfg.policies:
        counts, finished_at = dict.fromkeys(names, 0), None
        for a in res.attempts:
            if a.policy != p:
                continue
            assert finished_at is None, f"{p} attempted in scene {a.scene} after finishing in scene {finished_at}"
            if a.object_name and a.valid:
                counts[a.object_name] += 1
            if all(c >= cfg.attempts_per_object for c in counts.values()):
                finished_at = a.scene
        assert finished_at is not None


def test_mcnemar_exact_matches_the_binomial_case():
    # 1 discordant pair one way, 9 the other: p = 2 * P(X <= 1 | 10, 1/2) = 2 * 11 / 1024
    assert mcnemar_exact(1, 9) == pytest.approx(22 / 1024)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    assert mcnemar_exact(0, 0) == 1.0 and mcnemar_exact(3, 3) == 1.0


def _attempt(scene, policy, success, valid=True):
    return Attempt("known", scene, policy, "screw", 0.0, 0.0, 0.0, 0.9 if success else 0.1, success, True, valid)


def test_paired_test_counts_discordant_scenes_and_gives_the_verdict():
    res = Table1Result(Table1Config(attempts_per_object=1, policies=("vision_based", "bayesian")))
    res.objects["known"] = ("screw",)
    outcomes = [(True, False)] * 2 + [(False, True)] * 10 + [(True, True)] * 5 + [(False, False)] * 3
    for s, (v, b) in enumerate(outcomes):
        res.attempts += [_attempt(s, "vision_based", v), _attempt(s, "bayesian", b)]
    res.attempts += [_attempt(99, "bayesian", True)]  # no partner: not a pair
    res.attempts += [_attempt(98, "bayesian", True), _attempt(98, "vision_based", False, valid=False)]
    (t,) = res.paired_tests()
    assert (t.n_pairs, t.both, t.only_policy, t.only_against, t.neither) == (20, 5, 10, 2, 3)
    assert t.p_value == pytest.approx(mcnemar_exact(10, 2)) and t.p_value < 0.05
    assert t.verdict == "better" and t.rate_policy == 0.75 and t.rate_against == 0.35
    assert "**better** at 0.05" in t.line()
    flipped = res.paired("known", "vision_based", "bayesian")
    assert flipped.verdict == "worse"
    res.attempts = res.attempts[:8]  # 2 (v only) + 2 (b only): undecided
    assert res.paired_tests()[0].verdict == "undecided"


def test_headroom_counts_the_baselines_held_but_unstable_failures():
    res = Table1Result(Table1Config(attempts_per_object=1, policies=("vision_based", "bayesian")))
    res.objects["known"] = ("screw",)

    def att(scene, policy, score, grasped="screw"):
        success = score > 0.85 and grasped == "screw"  # targeted: lifting another object fails
        return Attempt("known", scene, policy, "screw", 0, 0, 0, score, success, bool(grasped), True, "", grasped)

    # vision: 6 stable, 2 slipped, 1 fell, 1 lifted a neighbour stably; bayesian: 10 stable
    vision = [(0.9, "screw")] * 6 + [(0.7, "screw"), (0.6, "screw"), (0.3, "screw"), (0.9, "yogurt")]
    for s, (score, grasped) in enumerate(vision):
        res.attempts += [att(s, "vision_based", score, grasped), att(s, "bayesian", 0.9)]
    (t,) = res.paired_tests()
    assert t.against_held_unstable == 3  # the slips and the fall; not the neighbour, not the stable ones
    assert t.headroom == pytest.approx(0.3)
    assert (t.only_policy, t.only_against) == (4, 0)
    # Connor's approximation at psi = 0.4, d = 0.3
    za, zb = 1.959963984540054, 0.8416212335729143
    assert t.pairs_needed == np.ceil((za * 0.4**0.5 + zb * (0.4 - 0.09) ** 0.5) ** 2 / 0.09)
    assert "headroom 30 %" in t.headroom_line()
    none = res.paired("known", "bayesian", "bayesian")  # bayesian never held without stability
    assert none.against_held_unstable == 0 and none.pairs_needed == float("inf")
    assert "no gain is possible" in none.headroom_line()
    assert t.to_dict()["pairs_needed"] == t.pairs_needed


def test_table1_scenes_are_disjoint_from_the_dataset_scenes_of_the_same_seed():
    from bayesgrasp.datagen.config import DatagenConfig
    from bayesgrasp.datagen.plan import scene_specs

    for seed in (0, 1, 7):
        specs = scene_specs(
            DatagenConfig(objects=("screw", "yogurt"), grasps_per_object=40, grasps_per_scene=1, seed=seed)
        )
        dataset = {spec.placement_seed(seed, a) for spec in specs for a in range(3)}
        table = set(scene_placement_seeds(seed, "known", 200)) | set(scene_placement_seeds(seed, "novel", 200))
        assert len(dataset) == 240 and len(table) == 400 and not dataset & table


def test_cli_bad_input_exit_2(tmp_path, capsys):
    assert main(["table1", "--out", str(tmp_path / "t"), "--attempts", "0"]) == 2
    assert "--attempts must be an integer >= 1" in capsys.readouterr().err
    assert main(["table1", "--out", str(tmp_path / "t"), "--policies", "bayesian"]) == 2
    assert "need --models DIR" in capsys.readouterr().err
    assert main(["table1", "--out", str(tmp_path / "t"), "--models", str(tmp_path), "--policies", "bayesian"]) == 2
    assert "missing checkpoint(s)" in capsys.readouterr().err
    assert main(["table1", "--out", str(tmp_path / "t"), "--select", "best_of_top_windows"]) == 2
    assert "add --candidate-rule most_probable" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_novel_mesh_folder_adds_user_meshes_to_the_novel_set(tmp_path, capsys):
    import trimesh

    folder = tmp_path / "meshes"
    folder.mkdir()
    trimesh.creation.box(extents=(60.0, 40.0, 30.0)).export(folder / "brick.stl")  # millimetres
    (folder / "manifest.json").write_text(json.dumps({"brick.stl": {"mass_g": 120, "scale": 0.001}}))
    from bayesgrasp.cli.table1 import load_novel_meshes

    objs = load_novel_meshes(folder)
    assert [o.name for o in objs] == ["brick"] and abs(objs[0].mass_kg - 0.120) < 1e-9
    out = tmp_path / "t1"
    assert (
        main(
            [
                "table1",
                "--out",
                str(out),
                "--sets",
                "novel",
                "--policies",
                "heuristic",
                "--attempts",
                "1",
                "--novel-mesh",
                str(folder),
                "--no-progress",
            ]
        )
        == 0
    )
    with open(out / "table1.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["object"] == "brick"]
    assert len(rows) == 1 and rows[0]["attempts"] == "1"
    meta = json.loads((out / "table1_config.json").read_text())
    assert "brick" in meta["objects"]["novel"] and meta["novel_mesh"] == str(folder)
    # a bad manifest is one line, exit 2
    (folder / "manifest.json").write_text(json.dumps({"brick.stl": {"scale": 0.001}}))
    capsys.readouterr()
    assert (
        main(
            [
                "table1",
                "--out",
                str(tmp_path / "t2"),
                "--sets",
                "novel",
                "--policies",
                "heuristic",
                "--novel-mesh",
                str(folder),
            ]
        )
        == 2
    )
    assert "entry 'brick.stl' needs a mass_g" in capsys.readouterr().err


@pytest.fixture(scope="module")
def tiny_models(tmp_path_factory):
    """Briefly trained GRE, SCG and vision networks (synthetic bars: their quality does not
    matter, that each process ranks with the same ones does)."""
    from bayesgrasp.learning import training, vpt

    models = tmp_path_factory.mktemp("models")
    data = vpt.synthetic_bar_data(np.random.default_rng(0), n_scenes=6)
    cfg = training.TrainConfig(arch="cnn", input_px=32, epochs=1, batch_size=16, augment_180=False)
    for kind in ("gre", "scg", "vision"):
        training.train(data, kind, cfg, models / kind, progress=False)
    return models


def test_two_processes_give_the_attempts_of_one(tiny_models, tmp_path):
    """``processes=2``: the novel set (with a user mesh, which must cross to the spawned process)
    runs beside the known one, the learned policies loaded there from the same models folder;
    every attempt, scene count and object list equals the one-process run's."""
    import trimesh

    from bayesgrasp.benchmarks.policies import LearnedSource
    from bayesgrasp.sim.objects.user_mesh import load_user_mesh

    mesh = tmp_path / "brick.stl"
    trimesh.creation.box(extents=(0.06, 0.04, 0.03)).export(mesh)
    extra = [load_user_mesh(mesh, 120)]
    cfg = Table1Config(attempts_per_object=1, policies=("vision_based", "bayesian", "heuristic"), seed=11)
    source = LearnedSource(tiny_models, "random")
    one = run_table1(cfg, source, extra, progress=False)
    two = run_table1(cfg, source, extra, progress=False, processes=2)
    assert [a.set_name for a in one.attempts].count("novel") > 0 and "brick" in one.objects["novel"]
    as_json = [json.dumps(dataclasses.asdict(a)) for a in one.attempts]  # NaN scores compare equal here
    assert [json.dumps(dataclasses.asdict(a)) for a in two.attempts] == as_json
    assert (two.objects, two.scenes_used, two.shortfall) == (one.objects, one.scenes_used, one.shortfall)
    # callables cannot cross processes; a missing checkpoint is the same one line as in one process
    with pytest.raises(InputError, match="LearnedSource"):
        run_table1(cfg, source.policies(cfg.policies), progress=False, processes=2)
    with pytest.raises(InputError, match="missing checkpoint"):
        run_table1(cfg, LearnedSource(tmp_path / "none"), progress=False, processes=2)
