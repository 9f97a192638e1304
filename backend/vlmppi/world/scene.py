"""Scene loading: a bundled scene by name or any MJCF of static geoms by path, plus its mission.

The user's file is read into an ``MjSpec`` and never written; the drone is attached to a copy in
memory (see ``sim.quadrotor``). Here we only read what the world is made of: the static geoms.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import yaml


class SceneError(ValueError):
    """A scene that cannot be flown: unknown name, malformed MJCF, bad start or goal."""


@dataclass(frozen=True)
class Mission:
    start: np.ndarray  # (3,) world, metres
    goal: np.ndarray  # (3,)

    @property
    def n_long(self) -> np.ndarray:
        d = self.goal - self.start
        d = np.array([d[0], d[1], 0.0])
        n = np.linalg.norm(d)
        if n < 1e-6:
            raise SceneError("start and goal are at the same horizontal position: the mission axis is undefined")
        return d / n

    @property
    def n_lat(self) -> np.ndarray:
        """z x n_long: points LEFT of the mission axis, so a positive lateral offset is left of it."""
        return np.cross([0.0, 0.0, 1.0], self.n_long)


@dataclass(frozen=True)
class StaticGeom:
    type: int  # mujoco.mjtGeom
    size: np.ndarray  # (3,)
    pos: np.ndarray  # (3,) world
    mat: np.ndarray  # (3, 3) world <- geom
    name: str = ""
    vertices: np.ndarray | None = None  # (V, 3) in the geom frame, for meshes


@dataclass
class Scene:
    name: str
    path: Path  # the MJCF file
    mission: Mission
    geoms: list[StaticGeom] = field(default_factory=list)
    notes: str = ""
    extent: tuple[np.ndarray, np.ndarray] | None = None  # a map's bounds when the world is a scan, not geoms

    @property
    def content_hash(self) -> str:
        """Hash of what the world is made of (geometry, not file bytes): the ESDF cache key."""
        h = hashlib.sha256()
        for g in self.geoms:
            h.update(np.array([g.type], dtype=np.int64).tobytes())
            for a in (g.size, g.pos, g.mat):
                h.update(np.round(np.asarray(a, dtype=np.float64), 9).tobytes())
            if g.vertices is not None:
                h.update(np.round(g.vertices.astype(np.float64), 9).tobytes())
        return h.hexdigest()[:24]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds of the finite geoms (planes are infinite and excluded)."""
        lo = np.full(3, np.inf) if self.extent is None else np.array(self.extent[0], dtype=float)
        hi = np.full(3, -np.inf) if self.extent is None else np.array(self.extent[1], dtype=float)
        from .geometry import drawable

        for g in self.geoms:
            d = drawable(g)
            if d.kind == "plane":
                continue
            ext = d.half_extent_world
            lo = np.minimum(lo, g.pos - ext)
            hi = np.maximum(hi, g.pos + ext)
        for p in (self.mission.start, self.mission.goal):
            lo = np.minimum(lo, p)
            hi = np.maximum(hi, p)
        return lo, hi


SUPPORTED = {
    mujoco.mjtGeom.mjGEOM_PLANE,
    mujoco.mjtGeom.mjGEOM_SPHERE,
    mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_ELLIPSOID,
    mujoco.mjtGeom.mjGEOM_CYLINDER,
    mujoco.mjtGeom.mjGEOM_BOX,
    mujoco.mjtGeom.mjGEOM_MESH,
}


