"""The dataset factory (datagen) on real MuJoCo trials, real HDF5 files, real processes and Ray.

One small dataset (2 objects x 6 grasps, 3 grasps per scene, 1 scene per shard: 4 shards,
12 trials) is made once in this process; the other runs (2 workers, Ray, killed and resumed)
must reproduce it exactly.
"""

from __future__ import annotations

import json
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from bayesgrasp.cli import main
from bayesgrasp.core.constants import PAD_CHANNELS, RANDOMIZATION_PARAMETERS
from bayesgrasp.core.errors import InputError
from bayesgrasp.datagen import schema
from bayesgrasp.datagen.config import DatagenConfig, RunOptions
from bayesgrasp.datagen.factory import generate
from bayesgrasp.datagen.plan import scene_specs, shard_specs
from bayesgrasp.datagen.sampling import SamplingConfig, object_frame, sample_grasps
from bayesgrasp.sim.randomize import DomainSample

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = ("tennis_container", "yogurt")
ARGS = [
    "--objects",
    ",".join(OBJECTS),
    "--grasps-per-object",
    "6",
    "--grasps-per-scene",
    "3",
    "--scenes-per-shard",
    "1",
    "--seed",
    "3",
]
CFG = DatagenConfig(objects=OBJECTS, grasps_per_object=6, grasps_per_scene=3, scenes_per_shard=1, seed=3)
QUIET = RunOptions(progress=False)


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("base") / "vpt.h5"
    s = generate(CFG, out, QUIET)
    assert s.n_scenes == 4 and s.n_grasps == 12 and s.shards_computed == 4 and s.trials_run == 12
    return out


def content(path: Path) -> dict:
    """Every attribute and dataset of a file, as Python / numpy values."""
    out = {}
    with h5py.File(path, "r") as f:
        for k, v in f.attrs.items():
            out[f"@{k}"] = v.item() if isinstance(v, np.generic) else v
        for g in ("scenes", "grasps"):
            for k, ds in f[g].items():
                out[f"{g}/{k}"] = ds.asstr()[()] if h5py.check_string_dtype(ds.dtype) else ds[()]
    return out


def assert_same_content(a: Path, b: Path) -> None:
    ca, cb = content(a), content(b)
    assert sorted(ca) == sorted(cb)
    for k in ca:
        if isinstance(ca[k], np.ndarray):
            assert ca[k].dtype == cb[k].dtype, k
            assert np.array_equal(ca[k], cb[k], equal_nan=ca[k].dtype.kind == "f"), k
        else:
            assert ca[k] == cb[k], k


def run_cli(capsys, argv: list[str]) -> tuple[int, str, str]:
    capsys.readouterr()
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if line]
    assert len(lines) == 1, err
    return lines[0]


# ------------------------------------------------------------------------------- the file


def _doc_tables() -> dict[str, list[tuple[str, str]]]:
    """(name, type column) rows of each table of docs/dataset_schema.md, by section title."""
    text = (ROOT / "docs" / "dataset_schema.md").read_text()
    tables, section = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            section = line[3:].split()[0].strip("`")
        m = re.match(r"\|\s*`([^|]+)`\s*\|\s*([^|]+)\|", line)
        if m and section:
            for name in m.group(1).split("`, `"):
                tables.setdefault(section, []).append((name.strip("`"), m.group(2).strip()))
    return tables


