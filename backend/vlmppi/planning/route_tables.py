"""The modes' routes as lookup tables on the ESDF's grid, for the planner's batch (planning/routes.py).

Per mode: its cost-to-go V (trilinear, 3D) and its route frame (bilinear over x, y: e_lat, the route's
altitude, horizontal tangent, slope). Both are stored corner-major like the ESDF (one row gather per
point, then lerps), one block of rows per mode, and indexed with the ESDF's own cell of each point, so a
lookup of all K x N x H states adds two gathers to the step. ``RouteFields`` is the numpy part (a few
points: the optimal trajectories, the drone's own state), which the fused planner uses with no torch.
"""

from __future__ import annotations

import numpy as np

from ..lazy import torch
from ..world.esdf import Esdf
from .routes import FRAME_CHANNELS, ModeRoute

C = len(FRAME_CHANNELS)


def _corner_rows_3d(g: torch.Tensor) -> torch.Tensor:
    nx, ny, nz = g.shape
    g = torch.nn.functional.pad(g[None, None], (0, 1, 0, 1, 0, 1), mode="replicate")[0, 0]
    corners = [g[i : i + nx, j : j + ny, k : k + nz] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    return torch.stack(corners, dim=-1).reshape(-1, 8)


def _frame_rows(f: torch.Tensor) -> torch.Tensor:
    """f (nx, ny, C) -> rows (nx * ny, 4 + C - 1): e_lat at the cell's four corners [x][y] (bilinear: the
    guides need it smooth), then the other channels' means over the cell (they vary slowly; one value a
    cell saves their lerps)."""
    nx, ny, _ = f.shape
    g = torch.nn.functional.pad(f.permute(2, 0, 1)[None], (0, 1, 0, 1), mode="replicate")[0].permute(1, 2, 0)
    corners = [g[i : i + nx, j : j + ny] for i in (0, 1) for j in (0, 1)]
    e = torch.stack([c[..., 0] for c in corners], dim=-1)
    rest = sum(c[..., 1:] for c in corners) * 0.25
    return torch.cat([e, rest], dim=-1).reshape(-1, 4 + C - 1)


_SHARED: list = []  # the last two tables built: the planner and the query planner of a flight share one


def route_tables_for(routes: list[ModeRoute], esdf: Esdf, device: str = "cpu") -> RouteTables:
    """RouteTables for these routes, shared with any ensemble that already built them (60 MB a copy)."""
    for rt in _SHARED:
        same = rt.esdf is esdf and rt.device == device and len(rt.routes) == len(routes)
        if same and all(a is b for a, b in zip(rt.routes, routes)):
            return rt
    rt = RouteTables(routes, esdf, device)
    _SHARED.insert(0, rt)
    del _SHARED[2:]
    return rt


class RouteFields:
    """The routes of K modes (rows in the ensemble's order) and their fields, looked up in numpy."""

    def __init__(self, routes: list[ModeRoute], esdf: Esdf):
        self.routes = routes
        self.esdf = esdf
        self.K = len(routes)

    # numpy, for a few points (the optimal trajectories, the drone's own state): all modes at once
    def values_np(self, p: np.ndarray) -> np.ndarray:
        """V of every mode row k at its own points p (K, M, 3) -> (K, M), trilinear."""
        if not hasattr(self, "_V_np"):
            self._V_np = np.stack([r.V for r in self.routes]).astype(np.float64)
        G = self._V_np
        shape = np.array(G.shape[1:])
        idx = np.clip((p - self.esdf.origin) / self.esdf.voxel, 0.0, shape - 1 - 1e-6)
        i0 = idx.astype(np.int64)
        t = idx - i0
        k = np.arange(len(G))[:, None]
        i, j, m = i0[..., 0], i0[..., 1], i0[..., 2]
        fx, fy, fz = t[..., 0], t[..., 1], t[..., 2]
        out = 0.0
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    w = (fx if dx else 1 - fx) * (fy if dy else 1 - fy) * (fz if dz else 1 - fz)
                    out = out + w * G[k, i + dx, j + dy, m + dz]
        return out

    def value_np(self, row: int, p: np.ndarray) -> np.ndarray:
        """V of mode row ``row`` at points p (M, 3)."""
        from .routes import _trilinear

        return _trilinear(self.routes[row].V, self.esdf.origin, self.esdf.voxel, np.atleast_2d(p))

    def frames_np(self, p: np.ndarray) -> np.ndarray:
        """The route frame (K, C) of every mode at one point p (3,), bilinear."""
        if not hasattr(self, "_F_np"):
            self._F_np = np.stack([r.frame for r in self.routes]).astype(np.float64)
        fr = self._F_np
        shape = np.array(fr.shape[1:3])
        idx = np.clip((np.asarray(p[:2]) - self.esdf.origin[:2]) / self.esdf.voxel, 0.0, shape - 1 - 1e-6)
        (i, j), (tx, ty) = idx.astype(np.int64), idx - idx.astype(np.int64)
        a = fr[:, i, j] * (1 - ty) + fr[:, i, j + 1] * ty
        b = fr[:, i + 1, j] * (1 - ty) + fr[:, i + 1, j + 1] * ty
        return a * (1 - tx) + b * tx


class RouteTables(RouteFields):
    """The cost-to-go and route frame of K modes (rows in the ensemble's order), as torch tables."""

    def __init__(self, routes: list[ModeRoute], esdf: Esdf, device: str = "cpu"):
        super().__init__(routes, esdf)
        nx, ny, nz = esdf.grid.shape
        self.n3, self.n2, self.ny = nx * ny * nz, nx * ny, ny
        f32 = torch.float32
        self._V = torch.cat([_corner_rows_3d(torch.as_tensor(r.V, dtype=f32)) for r in routes]).contiguous().to(device)
        self._F = torch.cat([_frame_rows(torch.as_tensor(r.frame, dtype=f32)) for r in routes])
        self._F = self._F.contiguous().to(device)
        self._s2 = torch.tensor([[float(ny), 1.0, 0.0]], dtype=f32, device=device)
        self._offsets: dict[tuple, tuple[torch.Tensor, torch.Tensor]] = {}
        self.device = device

    def _offs(self, shape: tuple) -> tuple[torch.Tensor, torch.Tensor]:
        """Row offsets of each point's mode block, for points shaped (K, ...)."""
        if shape not in self._offsets:
            per = int(np.prod(shape[1:])) if len(shape) > 1 else 1
            k = torch.arange(self.K, dtype=torch.int32, device=self.device).repeat_interleave(per)
            self._offsets[shape] = (k * self.n3, k * self.n2)
        return self._offsets[shape]

    def lookup(self, i0: torch.Tensor, f: torch.Tensor, cell: torch.Tensor, shape) -> tuple[torch.Tensor, torch.Tensor]:
        """V (K, ...) and the frame (C, K, ...) at points located by ``Esdf.locate`` (row k = mode k)."""
        shape = tuple(shape)
        o3, o2 = self._offs(shape)
        fx, fy, fz = (f[i].reshape(-1) for i in range(3))
        v = self._V.index_select(0, cell + o3).T  # (8, M) corners [x][y][z]
        v = torch.lerp(v[0:4], v[4:8], fx, out=f.new_empty(4, v.shape[1]))  # into contiguous rows (as Esdf)
        v = torch.lerp(v[0:2], v[2:4], fy)
        V = torch.lerp(v[0], v[1], fz).view(shape)
        cell2 = torch.mm(self._s2, i0.reshape(3, -1)).int()[0] + o2
        w = self._F.index_select(0, cell2).T  # (8, M): e_lat at [x0y0, x0y1, x1y0, x1y1], then the cell means
        F = f.new_empty(C, w.shape[1])
        F[1:] = w[4:]
        e = torch.lerp(w[0:2], w[2:4], fx, out=f.new_empty(2, w.shape[1]))
        torch.lerp(e[0], e[1], fy, out=F[0])
        F = F.view(C, *shape)
        return V, F