def parse_point(text: str, what: str) -> np.ndarray:
    try:
        vals = [float(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        raise SceneError(f"{what} must be three numbers x,y,z in metres, got {text!r}") from None
    if len(vals) != 3 or not np.all(np.isfinite(vals)):
        raise SceneError(f"{what} must be three finite numbers x,y,z in metres, got {text!r}")
    return np.array(vals)


def list_scenes(scenes_dir: Path) -> list[str]:
    return sorted(p.name for p in Path(scenes_dir).iterdir() if (p / "scene.xml").is_file())


def load_spec(path: Path) -> mujoco.MjSpec:
    if not path.is_file():
        raise SceneError(f"scene file not found: {path}")
    try:
        return mujoco.MjSpec.from_file(str(path))
    except Exception as e:  # mujoco raises ValueError with the parser's message
        msg = str(e).strip().splitlines()
        raise SceneError(f"malformed MJCF {path}: {' '.join(msg)[:300]}") from None


def static_geoms(model: mujoco.MjModel, data: mujoco.MjData, skip_body_ids: set[int] = frozenset()) -> list[StaticGeom]:
    """The world's geoms as StaticGeom (after mj_forward), skipping the given bodies (the drone)."""
    out = []
    for i in range(model.ngeom):
        if int(model.geom_bodyid[i]) in skip_body_ids:
            continue
        t = int(model.geom_type[i])
        if t not in SUPPORTED:
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or f"#{i}"
            raise SceneError(
                f"geom {name}: type {mujoco.mjtGeom(t).name} is not supported "
                "(use box, sphere, capsule, cylinder, ellipsoid, mesh or plane)"
            )
        verts = None
        if t == mujoco.mjtGeom.mjGEOM_MESH:
            mid = int(model.geom_dataid[i])
            a, n = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
            verts = np.array(model.mesh_vert[a : a + n], dtype=np.float64)
        out.append(
            StaticGeom(
                type=t,
                size=np.array(model.geom_size[i], dtype=np.float64),
                pos=np.array(data.geom_xpos[i]),
                mat=np.array(data.geom_xmat[i]).reshape(3, 3),
                name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or "",
                vertices=verts,
            )
        )
    return out


def load_scene(scene: str, scenes_dir: Path, start: str | None = None, goal: str | None = None) -> Scene:
    """A bundled scene by name, or an MJCF path; start/goal ("x,y,z") override or supply the mission."""
    candidate = Path(scene)
    if candidate.is_dir() and (candidate / "scene.xml").is_file():  # a scene folder (e.g. a generated room)
        candidate = candidate / "scene.xml"
    if candidate.suffix.lower() == ".xml" or candidate.is_file():
        path = candidate.resolve()
        name = path.parent.name if path.name == "scene.xml" else path.stem
        mission_file = path.with_name("mission.yaml")  # a mission beside the file, as in a scene folder
    else:
        folder = Path(scenes_dir) / scene
        if not (folder / "scene.xml").is_file():
            known = ", ".join(list_scenes(scenes_dir)) or "none"
            raise SceneError(f"unknown scene {scene!r}; bundled scenes: {known}; or give a path to an MJCF file")
        path = folder / "scene.xml"
        name = scene
        mission_file = folder / "mission.yaml"

    spec = load_spec(path)
    if any(True for _ in spec.joints):
        raise SceneError(f"{path}: the scene must hold static geoms only, it has joints")
    try:
        model = spec.compile()
    except Exception as e:
        raise SceneError(f"MJCF {path} does not compile: {str(e).strip()[:300]}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geoms = static_geoms(model, data)
    if not any(g.type != mujoco.mjtGeom.mjGEOM_PLANE for g in geoms):
        raise SceneError(f"{path}: the worldbody holds no finite static geoms")

    notes = ""
    m_start = m_goal = None
    if mission_file is not None and mission_file.is_file():
        info = yaml.safe_load(mission_file.read_text()) or {}
        m_start = np.array(info["start"], dtype=float)
        m_goal = np.array(info["goal"], dtype=float)
        notes = str(info.get("notes", ""))
    if start is not None:
        m_start = parse_point(start, "--start")
    if goal is not None:
        m_goal = parse_point(goal, "--goal")
    if m_start is None or m_goal is None:
        raise SceneError(f"{path} has no mission: give --start x,y,z and --goal x,y,z")
    return Scene(name=name, path=path, mission=Mission(start=m_start, goal=m_goal), geoms=geoms, notes=notes)
