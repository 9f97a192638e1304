"""Scenes (MJCF of static geoms + a mission) and the ESDF built from them."""

from .esdf import Esdf, build_esdf, load_or_build_esdf
from .scene import Mission, Scene, SceneError, list_scenes, load_scene

__all__ = ["Esdf", "build_esdf", "load_or_build_esdf", "Mission", "Scene", "SceneError", "list_scenes", "load_scene"]