def test_file_matches_the_documented_schema(base):
    tables = _doc_tables()
    with h5py.File(base, "r") as f:
        n_s, n_g = f["scenes/rgb"].shape[0], f["grasps/u_px"].shape[0]
        assert (n_s, n_g) == (4, 12)
        doc_attrs = dict(tables["Root"])
        assert set(doc_attrs) == set(f.attrs) == set(schema.ROOT_ATTRS)
        for name, typ in doc_attrs.items():
            v = f.attrs[name]
            py = {"int": (int, np.integer), "str": (str,), "bool": (bool, np.bool_)}[typ]
            assert isinstance(v, py), (name, type(v))
        assert f.attrs["schema_version"] == 2 and f.attrs["complete"]
        assert f.attrs["image_width_px"] == 400 and f.attrs["image_height_px"] == 300
        assert json.loads(f.attrs["config_json"]) == CFG.to_dict()
        assert set(json.loads(f.attrs["package_versions_json"])) >= {"mujoco", "numpy", "h5py", "bayesgrasp"}
        optional = [(n, t) for n, t in tables["/grasps"] if f"grasps/{n}" in schema.OPTIONAL_FIELDS]
        assert {n: t.split(" |")[0].split(". ")[0] for n, t in optional} == {
            n: f"(N,) {np.dtype(d).name}" for n, (d, _) in schema.DENSE_GRASP_FIELDS.items()
        }  # the dense sampler's datasets, documented (tests/test_dense_windows.py writes them)
        for group, size in (("/scenes", n_s), ("/grasps", n_g)):
            rows = [r for r in tables[group] if r not in optional]
            assert {n for n, _ in rows} == set(f[group]), group
            for name, typ in rows:
                ds = f[f"{group}/{name}"]
                m = re.match(r"\(([^)]*)\)\s*(.*)", typ)
                dims = [d.strip() for d in m.group(1).split(",") if d.strip()]
                shape = tuple(size if d in ("S", "N") else int(d) for d in dims)
                assert ds.shape == shape, (name, ds.shape, shape)
                doc_dtype = m.group(2).split()[0]
                if doc_dtype == "str":
                    assert h5py.check_string_dtype(ds.dtype) is not None, name
                else:
                    assert ds.dtype == np.dtype(doc_dtype), (name, ds.dtype)
                assert ds.compression == "gzip" and ds.compression_opts == 4, name
                assert ds.chunks is not None and (ds.chunks[1:] == ds.shape[1:]), name
        # version 2: the column names of the two new datasets, and the nominal randomisation
        assert list(f["grasps/pad_channels"].attrs["channels"]) == list(PAD_CHANNELS)
        assert list(f["grasps/randomization"].attrs["parameters"]) == list(RANDOMIZATION_PARAMETERS)
        nominal = DomainSample.nominal(CFG.cell).as_array()
        np.testing.assert_array_equal(f["grasps/randomization"][()], np.tile(nominal, (n_g, 1)))
        pad, valid = f["grasps/pad_channels"][()], f["grasps/valid"][()]
        assert np.all(np.isfinite(pad[valid][..., :3]))


def test_content_is_consistent_and_loads_with_the_reader(base):
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.learning.vpt import load_vpt
    from bayesgrasp.learning.vpt_dataset import VPTSampleDataset

    c = content(base)
    valid = c["grasps/valid"]
    r = score_tactile(c["grasps/tactile_counts"])
    np.testing.assert_array_equal(c["grasps/score"], r.score.astype(np.float32))
    np.testing.assert_array_equal(c["grasps/class"], r.cls)
    assert all((reason == "") == v for reason, v in zip(c["grasps/invalid_reason"], valid))
    assert len(set(c["grasps/trial_seed"].tolist())) == 12 and len(set(c["scenes/seed"].tolist())) == 4
    np.testing.assert_array_equal(c["grasps/scene_index"], np.repeat(np.arange(4), 3))
    names = [json.loads(s) for s in c["scenes/object_names"]]
    assert names == [["tennis_container"], ["yogurt"], ["tennis_container"], ["yogurt"]]
    assert np.all(np.isfinite(c["scenes/object_poses"][:, 0])) and np.all(np.isnan(c["scenes/object_poses"][:, 1:]))
    for s in range(4):  # the scene's object is visible and the grasps were drawn around it
        ys, xs = np.nonzero(c["scenes/object_mask"][s] == 1)
        g = c["grasps/scene_index"] == s
        d = np.hypot(c["grasps/u_px"][g] - xs.mean(), c["grasps/v_px"][g] - ys.mean())
        assert len(xs) > 500 and np.all(d < 160)
    # truth fields agree: nothing grasped -> not lifted, never dropped; lifted -> not lost in the lift
    none = (c["grasps/object_name"] == "") & valid
    assert not c["grasps/lifted"][none].any() and np.all(c["grasps/drop_phase"][none] == -1)
    assert np.all(c["grasps/drop_phase"][c["grasps/lifted"]] != 0)
    assert np.all(np.isnan(c["grasps/rotation_deg"][~c["grasps/lifted"]]))
    # a small real run holds at least three of the four classes
    assert len(set(c["grasps/class"][valid].tolist())) >= 3, c["grasps/class"]

    d = load_vpt(base)
    assert d.n_scenes == 4 and d.n_grasps == int(valid.sum()) and d.seed == 3
    aug = d.with_180_augmentation()
    assert aug.n_grasps == 2 * d.n_grasps
    ds = VPTSampleDataset(base, augment_180=True)
    assert len(ds) == 2 * d.n_grasps
    first, rot = ds[0], ds[d.n_grasps]
    assert first["image"].shape == (3, 300, 400) and first["tactile"].shape == (5, 5)
    assert rot["rotated"] and rot["grasp_row"] == first["grasp_row"]
    assert float(rot["grasp"][0]) == pytest.approx(399 - float(first["grasp"][0]))
    np.testing.assert_array_equal(rot["tactile"].numpy(), first["tactile"].numpy())


