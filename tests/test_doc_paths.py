"""Every repository path a document or docstring names exists (issue 26).

Scanned: README.md, docs/**/*.md and the docstrings (module, class, function) of every Python file
of the package folders and the tests. A *repository path* is a token that starts with one of the
checkout's top-level folders (``bayesgrasp/``, ``sim/``, ``datagen/``, ``benchmarks/``, ``tests/``,
``docs/``, ``assets/``, ``.ci/``) and is not part of a longer path (``OUT/datagen/vpt.h5`` is an
output, not a repository path); it must name a file or folder of the checkout as it is, so
the installed module's place (``bayesgrasp`` + ``/sim/env.py``) is refused where the checkout has
``sim/env.py``: the folder-to-package mapping is pyproject.toml's
``[tool.setuptools.package-dir]``. A bare module file name (``shards.py``) must be the name of
some Python file of the checkout, or one of the authors' files in ``EXTERNAL``. Tokens with a
placeholder (``*``, ``{``, ``<``, an upper-case segment such as ``PRESET``) are not checked.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOP = ("bayesgrasp", "sim", "datagen", "benchmarks", "tests", "docs", "assets", ".ci")
CODE = ("bayesgrasp", "sim", "datagen", "benchmarks", "tests")
EXTERNAL = frozenset({"tactile_prior.py", "rotate.py", "traindataset.py", "bayesianact.py"})
"""Files of the authors' repository (Schortenger/Bayesian-Grasp) that docs/design-notes/worlds.md
and the sampler cite as the source of a choice (``bayesianact.py``: their Table I loop, the
policy's candidate rule); not files of this checkout."""
_PATH = re.compile(r"(?<![\w./\-])((?:" + "|".join(re.escape(t) for t in TOP) + r")/[\w./\-*{}<>]*)")
_BARE = re.compile(r"(?<![\w./\-])([a-z_][a-z0-9_]*\.py)\b")


def documents(root: Path = ROOT) -> list[tuple[str, str]]:
    """(where, text) of README.md, every docs/**/*.md and every docstring of the code folders."""
    out = [("README.md", (root / "README.md").read_text())]
    out += [(str(p.relative_to(root)), p.read_text()) for p in sorted((root / "docs").rglob("*.md"))]
    for folder in CODE:
        for p in sorted((root / folder).rglob("*.py")):
            tree = ast.parse(p.read_text())
            for node in ast.walk(tree):
                if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                    doc = ast.get_docstring(node, clean=False)
                    if doc:
                        line = getattr(node, "lineno", 1)
                        out.append((f"{p.relative_to(root)}:{line}", doc))
    return out


def _placeholder(token: str) -> bool:
    return any(c in token for c in "*{}<>") or any(seg.isupper() and len(seg) > 1 for seg in token.split("/"))


def missing_paths(root: Path = ROOT) -> list[str]:
    """'where: path' for every repository path or bare module name that does not exist."""
    py_names = {p.name for folder in CODE for p in (root / folder).rglob("*.py")}
    bad = []
    for where, text in documents(root):
        for m in _PATH.finditer(text):
            token = m.group(1).rstrip(".,;:)")
            if not _placeholder(token) and not (root / token).exists():
                bad.append(f"{where}: {token}")
        for m in _BARE.finditer(text):
            if m.group(1) not in py_names | EXTERNAL:
                bad.append(f"{where}: {m.group(1)}")
    return bad


def test_every_path_in_the_docs_and_docstrings_exists():
    bad = missing_paths()
    assert not bad, "paths that do not exist in the checkout:\n" + "\n".join(bad)


def test_a_wrong_path_is_caught(tmp_path):
    for folder in ("docs", *CODE):
        (tmp_path / folder).mkdir()
    (tmp_path / "sim" / "cell.py").write_text('"""The cell; see sim/scene.py and bayesgrasp/sim/cell.py."""\n')
    (tmp_path / "sim" / "scene.py").write_text("")
    (tmp_path / "README.md").write_text(
        "Written by `datagen/shards.py` into `results/PRESET/datagen/vpt.h5`; the reader is `reader.py`.\n"
    )
    (tmp_path / "docs" / "a.md").write_text("See docs/b.md, tests/test_*.py and sim/ and `OUT/sim/x.py`.\n")
    assert sorted(missing_paths(tmp_path)) == [
        "README.md: datagen/shards.py",
        "README.md: reader.py",
        "docs/a.md: docs/b.md",
        "sim/cell.py:1: bayesgrasp/sim/cell.py",
    ]
