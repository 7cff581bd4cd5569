"""Fixtures for the object tests: a session-wide hull cache in a temporary folder.

Imported by tests/test_objects.py and tests/test_user_mesh.py (``from objects_fixtures
import ...``), so no pytest conftest file is needed. The cache starts empty every session, so the
first build of each CoACD object in a session runs CoACD (about a second each).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from bayesgrasp.sim.objects import get_object
from bayesgrasp.sim.objects.hulls import CACHE_ENV
from bayesgrasp.sim.objects.model import ObjectModel


@pytest.fixture(scope="session")
def hull_cache_dir(tmp_path_factory: pytest.TempPathFactory):
    """A temporary hull cache, exported as $BAYESGRASP_CACHE_DIR for the whole session."""
    path: Path = tmp_path_factory.mktemp("hulls")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(path))
        yield path


@pytest.fixture(scope="session")
def built_object(hull_cache_dir: Path) -> Callable[[str], ObjectModel]:
    """``built_object(name)``: the registered object, built once per session."""
    models: dict[str, ObjectModel] = {}

    def build(name: str) -> ObjectModel:
        if name not in models:
            models[name] = get_object(name)
        return models[name]

    return build
