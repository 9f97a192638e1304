"""A map from a scan: a point cloud (PLY, PCD: what LiDAR odometry such as FAST-LIO2 saves) or a mesh (OBJ, STL,
PLY) -> occupied voxels -> Euclidean distance transform (scipy) -> the same Esdf the planner uses for an MJCF.

A scan sees surfaces, not solids: the field is the distance to the nearest occupied lattice node, zero on the
surface layer and negative only inside thick occupied regions (the inside of a box is unknown, as it is to any
LiDAR). Free space — where the planner flies — matches the closed-form field within a voxel (a test checks).
The map's bounds (of its points) are the geofence. Built maps are cached like scene ESDFs, keyed by the file's
bytes and the grid settings.

The map must be in our world frame (x forward = the autopilot's local x, y left, z up, metres): the frame the
vehicle's odometry arrives in after the NED flip (vehicle/frames.py).
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from scipy import ndimage
from scipy.spatial import ConvexHull

from .esdf import Esdf
from .scene import Scene, SceneError

log = logging.getLogger(__name__)
SCAN_FORMAT = 2  # bump when the construction changes so stale caches are rebuilt
CLOUD_SUFFIXES = (".ply", ".pcd")
MESH_SUFFIXES = (".obj", ".stl", ".ply")
MAX_POINTS = 40_000_000


class MapError(SceneError):
    """A map file that cannot be used: missing, unreadable, empty, or of a format we do not read."""


@dataclass
class ScanMap:
    path: Path
    esdf: Esdf
    lo: np.ndarray  # the points' bounds: the geofence
    hi: np.ndarray
    n_points: int


# --- reading -----------------------------------------------------------------------------------------


def load_scan_points(path: Path, sample_m: float = 0.03) -> np.ndarray:
    """The points (M, 3) of a cloud, or of a mesh's surfaces sampled every ~sample_m."""
    path = Path(path)
    if not path.is_file():
        raise MapError(f"map file not found: {path}")
    suffix = path.suffix.lower()
    if suffix not in CLOUD_SUFFIXES + MESH_SUFFIXES:
        raise MapError(
            f"{path}: unknown map format {suffix!r}; give a point cloud (.ply, .pcd) or a mesh (.obj, .stl, .ply)"
        )
    try:
        if suffix == ".pcd":
            from pypcd4 import PointCloud

            pts = PointCloud.from_path(path).numpy(("x", "y", "z"))
        else:
            pts = _trimesh_points(path, sample_m)
    except MapError:
        raise
    except Exception as e:  # a parser's complaint about a torn or foreign file
        raise MapError(f"{path}: cannot read the map ({type(e).__name__}: {str(e)[:200]})") from None
    pts = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 100:
        raise MapError(f"{path}: only {len(pts)} finite points: too few to build a map from")
    return pts


