"""The README's main job, ``bash .ci/reproduce --preset tiny``, from a fresh ``git clone`` of this
checkout: every stage end to end, real simulation and training (a few minutes).

The clone gets the checkout's committed files plus its uncommitted changes to tracked files
(untracked files are left out, as a push would leave them out). Its ``.venv`` reuses this
environment's packages through a ``.pth`` line (as tools/mkwt.sh does), so ``.ci/setup`` finds
every dependency installed and only installs the clone itself in editable mode; the command
then runs the clone's code in the clone's folder, with its default output folder. So the
first command of the README can never break silently again (it once died on a missing
``results/``). The other tests here read that run's outputs.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import bayesgrasp
from bayesgrasp.cli import main

REPO = Path(__file__).resolve().parents[1]


def _site_packages() -> list[str]:
    """This interpreter's package folders (a venv's and those its .pth lines add)."""
    return [p for p in sys.path if p.endswith(("site-packages", "dist-packages")) and Path(p).is_dir()]


def fresh_clone(dest: Path) -> Path:
    """``git clone`` of this checkout at ``dest`` with its tracked changes, and a ``.venv``
    that reuses this environment's packages (nothing installed into it yet)."""
    git = shutil.which("git")
    if git is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout (or no git): nothing to clone")
    subprocess.run([git, "clone", "-q", str(REPO), str(dest)], check=True, timeout=300)
    diff = subprocess.run([git, "-C", str(REPO), "diff", "HEAD", "--binary"], capture_output=True, check=True).stdout
    if diff:
        subprocess.run([git, "-C", str(dest), "apply", "--whitespace=nowarn"], input=diff, check=True, timeout=60)
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(dest / ".venv")], check=True, timeout=300)
    purelib = subprocess.run(
        [str(dest / ".venv/bin/python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    (Path(purelib) / "_reuse_test_environment.pth").write_text("\n".join(_site_packages()) + "\n")
    return dest


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    clone = fresh_clone(tmp_path_factory.mktemp("fresh") / "clone")
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")}
    t0 = time.perf_counter()
    proc = subprocess.run(
        ["bash", ".ci/reproduce", "--preset", "tiny"], cwd=clone, env=env, capture_output=True, text=True, timeout=1800
    )
    seconds = time.perf_counter() - t0
    assert proc.returncode == 0, (proc.stdout[-3000:], proc.stderr[-3000:])
    print(f"\nfresh clone: bash .ci/reproduce --preset tiny took {seconds:.0f} s (set-up included)")
    where = subprocess.run(
        [str(clone / ".venv/bin/python"), "-c", "import bayesgrasp.sim as s; print(s.__file__)"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert Path(where) == clone / "sim" / "__init__.py"  # the clone's code ran, not this checkout's
    out = clone / "results" / "tiny"  # the default output folder, created by the command
    assert (out / "report.md").is_file() and "[reproduce] report:" in proc.stdout
    return out


def test_every_output_file_is_written(tiny_run):
    out = tiny_run
    for rel in (
        "report.md",
        "dataset/vpt.h5",
        "dataset/info.json",
        "eval_scg/report.json",
        "eval_vision/report.json",
        "eval_gre/report.json",
        "models/gre/model.pt",
        "models/scg/model.pt",
        "models/vision/model.pt",
        "models/scg/config.json",
        "models/scg/results.json",
        "metric/summary.json",
        "metric/scatter.png",
        "metric/confusion.csv",
        "table1/table1.md",
        "table1/table1.csv",
        "table1/table1.png",
        "table1/table1_config.json",
        "table1/table1_paired.json",
        "ceiling/known/candidate_ceiling.json",
        "ceiling/known/bank.npz",
        "ceiling/novel/candidate_ceiling.json",
    ):
        assert (out / rel).is_file(), rel
    report = (out / "report.md").read_text()
    for png in [line.split("](")[1].rstrip(")") for line in report.splitlines() if line.startswith("![")]:
        assert (out / png).is_file(), png  # every embedded plot exists


def test_report_numbers_match_the_stage_outputs(tiny_run):
    out = tiny_run
    report = (out / "report.md").read_text()
    scg = json.loads((out / "eval_scg/report.json").read_text())
    assert f"| known objects, test | {100 * scg['test_accuracy']:.0f} % | " in report
    assert report.count(" | 86 % |") == 1  # the paper's known-split test accuracy, beside ours
    for h in scg["holdout"]:
        assert f"| held out: {h['object_name']} | {100 * h['test_accuracy']:.0f} %" in report
    assert "| **leave-one-out mean** |" in report and "balanced" in report
    paired = json.loads((out / "table1/table1_paired.json").read_text())
    assert {(d["set_name"], d["policy"]) for d in paired} == {
        (s, p) for s in ("known", "novel") for p in ("bayesian", "bayesian_best")
    }
    from bayesgrasp.core.stats import mcnemar_exact

    for d in paired:  # the counts add up, and the p-value and verdict are the ones they give
        assert d["both"] + d["only_policy"] + d["only_against"] + d["neither"] == d["n_pairs"] > 0
        assert d["p_value"] == mcnemar_exact(d["only_policy"], d["only_against"])
        b, c = d["only_policy"], d["only_against"]
        assert d["verdict"] == ("undecided" if d["p_value"] >= 0.05 or b == c else "better" if b > c else "worse")
        assert f"McNemar exact p = {d['p_value']:.3g}: **{d['verdict']}** at 0.05" in report
    rho = json.loads((out / "metric/summary.json").read_text())["spearman_rho"]  # None: undefined (NaN)
    rho_txt = "-" if rho is None else f"{rho:.3f}"
    assert f"Spearman's rank correlation of our metric with Hogan's: {rho_txt} (" in report
    with open(out / "table1/table1.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["set"] for r in rows} == {"known", "novel"}
    table_md = (out / "table1/table1.md").read_text()
    for r in rows:
        if r["object"] != "average" and int(r["attempts"]) > 0:
            assert 0 <= int(r["successes"]) <= int(r["attempts"]) <= 1
    assert table_md.split("\n", 2)[2].strip() in report  # the report embeds the table unchanged
    for set_name in ("known", "novel"):
        s = json.loads((out / f"ceiling/{set_name}/candidate_ceiling.json").read_text())["summary"]
        assert s["best"]["n"] == 1 and s["scg_top"]["successes"] <= s["best"]["successes"]
        assert f"- {set_name} set, 1 scenes: scg top {100 * s['scg_top']['rate']:.0f} % [" in report


def test_a_second_run_reuses_every_stage(tiny_run, capsys):
    before = {p: p.stat().st_mtime_ns for p in tiny_run.rglob("stage.json")}
    assert main(["reproduce", "--preset", "tiny", "--out", str(tiny_run)]) == 0
    out = capsys.readouterr().out
    assert out.count("reused (inputs unchanged") == 8
    assert {p: p.stat().st_mtime_ns for p in tiny_run.rglob("stage.json")} == before
    keys = json.loads((tiny_run / "reproduce_config.json").read_text())["stage_keys"]
    for stage in ("dataset", "eval_scg", "metric", "table1"):
        assert keys[stage] == json.loads((tiny_run / stage / "stage.json").read_text())["key"]


def test_worlds_benchmark_collects_each_worlds_run(tiny_run, tmp_path, capsys):
    """The worlds benchmark runs the pipeline per world into OUT/<world>: given the tiny run as its
    ``paper`` folder every stage is reused, and its rows are the paired tests of that run."""
    from bayesgrasp.benchmarks import worlds

    shutil.copytree(tiny_run, tmp_path / "paper")
    assert worlds.main(["--worlds", "paper", "--preset", "tiny", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.count("reused (inputs unchanged") == 8
    doc = json.loads((tmp_path / "worlds.json").read_text())
    paired = json.loads((tiny_run / "table1" / "table1_paired.json").read_text())
    want = [t for t in paired if (t["policy"], t["against"]) == ("bayesian", "vision_based")]
    assert [(r["set"], r["n_pairs"], r["headroom"]) for r in doc["rows"]] == [
        (t["set_name"], t["n_pairs"], t["headroom"]) for t in want
    ]
    assert [r["gain"] for r in doc["rows"]] == [t["rate_policy"] - t["rate_against"] for t in want]
    assert doc["worlds"]["paper"]["cell"]["physics"]["timestep_s"] == 0.001
    assert (tmp_path / "worlds.png").stat().st_size > 0 and "| paper | known |" in (tmp_path / "worlds.md").read_text()


def test_worlds_benchmark_takes_a_world_from_a_folder_made_before(tiny_run, tmp_path, capsys):
    """``--from paper=DIR``: the rows are DIR's paired tests, nothing runs, the folder and its
    stage keys are recorded; a folder of another world, preset or seed is refused, nothing written."""
    from bayesgrasp.benchmarks import worlds

    out = tmp_path / "w"
    assert worlds.main(["--worlds", "paper", "--preset", "tiny", "--out", str(out), "--from", f"paper={tiny_run}"]) == 0
    said = capsys.readouterr().out
    assert "reused" not in said and not (out / "paper").exists()  # read, not run
    doc = json.loads((out / "worlds.json").read_text())
    paired = json.loads((tiny_run / "table1" / "table1_paired.json").read_text())
    want = [t for t in paired if (t["policy"], t["against"]) == ("bayesian", "vision_based")]
    assert [(r["set"], r["n_pairs"], r["headroom"]) for r in doc["rows"]] == [
        (t["set_name"], t["n_pairs"], t["headroom"]) for t in want
    ]
    keys = json.loads((tiny_run / "reproduce_config.json").read_text())["stage_keys"]
    assert doc["sources"]["paper"] == {"folder": str(tiny_run), "stage_keys": keys, "version": bayesgrasp.__version__}
    assert f"paper: read from {tiny_run}" in (out / "worlds.md").read_text()
    for argv, message in (
        (["--worlds", "text", "--preset", "tiny", "--from", f"text={tiny_run}"], "made with world 'paper'"),
        (["--worlds", "paper", "--preset", "quick", "--from", f"paper={tiny_run}"], "preset 'tiny'"),
        (["--worlds", "paper", "--preset", "tiny", "--seed", "1", "--from", f"paper={tiny_run}"], "seed 0"),
        (["--worlds", "paper", "--preset", "tiny", "--from", f"harsh={tiny_run}"], "not among --worlds"),
        (["--worlds", "paper", "--preset", "tiny", "--from", str(tiny_run)], "--from must be WORLD=DIR"),
        (["--worlds", "paper", "--preset", "tiny", "--from", f"paper={tmp_path}"], "not a finished reproduce folder"),
    ):
        assert worlds.main([*argv, "--out", str(tmp_path / "bad")]) == 2, argv
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, (argv, err)
    assert not (tmp_path / "bad").exists()


def test_worlds_benchmark_refuses_a_bad_world_list(tmp_path, capsys):
    from bayesgrasp.benchmarks import worlds

    for bad, said in (
        ("text,moon", "unknown world 'moon'"),
        ("text,text", "names a world twice"),
        (",", "at least one"),
    ):
        assert worlds.main(["--worlds", bad, "--out", str(tmp_path / "w")]) == 2
        assert said in capsys.readouterr().err
    assert not (tmp_path / "w").exists()


def _keys(out: Path) -> dict[str, str]:
    return {p.parent.name: json.loads(p.read_text())["key"] for p in out.glob("*/stage.json")}


def test_changed_code_reruns_the_stages_that_run_it(tiny_run, tmp_path):
    """The metric benchmark's module changed (a copy with one more line of code): its stage runs
    again, with a new key; every other stage, which does not run that module, is reused."""
    from bayesgrasp.benchmarks import metric_consistency
    from bayesgrasp.benchmarks.reproduce import Pipeline, preset
    from bayesgrasp.benchmarks.sources import SourceIndex

    out = tmp_path / "tiny"
    shutil.copytree(tiny_run, out)
    before = _keys(out)
    changed = tmp_path / "metric_consistency.py"
    changed.write_text(Path(metric_consistency.__file__).read_text() + "\nCHANGED = True\n")
    lines: list[str] = []
    sources = SourceIndex(overrides={"bayesgrasp.benchmarks.metric_consistency": changed})
    Pipeline(out, preset("tiny"), 0, False, log=lines.append, sources=sources).run()
    ran = {line.split()[1].rstrip(":") for line in lines if line.endswith(": running")}
    assert ran == {"metric"}, lines
    after = _keys(out)
    assert after["metric"] != before["metric"]
    assert {k: v for k, v in after.items() if k != "metric"} == {k: v for k, v in before.items() if k != "metric"}


def test_unknown_preset_is_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["reproduce", "--preset", "huge", "--out", str(tmp_path / "r")])
    assert e.value.code == 2
    assert "invalid choice: 'huge'" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
