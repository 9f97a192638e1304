"""Scenes (MJCF of static geoms + a mission) and the ESDF built from them (or from a scan: world/scan.py)."""

from .scene import Mission, Scene, SceneError, list_scenes, load_scene

__all__ = ["Esdf", "build_esdf", "load_or_build_esdf", "Mission", "Scene", "SceneError", "list_scenes", "load_scene"]


def __getattr__(name):
    # the ESDF needs torch (seconds to import): loaded when asked for, so the sim-vehicle starts without it
    if name in ("Esdf", "build_esdf", "load_or_build_esdf"):
        from . import esdf

        return getattr(esdf, name)
    raise AttributeError(name)