def _trimesh_points(path: Path, sample_m: float) -> np.ndarray:
    import trimesh

    geom = trimesh.load(str(path), process=False)
    if isinstance(geom, trimesh.Scene):
        parts = list(geom.dump()) if hasattr(geom, "dump") else list(geom.geometry.values())
        meshes = [g for g in parts if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        clouds = [np.asarray(g.vertices) for g in parts if not isinstance(g, trimesh.Trimesh)]
        if meshes:
            geom = trimesh.util.concatenate(meshes)
        elif clouds:
            return np.concatenate(clouds)
        else:
            raise MapError(f"{path}: the file holds no points or faces")
    if isinstance(geom, trimesh.Trimesh) and len(geom.faces):
        area = float(geom.area)
        count = int(np.ceil(area / sample_m**2))
        if count > MAX_POINTS:
            raise MapError(
                f"{path}: {area:.0f} m^2 of surface at {sample_m} m spacing is {count} points; "
                "raise world.scan_sample_m or check the mesh's units (metres)"
            )
        pts, _ = trimesh.sample.sample_surface(geom, max(count, 100), seed=0)
        return np.concatenate([np.asarray(pts), np.asarray(geom.vertices)])
    return np.asarray(geom.vertices)


# --- points -> ESDF ---------------------------------------------------------------------------------------


def esdf_from_points(points: np.ndarray, voxel: float, padding: float, device: str = "cpu") -> Esdf:
    """Occupied lattice nodes are those nearest a point. Outside, the distance is to the mean of the points
    of the nearest occupied node (scipy's exact EDT finds that node): the mean lies on the surface, so the
    field is true to a few centimetres, not to a voxel's quantisation. Inside: minus the depth below the
    surface layer."""
    lo = np.floor((points.min(axis=0) - padding) / voxel) * voxel  # a lattice shared by every map
    hi = points.max(axis=0) + padding
    n = np.ceil((hi - lo) / voxel).astype(int) + 1
    idx = np.clip(np.rint((points - lo) / voxel).astype(np.int64), 0, n - 1)
    flat = np.ravel_multi_index(idx.T, tuple(n))
    size = int(np.prod(n))
    count = np.bincount(flat, minlength=size)
    occ = (count > 0).reshape(tuple(n))
    mean = np.stack([np.bincount(flat, weights=points[:, k], minlength=size) for k in range(3)], axis=1)
    mean[count > 0] /= count[count > 0, None]
    _, nearest = ndimage.distance_transform_edt(~occ, return_indices=True)
    nearest_flat = np.ravel_multi_index(tuple(nearest.reshape(3, -1)), tuple(n))
    axes = [lo[i] + voxel * np.arange(n[i]) for i in range(3)]
    nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    outside = np.linalg.norm(nodes - mean[nearest_flat], axis=1).reshape(tuple(n))
    inside = ndimage.distance_transform_edt(occ) * voxel
    grid = np.where(occ, -(inside - voxel), outside).astype(np.float32)
    return Esdf(origin=lo, voxel=voxel, grid=grid, device=device)


def _file_hash(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:24]


def load_or_build_map(
    path: Path, voxel: float, padding: float, cache_dir: Path | None, sample_m: float = 0.03, device: str = "cpu"
) -> ScanMap:
    """The map's ESDF and bounds from the disk cache, or built from the file and cached."""
    path = Path(path)
    if not path.is_file():
        raise MapError(f"map file not found: {path}")
    key = f"scan-{_file_hash(path)}-v{voxel:.4f}-p{padding:.3f}-s{sample_m:.3f}-f{SCAN_FORMAT}.npz"
    cache = Path(cache_dir) / key if cache_dir else None
    if cache is not None and cache.is_file():
        try:
            z = np.load(cache)
            esdf = Esdf(origin=z["origin"], voxel=float(z["voxel"]), grid=z["grid"], device=device)
            return ScanMap(path=path, esdf=esdf, lo=z["lo"], hi=z["hi"], n_points=int(z["n_points"]))
        except Exception as e:  # a torn or foreign file: rebuild
            log.warning("map cache %s unreadable (%s); rebuilding", cache, e)
    pts = load_scan_points(path, sample_m)
    esdf = esdf_from_points(pts, voxel, padding, device)
    out = ScanMap(path=path, esdf=esdf, lo=pts.min(axis=0), hi=pts.max(axis=0), n_points=len(pts))
    if cache is not None:
        try:
            cache.parent.mkdir(parents=True, exist_ok=True)
            tmp = cache.with_suffix(".tmp.npz")
            np.savez_compressed(
                tmp, origin=esdf.origin, voxel=esdf.voxel, grid=esdf.grid, lo=out.lo, hi=out.hi, n_points=len(pts)
            )
            tmp.replace(cache)
        except OSError as e:
            log.warning("cannot write map cache %s: %s", cache, e)
    return out


# --- a bundled scene as a scan (vlmppi scenes export-cloud) ---------------------------------------------


def sample_scene_surfaces(scene: Scene, spacing_m: float = 0.03, noise_m: float = 0.01, seed: int = 0) -> np.ndarray:
    """Points on every geom's surface, ~one per spacing_m^2, with Gaussian noise of noise_m: what a scan of the
    scene would hold. Planes (the floor) are sampled on their finite size, or over the scene's bounds."""
    rng = np.random.default_rng(seed)
    lo, hi = scene.bounds()
    out = []
    for g in scene.geoms:
        local = _sample_geom(g, spacing_m, rng, lo, hi)
        if len(local):
            out.append(local @ np.asarray(g.mat).T + g.pos)
    pts = np.concatenate(out)
    if noise_m > 0:
        pts = pts + rng.normal(0.0, noise_m, pts.shape)
    return pts


def _count(area: float, spacing: float) -> int:
    return max(1, int(np.ceil(area / spacing**2)))


def _sample_geom(g, spacing: float, rng, lo, hi) -> np.ndarray:
    s = np.asarray(g.size, dtype=float)
    t = g.type
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        faces = []
        for axis in range(3):
            a, b = [i for i in range(3) if i != axis]
            n = _count(4 * s[a] * s[b], spacing)
            for sign in (-1.0, 1.0):
                p = np.empty((n, 3))
                p[:, a] = rng.uniform(-s[a], s[a], n)
                p[:, b] = rng.uniform(-s[b], s[b], n)
                p[:, axis] = sign * s[axis]
                faces.append(p)
        return np.concatenate(faces)
    if t in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
        radii = np.full(3, s[0]) if t == mujoco.mjtGeom.mjGEOM_SPHERE else s[:3]
        a, b, c = radii
        area = 4 * np.pi * ((a**1.6 * b**1.6 + a**1.6 * c**1.6 + b**1.6 * c**1.6) / 3) ** (1 / 1.6)  # Thomsen
        d = rng.normal(size=(_count(area, spacing), 3))
        return d / np.linalg.norm(d, axis=1, keepdims=True) * radii
    if t in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
        r, h = s[0], s[1]
        n = _count(2 * np.pi * r * 2 * h, spacing)
        phi = rng.uniform(0, 2 * np.pi, n)
        side = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(-h, h, n)])
        parts = [side]
        if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
            for sign in (-1.0, 1.0):
                m = _count(np.pi * r * r, spacing)
                rr, ph = r * np.sqrt(rng.uniform(0, 1, m)), rng.uniform(0, 2 * np.pi, m)
                parts.append(np.column_stack([rr * np.cos(ph), rr * np.sin(ph), np.full(m, sign * h)]))
        else:
            for sign in (-1.0, 1.0):
                d = rng.normal(size=(_count(2 * np.pi * r * r, spacing), 3))
                d = d / np.linalg.norm(d, axis=1, keepdims=True) * r
                d[:, 2] = sign * np.abs(d[:, 2]) + sign * h
                parts.append(d)
        return np.concatenate(parts)
    if t == mujoco.mjtGeom.mjGEOM_PLANE:
        # a plane of size 0 is infinite: cover the scene's horizontal bounds (plus a margin) in the geom frame
        hx = s[0] if s[0] > 0 else 0.5 * (hi[0] - lo[0]) + 1.0
        hy = s[1] if s[1] > 0 else 0.5 * (hi[1] - lo[1]) + 1.0
        n = _count(4 * hx * hy, spacing)
        return np.column_stack([rng.uniform(-hx, hx, n), rng.uniform(-hy, hy, n), np.zeros(n)])
    if t == mujoco.mjtGeom.mjGEOM_MESH and g.vertices is not None:
        v = np.asarray(g.vertices, dtype=float)
        tri = v[ConvexHull(v).simplices]  # the hull, as MuJoCo collides with it
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        n = _count(float(area.sum()), spacing)
        which = rng.choice(len(tri), size=n, p=area / area.sum())
        u, w = rng.uniform(size=(2, n))
        flip = u + w > 1
        u[flip], w[flip] = 1 - u[flip], 1 - w[flip]
        a, b, c = tri[which, 0], tri[which, 1], tri[which, 2]
        return a + u[:, None] * (b - a) + w[:, None] * (c - a)
    return np.zeros((0, 3))


def write_cloud(path: Path, points: np.ndarray) -> None:
    """A point cloud as binary PLY (or PCD for a .pcd name): what `vlmppi scenes export-cloud` writes."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pts = np.ascontiguousarray(points, dtype="<f4")
    if path.suffix.lower() == ".pcd":
        from pypcd4 import PointCloud

        PointCloud.from_xyz_points(pts).save(path)
        return
    if path.suffix.lower() != ".ply":
        raise MapError(f"{path}: write a point cloud as .ply or .pcd")
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment vlmppi scan\n"
        f"element vertex {len(pts)}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(pts.tobytes())
