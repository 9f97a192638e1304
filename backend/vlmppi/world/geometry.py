"""One way from a scene's geom to what can be drawn or measured, and one rotation helper.

``drawable(g)`` gives a geom's kind by name, its pose, its full extents along its own axes and, for a
mesh, its convex hull (what MuJoCo collides with): the viser 3D view, the Foxglove scene of a record,
the evaluation's figures and the ESDF all read geoms through it instead of switching on MuJoCo's types.
Rotations go through scipy's ``Rotation`` (quaternions as [w, x, y, z] or [x, y, z, w], yaw about z).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

KINDS = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}
INFINITE_PLANE_M = 20.0  # how much of a plane of size 0 (infinite) to draw


def geom_kind(geom_type: int) -> str:
    """The kind of a MuJoCo geom type by name: plane, sphere, capsule, ellipsoid, cylinder, box, mesh."""
    try:
        return KINDS[int(geom_type)]
    except KeyError:
        raise ValueError(f"unsupported geom type {mujoco.mjtGeom(int(geom_type)).name}") from None


# --- rotations ---------------------------------------------------------------------------------------------


def quat_wxyz(R) -> tuple[float, float, float, float]:
    """A rotation matrix as a unit quaternion [w, x, y, z] (viser's order)."""
    x, y, z, w = Rotation.from_matrix(np.asarray(R, dtype=float)).as_quat()
    return float(w), float(x), float(y), float(z)


def quat_xyzw(R) -> tuple[float, float, float, float]:
    """A rotation matrix as a unit quaternion [x, y, z, w] (Foxglove's order)."""
    x, y, z, w = Rotation.from_matrix(np.asarray(R, dtype=float)).as_quat()
    return float(x), float(y), float(z), float(w)


def yaw_matrix(yaw: float) -> np.ndarray:
    """The rotation by yaw about the world z axis."""
    return Rotation.from_euler("z", float(yaw)).as_matrix()


# --- geoms as drawables ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Drawable:
    """A geom as the primitives of a 3D view know it, in the world frame."""

    kind: str
    name: str
    pos: np.ndarray  # (3,) world
    R: np.ndarray  # (3, 3) world <- geom
    size: np.ndarray  # MuJoCo's size: half extents, radii, half lengths
    mesh_vertices: np.ndarray | None = None  # (V, 3) in the geom frame

    @property
    def radius(self) -> float:
        """sphere, cylinder, capsule"""
        return float(self.size[0])

    @property
    def length(self) -> float:
        """Along the geom's z: a cylinder's height, a capsule's height with its two caps."""
        s = self.size
        return float(2 * s[1] + (2 * s[0] if self.kind == "capsule" else 0.0))

    @property
    def extents(self) -> np.ndarray:
        """Full size along the geom's own axes (a box's edges, a sphere's or ellipsoid's diameters, a
        cylinder's or capsule's diameter twice and its length; a plane's width and depth, 20 m when
        infinite, and no thickness)."""
        s = np.asarray(self.size, dtype=float)
        if self.kind == "box":
            return 2 * s[:3]
        if self.kind == "sphere":
            return np.full(3, 2 * s[0])
        if self.kind == "ellipsoid":
            return 2 * s[:3]
        if self.kind in ("cylinder", "capsule"):
            return np.array([2 * s[0], 2 * s[0], self.length])
        if self.kind == "plane":
            return np.array([2 * s[0] if s[0] > 0 else INFINITE_PLANE_M, 2 * s[1] if s[1] > 0 else INFINITE_PLANE_M, 0])
        return self.hull_vertices.max(0) - self.hull_vertices.min(0)  # a mesh: its world box

    @property
    def half_extent_world(self) -> np.ndarray:
        """Half size of the world-axis box that holds the geom (a plane: none, zeros)."""
        if self.kind == "mesh":
            return np.abs(self.hull_vertices - self.pos).max(0)
        if self.kind == "plane":
            return np.zeros(3)
        return np.abs(self.R) @ (0.5 * self.extents)

    @property
    def wxyz(self) -> tuple[float, float, float, float]:
        return quat_wxyz(self.R)

    @property
    def xyzw(self) -> tuple[float, float, float, float]:
        return quat_xyzw(self.R)

    @property
    def is_ceiling(self) -> bool:
        """A thin slab high up: views draw it see-through, so one can look in from above."""
        return self.kind == "box" and self.size[2] < 0.06 and self.pos[2] > 2.0

    @cached_property
    def _hull(self) -> tuple[np.ndarray, np.ndarray]:
        if self.kind == "box":
            s = np.asarray(self.size[:3], dtype=float)
            local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
        elif self.kind == "mesh" and self.mesh_vertices is not None:
            local = np.asarray(self.mesh_vertices, dtype=float)
        else:
            raise ValueError(f"a {self.kind} has no vertex hull here")
        world = local @ self.R.T + self.pos
        return world, ConvexHull(world).simplices

    @property
    def hull_vertices(self) -> np.ndarray:
        """World vertices of a box or a mesh (a mesh as its convex hull's points)."""
        return self._hull[0]

    @property
    def hull_faces(self) -> np.ndarray:
        """Triangles (F, 3) of the convex hull of ``hull_vertices``."""
        return self._hull[1]


def drawable(g) -> Drawable:
    """A scene's StaticGeom as a Drawable."""
    return Drawable(
        kind=geom_kind(g.type),
        name=g.name,
        pos=np.asarray(g.pos, dtype=float),
        R=np.asarray(g.mat, dtype=float).reshape(3, 3),
        size=np.asarray(g.size, dtype=float),
        mesh_vertices=None if g.vertices is None else np.asarray(g.vertices, dtype=float),
    )
