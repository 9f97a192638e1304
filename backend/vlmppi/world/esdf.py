"""Euclidean signed distance field of a scene, built from its geoms, cached on disk, looked up in torch.

Primitives use their closed-form signed distance (exact outside; union by min). Meshes are taken as
their convex hull, as MuJoCo's collision does: exact inside from the hull's planes, outside from a
Euclidean distance transform of the hull's voxels (bounded below by the plane distance).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .geometry import drawable, geom_kind
from .scene import Scene, StaticGeom

if TYPE_CHECKING:  # torch is imported when a torch lookup is first made: the fused planner needs none
    import torch

log = logging.getLogger(__name__)
ESDF_FORMAT = 2  # bump when the construction changes so stale caches are rebuilt


def _sdf_local(g: StaticGeom, q: np.ndarray) -> np.ndarray:
    """Signed distance of points q (M, 3), already in the geom frame, for a primitive geom."""
    s = g.size
    kind = geom_kind(g.type)
    if kind == "sphere":
        return np.linalg.norm(q, axis=1) - s[0]
    if kind == "box":
        d = np.abs(q) - s[:3]
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
        inside = np.minimum(d.max(axis=1), 0.0)
        return outside + inside
    if kind == "capsule":
        zc = np.clip(q[:, 2], -s[1], s[1])
        return np.sqrt(q[:, 0] ** 2 + q[:, 1] ** 2 + (q[:, 2] - zc) ** 2) - s[0]
    if kind == "cylinder":
        dr = np.sqrt(q[:, 0] ** 2 + q[:, 1] ** 2) - s[0]
        dz = np.abs(q[:, 2]) - s[1]
        return np.minimum(np.maximum(dr, dz), 0.0) + np.sqrt(np.maximum(dr, 0) ** 2 + np.maximum(dz, 0) ** 2)
    if kind == "ellipsoid":
        # the usual first-order bound: exact on the surface and at the axes, a close underestimate elsewhere
        k0 = np.linalg.norm(q / s, axis=1)
        k1 = np.linalg.norm(q / (s * s), axis=1)
        return np.where(k1 > 1e-12, k0 * (k0 - 1.0) / np.maximum(k1, 1e-12), -s.min())
    if kind == "plane":
        return q[:, 2]  # the half-space below the plane is solid
    raise ValueError(f"no closed-form distance for a {kind}")


@dataclass
class Esdf:
    """A grid of signed distances at lattice nodes ``origin + voxel * (i, j, k)``."""

    origin: np.ndarray  # (3,)
    voxel: float
    grid: np.ndarray  # (nx, ny, nz) float32, metres
    device: str = "cpu"
    unfenced: Esdf | None = field(default=None, repr=False)  # within_fence: the map of the obstacles alone

    def __post_init__(self):
        self.shape = np.array(self.grid.shape)
        self._t_cells = None

    def _torch_tables(self) -> None:
        import torch

        g = torch.as_tensor(self.grid, dtype=torch.float32)
        # the 8 corner values of every cell in one row, so a lookup is one row gather and three lerps
        nx, ny, nz = (int(v) for v in self.shape)
        g = torch.nn.functional.pad(g[None, None], (0, 1, 0, 1, 0, 1), mode="replicate")[0, 0]
        corners = [g[i : i + nx, j : j + ny, k : k + nz] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
        cells = torch.stack(corners, dim=-1).reshape(-1, 8).contiguous().to(self.device)
        self._origin = torch.as_tensor(self.origin, dtype=torch.float32, device=self.device)
        self._hi = torch.as_tensor(self.shape - 1 - 1e-4, dtype=torch.float32, device=self.device)
        self._strides = torch.tensor([ny * nz, nz, 1], dtype=torch.float32, device=self.device)
        self._t_cells = cells

    @property
    def key(self) -> str:
        """A hash of the grid (what cached fields derived from it are keyed by)."""
        if getattr(self, "_key", None) is None:
            import hashlib

            h = hashlib.sha256(np.ascontiguousarray(self.grid).tobytes())
            h.update(np.asarray([*self.origin, self.voxel], dtype=np.float64).tobytes())
            self._key = h.hexdigest()[:24]
        return self._key

    @property
    def lo(self) -> np.ndarray:
        return self.origin

    @property
    def hi(self) -> np.ndarray:
        return self.origin + self.voxel * (self.shape - 1)

    def contains(self, p: np.ndarray) -> bool:
        return bool(np.all(p >= self.lo) and np.all(p <= self.hi))

    def query(self, points: torch.Tensor) -> torch.Tensor:
        """Trilinear signed distance at points (..., 3); points outside the grid take the border value."""
        return self.query_planar(points.movedim(-1, 0))

    def query_planar(self, p: torch.Tensor) -> torch.Tensor:
        """The same lookup for points given components first, p (3, ...) (the planner's layout)."""
        return self.lookup(*self.locate(p), p.shape[1:])

    def locate(self, p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The grid cell of points p (3, ...): the lower corner's index i0 (3, ...) as floats, the fraction
        f (3, ...) within the cell, and the cell's row (M,) int32; tables on the same grid reuse them."""
        import torch

        if self._t_cells is None:
            self._torch_tables()
        extra = (1,) * (p.dim() - 1)
        idx = (p - self._origin.view(3, *extra)) * (1.0 / self.voxel)
        idx = torch.minimum(idx.clamp_(min=0.0), self._hi.view(3, *extra))
        i0 = idx.floor()
        f = idx - i0
        cell = torch.mm(self._strides[None], i0.reshape(3, -1)).int()[0]  # row of each point's cell, (M,)
        return i0, f, cell

    def lookup(self, i0: torch.Tensor, f: torch.Tensor, cell: torch.Tensor, shape) -> torch.Tensor:
        """The trilinear signed distance from ``locate``'s cells."""
        import torch

        v = self._t_cells.index_select(0, cell).T  # (8, M), corners [x][y][z]
        # the lerps run corner-major into a contiguous (4, M): left to itself torch would keep the
        # gather's (M, 8) layout, whose rows of four cost 2.5x as much (88 us vs 35 us at 6x128x32)
        v = torch.lerp(v[0:4], v[4:8], f[0].reshape(-1), out=f.new_empty(4, v.shape[1]))
        v = torch.lerp(v[0:2], v[2:4], f[1].reshape(-1))
        return torch.lerp(v[0], v[1], f[2].reshape(-1)).view(shape)

    def within_fence(self, lo, hi, radius_m: float) -> Esdf:
        """The map the planner flies on when a geofence bounds the drone's centre (vehicle/safety.py, a box
        whose unbounded sides are infinite): each face of the fence enters as a surface ``radius_m`` beyond
        it, so a trajectory whose centre crosses the fence is a contact, and the nominal margin and the
        feasibility check keep it inside as they keep it off a wall. The modes' routes, searched on this
        grid, stay inside too (a high_fly under a 1.4 m ceiling plans its pass below 1.4 m, not at its cruise
        altitude). ``unfenced`` keeps the obstacles' own map (the mission's start and goal are checked on it:
        a start outside the fence is the safety layer's to hold, not an error)."""
        lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        axes = [self.origin[i] + self.voxel * np.arange(self.grid.shape[i]) for i in range(3)]
        inside = [np.minimum(a - lo[i], hi[i] - a) for i, a in enumerate(axes)]  # +inf on an unbounded side
        to_fence = np.minimum(np.minimum(inside[0][:, None, None], inside[1][None, :, None]), inside[2][None, None, :])
        grid = np.minimum(self.grid, (to_fence + radius_m).astype(np.float32))
        base = self.unfenced or self
        return Esdf(origin=self.origin, voxel=self.voxel, grid=grid, device=self.device, unfenced=base)

    @property
    def obstacles(self) -> Esdf:
        """The map without a fence folded in (within_fence): what the mission's start and goal must be free of."""
        return self.unfenced or self

    def distance_at(self, p) -> float:
        """The same trilinear value for one point, in plain numpy (a torch call costs ~0.1 ms of overhead)."""
        idx = np.minimum(
            np.maximum((np.asarray(p, dtype=np.float64) - self.origin) / self.voxel, 0.0), self.shape - 1 - 1e-4
        )
        i, j, k = idx.astype(int)
        fx, fy, fz = idx - (i, j, k)
        c = self.grid[i : i + 2, j : j + 2, k : k + 2].astype(np.float64)
        c = c[0] * (1 - fx) + c[1] * fx
        c = c[0] * (1 - fy) + c[1] * fy
        return float(c[0] * (1 - fz) + c[1] * fz)

    def ground_below(self, p, tol_m: float = 0.01) -> float:
        """Height of the first surface straight below p (the floor under the drone, or a table top): sphere
        tracing down the distance field; the grid's bottom when nothing is below."""
        q = np.array(p, dtype=np.float64)
        while q[2] > self.lo[2]:
            d = self.distance_at(q)
            if d <= tol_m:
                return float(q[2])
            q[2] -= d  # nothing is closer than d, so nothing lies within d below either
        return float(self.lo[2])

    def query_planar_np(self, p: np.ndarray) -> np.ndarray:
        """The trilinear lookup in numpy for points given components first, p (3, ...): for small
        batches, where a torch call's fixed overhead outweighs the work."""
        shape = p.shape[1:]
        idx = (p.reshape(3, -1).T - self.origin) / self.voxel
        idx = np.minimum(np.maximum(idx, 0.0), self.shape - 1 - 1e-4)
        i0 = idx.astype(np.int64)
        f = idx - i0
        g = self.grid
        i, j, k = i0[:, 0], i0[:, 1], i0[:, 2]
        fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
        c00 = g[i, j, k] * (1 - fx) + g[i + 1, j, k] * fx
        c01 = g[i, j, k + 1] * (1 - fx) + g[i + 1, j, k + 1] * fx
        c10 = g[i, j + 1, k] * (1 - fx) + g[i + 1, j + 1, k] * fx
        c11 = g[i, j + 1, k + 1] * (1 - fx) + g[i + 1, j + 1, k + 1] * fx
        c0 = c00 * (1 - fy) + c10 * fy
        c1 = c01 * (1 - fy) + c11 * fy
        return (c0 * (1 - fz) + c1 * fz).reshape(shape)

    def query_np(self, points: np.ndarray) -> np.ndarray:
        """Trilinear distance at points (..., 3) in numpy (float32, as the torch lookup gives): checks and
        metrics need no torch."""
        p = np.asarray(points, dtype=np.float64)
        return self.query_planar_np(np.moveaxis(p, -1, 0)).astype(np.float32)


def _mesh_sdf(g: StaticGeom, pts: np.ndarray, grid_shape: tuple, voxel: float) -> np.ndarray:
    from scipy import ndimage  # building only: a cached ESDF loads without scipy
    from scipy.spatial import ConvexHull

    hull = ConvexHull(drawable(g).hull_vertices)
    normals, offsets = hull.equations[:, :3], hull.equations[:, 3]
    plane = (pts @ normals.T + offsets).max(axis=1)  # exact inside, a lower bound outside
    occ = (plane <= 0).reshape(grid_shape)
    if not occ.any():
        return plane
    edt = ndimage.distance_transform_edt(~occ).reshape(-1) * voxel - 0.5 * voxel
    return np.where(plane > 0, np.maximum(plane, edt), plane)


def build_esdf(scene: Scene, voxel: float, padding: float, device: str = "cpu") -> Esdf:
    lo, hi = scene.bounds()
    lo = lo - padding
    hi = hi + padding
    n = np.ceil((hi - lo) / voxel).astype(int) + 1
    axes = [lo[i] + voxel * np.arange(n[i]) for i in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    sdf = np.full(len(pts), np.inf)
    for g in scene.geoms:
        if geom_kind(g.type) == "mesh":
            d = _mesh_sdf(g, pts, tuple(n), voxel)
        else:
            d = _sdf_local(g, (pts - g.pos) @ g.mat)
        np.minimum(sdf, d, out=sdf)
    return Esdf(origin=lo, voxel=voxel, grid=sdf.reshape(tuple(n)).astype(np.float32), device=device)


def load_or_build_esdf(scene: Scene, voxel: float, padding: float, cache_dir: Path | None, device: str = "cpu") -> Esdf:
    """The scene's ESDF from the disk cache (keyed by its geometry), or built and cached."""
    key = f"{scene.content_hash}-v{voxel:.4f}-p{padding:.3f}-f{ESDF_FORMAT}.npz"
    path = Path(cache_dir) / key if cache_dir else None
    if path is not None and path.is_file():
        try:
            z = np.load(path)
            return Esdf(origin=z["origin"], voxel=float(z["voxel"]), grid=z["grid"], device=device)
        except Exception as e:  # a torn or foreign file: rebuild
            log.warning("ESDF cache %s unreadable (%s); rebuilding", path, e)
    esdf = build_esdf(scene, voxel, padding, device)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp.npz")
            np.savez_compressed(tmp, origin=esdf.origin, voxel=esdf.voxel, grid=esdf.grid)
            tmp.replace(path)
        except OSError as e:
            log.warning("cannot write ESDF cache %s: %s", path, e)
    return esdf
