"""The one home of each small helper (issue 26): percentages, strict JSON, the paired statistics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bayesgrasp.core.formatting import num, pct
from bayesgrasp.core.outputs import json_safe, strict_json
from bayesgrasp.core.stats import Z_80, Z_975, mcnemar_exact


def test_pct_formats_and_says_missing():
    assert pct(0.512) == "51" and pct(0.512, 1, suffix=" %") == "51.2 %"
    assert pct(0.05, 1, width=5) == "  5.0" and pct(np.float32(0.25)) == "25"
    for missing in (None, float("nan"), float("inf"), "n/a"):
        assert pct(missing) == "-" and pct(missing, missing="  n/a") == "  n/a"


def test_num_formats_and_says_missing():
    assert num(0.8967) == "0.90" and num(np.float64(2), 1) == "2.0" and num(3) == "3.00"
    for missing in (None, float("nan"), float("-inf"), "n/a"):
        assert num(missing) == "-" and num(missing, missing="   -") == "   -"


def test_strict_json_writes_null_for_nan_and_plain_numbers_for_numpy():
    doc = {"a": float("nan"), "b": (np.float64(1.5), np.int64(3), np.float32(-np.inf)), 2: np.array([[1, 2]])}
    assert json_safe(doc) == {"a": None, "b": [1.5, 3, None], "2": [[1, 2]]}
    text = strict_json(doc)
    assert text.endswith("\n") and "NaN" not in text and json.loads(text)["b"] == [1.5, 3, None]
    with pytest.raises(TypeError, match="not JSON serializable"):
        json_safe({"x": object()})


def test_mcnemar_exact_agrees_with_scipys_binomial_test():
    from scipy.stats import binomtest, norm

    for b in range(0, 40, 3):
        for c in range(0, 40, 4):
            want = 1.0 if b + c == 0 else binomtest(b, b + c, 0.5).pvalue
            assert math.isclose(mcnemar_exact(b, c), want, rel_tol=1e-12), (b, c)
    assert (Z_975, Z_80) == (norm.ppf(0.975), norm.ppf(0.8))
    with pytest.raises(ValueError, match="must be >= 0"):
        mcnemar_exact(-1, 2)