def test_readers_refuse_an_unknown_schema_version(base, tmp_path, capsys):
    from bayesgrasp.learning.vpt_dataset import VPTSampleDataset

    p = tmp_path / "v7.h5"
    shutil.copy(base, p)
    with h5py.File(p, "a") as f:
        f.attrs["schema_version"] = 7
    with pytest.raises(InputError, match=r"schema_version 7 is not supported; this reader reads schema_version 1, 2$"):
        VPTSampleDataset(p)
    code, _, err = run_cli(capsys, ["dataset", "info", str(p)])
    assert code == 2 and "schema_version 7 is not supported" in one_line_error(err)


# ------------------------------------------------------------------------------- determinism


def test_two_workers_give_the_same_file(base, tmp_path):
    out = tmp_path / "w2.h5"
    s = generate(CFG, out, RunOptions(workers=2, progress=False))
    assert s.shards_computed == 4
    assert_same_content(base, out)


def test_a_reused_engine_drops_an_abandoned_run_and_names_a_dead_worker(base, tmp_path):
    import multiprocessing as mp

    from bayesgrasp.core.errors import SimulationError
    from bayesgrasp.datagen.engines import open_engine

    opts = RunOptions(workers=2, progress=False)
    with open_engine(CFG, opts) as engine:
        engine.wait_ready()
        run = engine.map(shard_specs(CFG))
        next(run)
        run.close()  # the consumer stops after one shard: the rest of that run must not leak into the next
        out = tmp_path / "reused.h5"
        s = generate(CFG, out, opts, overwrite=True, engine=engine)
        assert s.shards_computed == 4
        assert_same_content(base, out)
        # an abandoned run never closed: the next run stops it, and resuming it then says so
        left = engine.map(shard_specs(CFG))
        next(left)
        again = tmp_path / "again.h5"
        generate(CFG, again, opts, overwrite=True, engine=engine)
        assert_same_content(base, again)
        with pytest.raises(RuntimeError, match=r"^datagen run\d+ was superseded by a newer run on its engine$"):
            next(left)
        (worker,) = mp.active_children()
        worker.kill()
        worker.join()
        # its first shard is queued to it at once: the run must stop with its name, not hang
        with pytest.raises(SimulationError, match=r"^datagen worker process 1 died \(exit code -9; .*--resume$"):
            list(engine.map(shard_specs(CFG)))


def test_ray_gives_the_same_file(base, tmp_path):
    ray = pytest.importorskip("ray")
    out = tmp_path / "ray.h5"
    try:  # the engine starts a local Ray instance with num_cpus = workers, and shuts it down
        generate(CFG, out, RunOptions(engine="ray", workers=2, progress=False))
        assert not ray.is_initialized()
    finally:
        if ray.is_initialized():
            ray.shutdown()
    assert_same_content(base, out)


