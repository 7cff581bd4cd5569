"""bayesgrasp.core.fpmath: CPU-independent transcendental functions, and the simulator's use of them."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from bayesgrasp.core import fpmath

ROOT = Path(__file__).resolve().parents[1]
# The code whose numbers end up in a trial's physics, its labels or a dataset.
SIMULATION_CODE = [ROOT / "sim", ROOT / "datagen", ROOT / "bayesgrasp" / "core"]


@pytest.mark.parametrize(
    ("ours", "ref", "args"),
    [
        (fpmath.exp, math.exp, ((-30.0, 30.0),)),
        (fpmath.arccos, math.acos, ((-1.0, 1.0),)),
        (fpmath.arcsin, math.asin, ((-1.0, 1.0),)),
        (fpmath.arctan, math.atan, ((-50.0, 50.0),)),
        (fpmath.arctan2, math.atan2, ((-5.0, 5.0), (-5.0, 5.0))),
        (fpmath.power, math.pow, ((0.0, 3.0), (-4.0, 6.0))),
    ],
)
def test_each_function_is_the_c_librarys_bit_for_bit_and_keeps_numpys_shapes(ours, ref, args):
    rng = np.random.default_rng(0)
    xs = [rng.uniform(lo, hi, size=(7, 3)) for lo, hi in args]
    got = ours(*xs)
    assert got.shape == (7, 3) and got.dtype == np.float64
    want = np.array([ref(*vals) for vals in zip(*(x.ravel() for x in xs))]).reshape(7, 3)
    assert np.array_equal(got.view(np.uint64), want.view(np.uint64))
    # broadcasting and scalars as NumPy's
    if len(xs) == 2:
        assert ours(xs[0][:, :1], xs[1][0]).shape == (7, 3)
    scalar = ours(*(float(x[0, 0]) for x in xs))
    assert isinstance(scalar, np.float64) and scalar == ref(*(float(x[0, 0]) for x in xs))


def test_out_of_domain_arguments_give_numpys_special_values_not_exceptions():
    with np.errstate(all="ignore"):
        assert np.isinf(fpmath.exp(1000.0)) and fpmath.exp(-1000.0) == 0.0
        assert np.isnan(fpmath.arccos(1.5)) and np.isnan(fpmath.arcsin(-2.0))
        assert np.isnan(fpmath.power(-2.0, 0.5)) and np.isinf(fpmath.power(10.0, 400.0))
        assert np.isnan(fpmath.exp(np.nan))


def _numpy_calls(path: Path, root: Path = ROOT) -> list[str]:
    """'file:line np.NAME' for every use of an affected NumPy function in ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    hits = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in ("np", "numpy")
            and node.attr in fpmath.AFFECTED_NUMPY_FUNCTIONS
        ):
            hits.append(f"{path.relative_to(root)}:{node.lineno} np.{node.attr}")
    return hits


def test_the_simulator_the_dataset_factory_and_the_core_call_no_cpu_dependent_numpy_function():
    """A NumPy transcendental function in the simulation path makes its results depend on the CPU
    (the AVX-512 kernels; core/fpmath.py): use ``bayesgrasp.core.fpmath`` instead."""
    files = [p for d in SIMULATION_CODE for p in sorted(d.rglob("*.py")) if p.name != "fpmath.py"]
    assert len(files) > 30
    hits = [h for p in files for h in _numpy_calls(p)]
    assert not hits, "CPU-dependent NumPy functions (use bayesgrasp.core.fpmath):\n" + "\n".join(hits)


def test_the_scan_finds_an_affected_call(tmp_path):
    src = tmp_path / "mod.py"
    src.write_text("import numpy as np\nx = np.arctan2(1.0, 2.0)\ny = np.sin(1.0)\n")
    assert [h.split()[-1] for h in _numpy_calls(src, tmp_path)] == ["np.arctan2"]
