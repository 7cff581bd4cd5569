"""Graspable objects: plain models (``ObjectModel``) and the registry of named ones."""

from sim.objects.model import CollisionShape, ObjectModel, VisualPart, mass_properties
from sim.objects.registry import get_object, object_names

__all__ = ["CollisionShape", "ObjectModel", "VisualPart", "get_object", "mass_properties", "object_names"]
