"""Registry of named objects: one table from name to builder, nothing else to keep in sync."""

from __future__ import annotations

from typing import Callable

from sim.errors import UnknownNameError
from sim.objects.model import ObjectModel
from sim.objects import primitives

_BUILDERS: dict[str, Callable[[], ObjectModel]] = {
    "box": primitives.make_box,
    "cylinder": primitives.make_cylinder,
    "heavy_bar": primitives.make_heavy_bar,
}


def object_names() -> list[str]:
    """All registered object names, sorted."""
    return sorted(_BUILDERS)


def get_object(name: str) -> ObjectModel:
    """Build the registered object ``name``; raises UnknownNameError listing valid names."""
    try:
        builder = _BUILDERS[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown object {name!r}; valid names: {', '.join(object_names())}"
        ) from None
    return builder()