def test_seeds_and_layout_do_not_depend_on_the_shard_size():
    import dataclasses

    a = scene_specs(CFG)
    b = scene_specs(dataclasses.replace(CFG, scenes_per_shard=3))
    assert a == b
    assert [s.placement_seed(3, 0) for s in a] == [s.placement_seed(3, 0) for s in b]
    assert len({s.placement_seed(3, 0) for s in a}) == 4
    assert a[0].trial_seeds(3) != a[0].trial_seeds(4)
    sh = shard_specs(dataclasses.replace(CFG, scenes_per_shard=3))
    assert [len(s.scenes) for s in sh] == [3, 1] and [s.first_grasp for s in sh] == [0, 9]
    # an object's last scene runs the remainder; multi-object scenes put the target first
    c = DatagenConfig(
        objects=("screw", "yogurt", "flashlight"), grasps_per_object=7, grasps_per_scene=3, objects_per_scene=2
    )
    specs = scene_specs(c)
    assert [s.n_grasps for s in specs] == [3, 3, 3, 3, 3, 3, 1, 1, 1]
    assert [s.object_names[0] for s in specs[:3]] == ["screw", "yogurt", "flashlight"]
    assert all(len(set(s.object_names)) == 2 for s in specs)


def test_sampling_covers_the_object_and_is_seeded():
    mask = np.zeros((300, 400), np.uint8)
    mask[140:160, 100:300] = 1  # a bar along u: 200 x 20 px
    fr = object_frame(mask, 1)
    np.testing.assert_allclose(fr.center_px, [199.5, 149.5])
    np.testing.assert_allclose(np.abs(fr.major), [1, 0], atol=1e-9)
    assert fr.half_length_px == pytest.approx(99.5) and fr.half_width_px == pytest.approx(9.5)
    cfg = SamplingConfig()
    g = sample_grasps(fr, 2000, np.random.default_rng(0), cfg, 400, 300)
    assert g.dtype == np.float32 and g.shape == (2000, 3)
    np.testing.assert_array_equal(g, sample_grasps(fr, 2000, np.random.default_rng(0), cfg, 400, 300))
    assert np.all((g[:, 0] >= 0) & (g[:, 0] <= 399) & (g[:, 1] >= 0) & (g[:, 1] <= 299))
    assert np.all((g[:, 2] >= 0) & (g[:, 2] < 180))
    on_bar = mask[np.round(g[:, 1]).astype(int), np.round(g[:, 0]).astype(int)] == 1
    assert 0.75 < on_bar.mean() < 0.95  # mostly on the object, some around it
    assert g[:, 0].min() < 110 and g[:, 0].max() > 290  # the whole length, both ends
    across = np.abs(g[:, 2] - 90) < 3 * cfg.angle_sigma_deg  # finger line along v: across the bar
    expected = (1 - cfg.p_uniform_angle) + cfg.p_uniform_angle * 6 * cfg.angle_sigma_deg / 180
    assert abs(across.mean() - expected) < 0.03
    with pytest.raises(InputError, match="p_around must be in"):
        SamplingConfig(p_around=1.5)


def test_config_validation():
    with pytest.raises(InputError, match=r"^grasps_per_object must be an integer >= 1, got 0$"):
        DatagenConfig(objects=("screw",), grasps_per_object=0)
    with pytest.raises(InputError, match=r"objects_per_scene 3 needs at least 3 objects; there are 2"):
        DatagenConfig(objects=("screw", "yogurt"), grasps_per_object=1, objects_per_scene=3)
    with pytest.raises(InputError, match="unknown object 'nope'"):
        DatagenConfig(objects=("nope",), grasps_per_object=1)
    with pytest.raises(InputError, match=r"seed must be an integer in \[0, "):
        DatagenConfig(objects=("screw",), grasps_per_object=1, seed=-1)
    with pytest.raises(InputError, match="engine must be one of local, ray"):
        RunOptions(engine="dask")


# ------------------------------------------------------------------------------- crash safety


