"""Packaging and layers (issue 14): one top-level package, lower layers never import higher ones,
and the core imports nothing heavy.

The layer contract (import-linter, configured in pyproject.toml) runs on the built wheel, unpacked:
grimp, import-linter's engine, finds subpackages by walking the root package's folder, and in the
checkout ``sim/``, ``datagen/`` and ``benchmarks/`` are folders beside ``bayesgrasp/``; in the
wheel they are inside it, as a user installs them.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser, as pip vendors it
    from pip._vendor import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"


def _package_dirs() -> dict[str, str]:
    """Import name -> folder in the checkout ([tool.setuptools.package-dir])."""
    return tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]["package-dir"]


def _build_wheel(src: Path, dist: Path) -> Path:
    base = [
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "--no-deps",
        "--quiet",
        "--disable-pip-version-check",
        "-w",
        str(dist),
    ]
    errors = []
    # the build backend of this interpreter if it can build wheels (offline), else pip's isolated build
    for extra in (["--no-build-isolation"], []):
        r = subprocess.run([*base, *extra, str(src)], capture_output=True, text=True, timeout=600)
        wheels = sorted(dist.glob("bayesgrasp-*.whl"))
        if r.returncode == 0 and wheels:
            return wheels[-1]
        errors.append(r.stderr.strip().splitlines()[-1:] or [""])
    pytest.fail(f"could not build the wheel: {errors}")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the checkout's package sources (the checkout stays clean)."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for folder in set(_package_dirs().values()):
        shutil.copytree(ROOT / folder, src / folder, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return _build_wheel(src, tmp / "dist")


@pytest.fixture(scope="module")
def site(wheel, tmp_path_factory) -> Path:
    """The wheel unpacked, as pip would lay it out in site-packages."""
    out = tmp_path_factory.mktemp("site")
    with zipfile.ZipFile(wheel) as z:
        z.extractall(out)
    return out


def test_the_wheel_holds_only_the_bayesgrasp_package(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
    top = {n.split("/")[0] for n in names}
    dist_info = [t for t in top if t.endswith(".dist-info")]
    assert top - set(dist_info) == {"bayesgrasp"} and len(dist_info) == 1, sorted(top)
    # every module of the checkout's package folders and their subfolders is in it, under bayesgrasp/
    want = set()
    for package, folder in _package_dirs().items():
        for f in (ROOT / folder).rglob("*.py"):
            want.add(package.replace(".", "/") + "/" + f.relative_to(ROOT / folder).as_posix())
    assert want <= set(names), sorted(want - set(names))
    assert "bayesgrasp/core/paper_table1.json" in names


def _lint_imports(site: Path, cwd: Path) -> subprocess.CompletedProcess:
    code = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"
    return subprocess.run(
        [sys.executable, "-c", code, "--no-cache", "--no-logo", str(PYPROJECT)],
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": str(site)},
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_layer_contracts_hold_on_the_built_package(site, tmp_path):
    r = _lint_imports(site, tmp_path)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "Contracts: 3 kept, 0 broken." in out, out
    n_files = int(out.split("Analyzed ")[1].split(" files")[0])
    assert n_files >= 100, out  # grimp saw the subpackages mapped from sim/, datagen/, benchmarks/


def test_the_contract_check_catches_an_upward_import(site, tmp_path):
    """The same check on a copy where the simulator imports the learning stack: refused."""
    bad = tmp_path / "site"
    shutil.copytree(site, bad)
    with (bad / "bayesgrasp" / "sim" / "record.py").open("a") as f:
        f.write("\n\ndef _upward():\n    from bayesgrasp.learning import vpt  # noqa\n")
    r = _lint_imports(bad, tmp_path)
    out = r.stdout + r.stderr
    assert r.returncode != 0, out
    assert "bayesgrasp.sim is not allowed to import bayesgrasp.learning" in out, out
    assert "bayesgrasp.sim is not allowed to import torch" in out, out  # the chain reaches PyTorch


HEAVY = ("mujoco", "torch", "torchvision", "cv2", "h5py", "scipy", "matplotlib", "trimesh", "ray")


def _loaded(statement: str, tmp_path: Path) -> list[str]:
    """Which of HEAVY a fresh interpreter holds after ``statement``, run outside the checkout."""
    code = f"import json, sys\n{statement}\nprint(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))"
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_the_core_metric_loads_nothing_heavy(tmp_path):
    assert _loaded("import bayesgrasp.core.metric", tmp_path) == []
    assert _loaded("import bayesgrasp.metric; bayesgrasp.metric.score_tactile", tmp_path) == []
    assert _loaded("import bayesgrasp, bayesgrasp.core.truth_class, bayesgrasp.core.paper", tmp_path) == []


def test_the_dataset_reader_loads_only_numpy_and_h5py(tmp_path):
    """The one VPT reader (and the schema it checks against) is NumPy and h5py: reading a file
    starts no simulator (it once pulled in MuJoCo through the schema's column names)."""
    loaded = _loaded("import bayesgrasp.datagen.reader, bayesgrasp.datagen.info", tmp_path)
    assert not {"mujoco", "torch", "torchvision", "cv2"} & set(loaded), loaded


def test_the_simulator_and_the_dataset_factory_load_no_pytorch_or_opencv(tmp_path):
    loaded = _loaded(
        "import bayesgrasp.sim.env, bayesgrasp.datagen.factory, bayesgrasp.datagen.info, bayesgrasp.datagen.reader",
        tmp_path,
    )
    assert "mujoco" in loaded  # the simulator does load MuJoCo
    assert not {"torch", "torchvision", "cv2"} & set(loaded), loaded


WITHOUT_LEARN = """
import sys
for name in ("torch", "torchvision", "cv2"):  # as if the learn extra were not installed
    sys.modules[name] = None
"""


def test_without_the_learn_extra_the_simulator_metric_and_datagen_work(tmp_path):
    images = tmp_path / "images.json"
    images.write_text(json.dumps([[[100] * 5] * 5]))
    code = WITHOUT_LEARN + (
        "import bayesgrasp.sim.env, bayesgrasp.datagen.factory, bayesgrasp.datagen.info\n"
        "import bayesgrasp.benchmarks.metric_consistency, bayesgrasp.benchmarks.table1, bayesgrasp.benchmarks.reproduce\n"
        "from bayesgrasp.benchmarks.policies import learned_policies\n"
        "assert learned_policies(None, ('random', 'heuristic', 'oracle'), 'random') == {}\n"
        "from bayesgrasp.cli import main\n"
        f"assert main(['metric', {str(images)!r}]) == 0\n"
        "try:\n"
        "    import bayesgrasp.learning.vpt\n"
        "except ModuleNotFoundError as exc:\n"
        "    print('refused:', exc)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "1 image(s): 0 failure, 0 falling, 0 slippery, 1 stable" in r.stdout
    assert (
        "refused: bayesgrasp.learning needs torch, torchvision, cv2, which come with the learning extra: "
        "pip install 'bayesgrasp[learn]'" in r.stdout
    )
