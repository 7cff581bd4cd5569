"""The JSON file a benchmark script leaves: the arguments it ran with and what it measured."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bayesgrasp.core.outputs import atomic_write_text


def write_results(out: Path, name: str, args: argparse.Namespace, results: dict) -> Path:
    """Write ``{"args": vars(args), "results": results}`` to ``out / name`` through a temporary
    name (``out`` created if missing; check it with ``core.outputs.check_dir`` before the work)
    and print where it went."""
    out.mkdir(parents=True, exist_ok=True)
    path = atomic_write_text(out / name, json.dumps({"args": vars(args), "results": results}, indent=2))
    print(f"saved {path}")
    return path