def _tree(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


KILL_AFTER_SHARDS = """
import os, signal, sys

from bayesgrasp.cli import main
from bayesgrasp.datagen import shards

write_shard, written = shards.write_shard, []


def write_then_die(*args, **kwargs):  # the real writer; SIGKILL once the k-th shard is whole on disk
    written.append(write_shard(*args, **kwargs))
    if len(written) == int(sys.argv[1]):
        os.kill(os.getpid(), signal.SIGKILL)
    return written[-1]


shards.write_shard = write_then_die
sys.exit(main(sys.argv[2:]))
"""


def test_killed_run_resumes_to_the_same_file(base, tmp_path, capsys):
    from bayesgrasp.learning.vpt import load_vpt

    out = tmp_path / "killed.h5"
    sdir = tmp_path / "killed.h5.shards"
    # a real run of the command in its own process, killed with SIGKILL right after its second
    # shard file is complete: the same point every time (workers 1: shards run in order)
    argv = ["datagen", *ARGS, "--out", str(out), "--workers", "1", "--no-progress"]
    proc = subprocess.run(
        [sys.executable, "-c", KILL_AFTER_SHARDS, "2", *argv], cwd=tmp_path, capture_output=True, timeout=600
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    assert not out.exists(), "the run finished before it was killed"
    shard_files = sorted(p.name for p in sdir.glob("shard_*.h5"))
    assert shard_files == ["shard_00000.h5", "shard_00001.h5"]
    for p in tmp_path.rglob("*.h5*"):  # nothing the killed run left reads as a complete dataset
        if p.is_file():
            with pytest.raises(InputError):
                load_vpt(p)

    # without --resume the unfinished run is refused, and kept
    before = _tree(sdir)
    code, _, err = run_cli(capsys, ["datagen", *ARGS, "--out", str(out), "--no-progress"])
    assert code == 2 and "holds an unfinished run; pass --resume to continue it or --overwrite" in one_line_error(err)
    # --resume with other arguments is refused, and nothing is lost
    code, _, err = run_cli(capsys, ["datagen", *ARGS[:-1], "4", "--out", str(out), "--resume", "--no-progress"])
    assert code == 2 and "was made with another config (differs in seed)" in one_line_error(err)
    assert _tree(sdir) == before

    # a corrupt shard is refused with its name; nothing is deleted
    first = sdir / "shard_00000.h5"
    first.write_bytes(first.read_bytes()[: len(first.read_bytes()) // 2])
    before = _tree(sdir)
    code, _, err = run_cli(capsys, ["datagen", *ARGS, "--out", str(out), "--resume", "--no-progress"])
    line = one_line_error(err)
    assert code == 2 and f"corrupt shard {first}" in line and "delete it and run again with --resume" in line
    assert _tree(sdir) == before and not out.exists()

    # delete it as told, leave a half-written shard behind, resume: the uninterrupted file
    first.unlink()
    (sdir / "shard_00003.h5.tmp").write_bytes(b"half a shard")
    code, stdout, err = run_cli(
        capsys, ["datagen", *ARGS, "--out", str(out), "--resume", "--no-progress", "--workers", "1", "--json"]
    )
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["shards_reused"] == len(shard_files) - 1 and summary["shards_computed"] == 5 - len(shard_files)
    assert summary["trials_run"] == 3 * summary["shards_computed"]
    assert not sdir.exists()
    assert_same_content(base, out)


# ------------------------------------------------------------------------------- bad input


def test_bad_input_is_one_line_exit_2_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "x.h5"
    cases = [
        (
            ["--objects", "known,nope", "--grasps-per-object", "5"],
            "unknown object 'nope'; valid: a set (primitive, known, novel) or names ",
        ),
        (["--objects", "screw", "--grasps-per-object", "0"], "--grasps-per-object must be an integer >= 1, got 0"),
        (
            ["--objects", "screw", "--grasps-per-object", "2", "--engine", "local", "--address", "1.2.3.4:6379"],
            "--address is only used with --engine ray",
        ),
        (
            ["--objects", "screw", "--grasps-per-object", "2", "--engine", "ray", "--address", "127.0.0.1:1"],
            "Ray",
        ),  # "cannot reach the Ray cluster at --address 127.0.0.1:1: ..." (or: Ray not installed)
    ]
    for args, msg in cases:
        code, _, err = run_cli(capsys, ["datagen", *args, "--out", str(out)])
        assert code == 2 and msg in one_line_error(err), err
    (tmp_path / "afile").write_text("x")
    for bad, msg in (
        (Path("/sys/bayesgrasp-test/x.h5"), "/sys/bayesgrasp-test"),  # not even root may write there
        (tmp_path / "afile" / "x.h5", "afile is a file, not a folder"),
        (tmp_path / "x.txt", "--out must name a .h5 or .hdf5 file"),
        (tmp_path, "--out must name a .h5 or .hdf5 file"),
    ):
        code, _, err = run_cli(capsys, ["datagen", "--objects", "screw", "--grasps-per-object", "1", "--out", str(bad)])
        assert code == 2 and msg in one_line_error(err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    with pytest.raises(SystemExit) as e:  # argparse: --resume and --overwrite exclude each other
        main(
            ["datagen", "--objects", "screw", "--grasps-per-object", "1", "--out", str(out), "--resume", "--overwrite"]
        )
    assert e.value.code == 2


def test_existing_output_is_kept_unless_asked(base, tmp_path, capsys):
    out = tmp_path / "vpt.h5"
    shutil.copy(base, out)
    data = out.read_bytes()
    code, _, err = run_cli(capsys, ["datagen", *ARGS, "--out", str(out)])
    assert code == 2 and "exists; pass --overwrite to replace it or --resume to keep it" in one_line_error(err)
    code, _, err = run_cli(capsys, ["datagen", *ARGS[:3], "5", *ARGS[4:], "--out", str(out), "--resume"])
    assert code == 2 and "was made with another config (differs in grasps_per_object)" in one_line_error(err)
    code, stdout, _ = run_cli(capsys, ["datagen", *ARGS, "--out", str(out), "--resume"])
    assert code == 0 and "already complete" in stdout
    assert out.read_bytes() == data
    code, stdout, err = run_cli(
        capsys,
        [
            "datagen",
            "--objects",
            "metal_bar",
            "--grasps-per-object",
            "1",
            "--out",
            str(out),
            "--overwrite",
            "--workers",
            "1",
            "--no-progress",
        ],
    )
    assert code == 0, err
    assert content(out)["grasps/u_px"].shape == (1,) and sorted(p.name for p in tmp_path.iterdir()) == ["vpt.h5"]


# ------------------------------------------------------------------------------- dataset info


def test_dataset_info_counts_plots_and_signal(base, tmp_path, capsys):
    plots = tmp_path / "plots"
    code, stdout, err = run_cli(capsys, ["dataset", "info", str(base), "--plots", str(plots), "--json"])
    assert code == 0, err
    doc = json.loads(stdout)
    c = content(base)
    valid = c["grasps/valid"]
    assert doc["n_scenes"] == 4 and doc["n_grasps"] == 12 and doc["n_valid"] == int(valid.sum()) and doc["complete"]
    assert set(doc["counts"]) <= set(OBJECTS)
    assert sum(sum(v.values()) for v in doc["counts"].values()) == int(valid.sum())
    for k, name in enumerate(("failure", "falling", "slippery", "stable")):
        assert sum(v[name] for v in doc["counts"].values()) == int((c["grasps/class"][valid] == k).sum())
    assert set(doc["signal"]) == set(doc["counts"])
    for row in doc["signal"].values():
        assert row["near_n"] + row["far_n"] <= 6
    names = sorted(p.name for p in plots.iterdir())
    assert names == [
        "score_histogram.png",
        "tactile_failure.png",
        "tactile_falling.png",
        "tactile_slippery.png",
        "tactile_stable.png",
    ]
    assert all((plots / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)
    code, stdout, _ = run_cli(capsys, ["dataset", "info", str(base)])
    assert code == 0 and "signal check" in stdout and "tennis_container" in stdout
    code, _, err = run_cli(capsys, ["dataset", "info", str(tmp_path / "missing.h5")])
    assert code == 2 and "VPT file not found" in one_line_error(err)
    code, _, err = run_cli(capsys, ["dataset", "info", str(base), "--plots", str(tmp_path / "new" / "dir")])
    assert code == 0 and len(list((tmp_path / "new" / "dir").iterdir())) == 5  # missing parents are created
    (tmp_path / "a_file").write_text("")
    code, _, err = run_cli(capsys, ["dataset", "info", str(base), "--plots", str(tmp_path / "a_file" / "dir")])
    assert code == 2 and "a_file is a file, not a folder" in one_line_error(err)
