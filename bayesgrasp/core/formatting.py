"""Numbers as text: the one percentage formatter and the one plain-number formatter of the reports
and command outputs (issue 26)."""

from __future__ import annotations

import math


def _finite(x: object) -> float | None:
    """``x`` as a finite float, or None for None, NaN, an infinity or anything not a number."""
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def pct(x: object, digits: int = 0, *, suffix: str = "", width: int = 0, missing: str = "-") -> str:
    """``100 x`` with ``digits`` decimals, right-aligned in ``width`` characters, then ``suffix``
    (``pct(0.512, 1, suffix=" %")`` is ``"51.2 %"``); ``missing`` for None, NaN, an infinity or
    anything that is not a number."""
    v = _finite(x)
    return missing if v is None else f"{100 * v:{width}.{digits}f}{suffix}"


def num(x: object, digits: int = 2, *, missing: str = "-") -> str:
    """``x`` with ``digits`` decimals (``num(0.8967)`` is ``"0.90"``); ``missing`` for None, NaN,
    an infinity or anything that is not a number."""
    v = _finite(x)
    return missing if v is None else f"{v:.{digits}f}"
