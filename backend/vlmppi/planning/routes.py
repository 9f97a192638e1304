"""Each mode's global route: a fast-marching search on the ESDF with the mode's preference as cost.

The paper's guides (eq. 6-10) measure the lateral error, the forward speed and the geodesic direction
against the straight start-goal line. In a real room that line is often blocked: a mode pulled back to
it hovers in front of the obstacle (a stall), and a mode facing an obstacle centred on it passes left
with one seed and right with another. So each mode first gets a route through the whole room:

1. **Preference as traversal cost.** A cost per metre ``c_k(x) >= 1`` on the ESDF grid, 1 where the mode
   likes to be (``preference_density``): shortest: length; safe_center: clearance; the hugs: their side
   of the axis at delta_ref; high_fly: the cruise altitude; aggressive: length with its loose margin.
   Cells closer than the mode's margin to an obstacle are not traversable.
2. **Route, decided once.** The eikonal solution ``|grad T| = c_k`` from the goal (scikit-fmm) is a
   navigation function: no local minimum but the goal. Descending it from the start gives the route.
   It does not depend on the planner's seed, so the homotopy class is the same on every flight.
   *Tie rule*: all modes but the hugs pay ``tie_weight`` per metre (about 3 %) for being left of the
   axis, so of two routes within about that cost the one on the right is taken, every time; the hugs
   have their side.
3. **Cost-to-go.** A second solve adds ``w_tube (dist_to_route - tube_m)_+^2`` and leaves out the hugs'
   side terms (the route carries the side): from anywhere the field leads back to the route and along
   it, so J_nav's distance to the goal (the field) and the guides' route-relative errors agree. Its value
   is metres of route (cost 1 per metre on the route).
4. **Route frame.** For every horizontal grid node: the signed offset from the route (+ = left, the
   paper's e_lat), the route's altitude, its horizontal tangent (n_long) and slope, at the nearest route
   point. The planner reads these and the cost-to-go as trilinear tables on the ESDF's grid.

A mode whose preference the room does not allow (its side walled off, no room to climb, a passage
narrower than its margin) still gets the nearest route that keeps its character as far as the room
allows, flagged ``fallback`` with the reason. No route at any margin: ``exists`` is False and the mode
falls back to the straight line (it will stall; the progress watch says so).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..modes import BY_KEY
from ..world.esdf import Esdf
from ..world.scene import Mission

log = logging.getLogger(__name__)
ROUTES_FORMAT = 4  # bump when the construction changes so stale caches are rebuilt
FRAME_CHANNELS = ("e_lat", "z_route", "hx", "hy", "slope")
_SLOPE = 2.0  # the filled field rises this steeply into blocked cells (for the planner's lerps)


@dataclass
class ModeRoute:
    key: str
    exists: bool
    points: np.ndarray  # (n, 3) from start to goal, every ~0.1 m
    cost: float  # cost-to-go of the start, metres-equivalent
    length_m: float
    margin_m: float  # the gap beyond the drone's radius the route keeps
    fallback: bool
    reason: str  # why it is a fallback ("" otherwise)
    V: np.ndarray = field(repr=False)  # (nx, ny, nz) float32 cost-to-go, filled into blocked cells
    frame: np.ndarray = field(repr=False)  # (nx, ny, 5) float32, FRAME_CHANNELS

    def info(self) -> dict:
        return {
            "key": self.key,
            "exists": self.exists,
            "fallback": self.fallback,
            "reason": self.reason,
            "length_m": round(self.length_m, 3),
            "cost": round(self.cost, 3),
            "margin_m": round(self.margin_m, 3),
        }


# --- the grid -----------------------------------------------------------------------------------------


def _axes(esdf: Esdf) -> list[np.ndarray]:
    return [esdf.origin[i] + esdf.voxel * np.arange(esdf.grid.shape[i]) for i in range(3)]


def _mission_frame(esdf: Esdf, mission: Mission):
    """Signed lateral offset e (nx, ny) from the straight axis (+ left) and the line's altitude (nx, ny)."""
    x, y, _ = _axes(esdf)
    X, Y = np.meshgrid(x, y, indexing="ij")
    s0, g0 = mission.start, mission.goal
    nl, nt = mission.n_long, mission.n_lat
    e = (X - s0[0]) * nt[0] + (Y - s0[1]) * nt[1]
    length = float(np.hypot(*(g0 - s0)[:2]))
    prog = np.clip(((X - s0[0]) * nl[0] + (Y - s0[1]) * nl[1]) / length, 0.0, 1.0)
    z_line = s0[2] + (g0[2] - s0[2]) * prog
    return e, z_line, X, Y


def side_of(key: str) -> float:
    return 1.0 if key == "left_hug" else -1.0 if key == "right_hug" else 0.0


def surface_density(key: str, esdf: Esdf, rc, radius: float) -> np.ndarray:
    """1 per metre plus the keep-off-surfaces term every mode pays (aggressive at half the distance)."""
    gap = esdf.grid.astype(np.float64) - radius
    near = rc.near_m * (0.5 if key == "aggressive" else 1.0)
    return 1.0 + rc.w_near * np.clip((near - gap) / near, 0.0, 1.0) ** 2


def preference_density(
    key: str, params, esdf: Esdf, mission: Mission, rc, radius: float, side: bool = True
) -> np.ndarray:
    """c_k(x) >= 1 per metre on the grid: 1 where mode ``key`` likes to fly (module docstring). ``side``
    False leaves out the hugs' side terms (the cost-to-go's field: step 3)."""
    gap = esdf.grid.astype(np.float64) - radius
    e, z_line, X, Y = _mission_frame(esdf, mission)
    z = _axes(esdf)[2]
    c = surface_density(key, esdf, rc, radius)
    Z = z[None, None, :]
    mode = BY_KEY.get(key)
    z_pref = None if mode is None else mode.route_altitude(params, esdf.ground_below(mission.start))
    if key != "high_fly":
        c += rc.w_alt * (Z - (z_line[..., None] if z_pref is None else z_pref)) ** 2
    s = side_of(key)
    if s and side:
        c += (rc.w_offset * np.minimum((e - s * params.delta_ref_m) ** 2, 1.0) + rc.w_side * np.maximum(-s * e, 0.0))[
            ..., None
        ]
    elif not s:
        c += rc.tie_weight * np.clip(e, 0.0, 1.0)[..., None]
    if key == "safe_center":
        c += rc.w_clear * (1.0 - np.clip(gap, 0.0, params.d_max_m) / params.d_max_m)
    if key == "high_fly":
        # the cruise altitude, back to the goal's within descend_radius of it (as eq. 9's z_ref)
        dist_h = np.hypot(X - mission.goal[0], Y - mission.goal[1])
        blend = np.clip(dist_h / max(params.descend_radius_m, 1e-6), 0.0, 1.0)
        z_ref = mission.goal[2] + (params.z_ref_m - mission.goal[2]) * blend
        c += rc.w_high * np.maximum(z_ref[..., None] - Z, 0.0) ** 2
    return c


# --- fast marching ------------------------------------------------------------------------------------


def _cost_to_go(esdf: Esdf, goal: np.ndarray, free: np.ndarray, density: np.ndarray) -> np.ndarray | None:
    """T (nx, ny, nz) with |grad T| = density from the goal over ``free`` cells; NaN where unreachable."""
    import skfmm

    x, y, z = _axes(esdf)
    dist = np.sqrt(
        (x[:, None, None] - goal[0]) ** 2 + (y[None, :, None] - goal[1]) ** 2 + (z[None, None, :] - goal[2]) ** 2
    )
    r0 = 1.5 * esdf.voxel
    free = free | (dist <= r0)  # the goal's own cells (the goal itself has room for the drone)
    phi = np.ma.MaskedArray(dist - r0, mask=~free)
    try:
        T = skfmm.travel_time(phi, 1.0 / density, dx=esdf.voxel, order=1)
    except ValueError:  # the zero contour lies in no free cell
        return None
    T = np.ma.filled(np.ma.MaskedArray(T).astype(np.float64), np.nan)
    T = np.where(np.isfinite(T), np.maximum(T, 0.0), np.nan)
    return T


def _fill(T: np.ndarray, voxel: float) -> np.ndarray:
    """Blocked or unreachable cells take the nearest valid value plus _SLOPE per metre: continuous, and
    rising into obstacles, so the planner's trilinear lookups and the route descent stay out of them."""
    bad = ~np.isfinite(T)
    if not bad.any():
        return T
    from scipy import ndimage  # building only: routes from the cache load without scipy

    dist, ind = ndimage.distance_transform_edt(bad, return_indices=True)
    return np.where(bad, T[tuple(ind)] + _SLOPE * voxel * dist, T)


def _trilinear(grid: np.ndarray, origin: np.ndarray, voxel: float, p: np.ndarray) -> np.ndarray:
    """grid (nx, ny, nz, ...) at points p (M, 3), clamped to the grid."""
    shape = np.array(grid.shape[:3])
    idx = np.clip((p - origin) / voxel, 0.0, shape - 1 - 1e-6)
    i0 = idx.astype(np.int64)
    f = idx - i0
    out = 0.0
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                w = (
                    (f[:, 0] if dx else 1 - f[:, 0])
                    * (f[:, 1] if dy else 1 - f[:, 1])
                    * (f[:, 2] if dz else 1 - f[:, 2])
                )
                v = grid[i0[:, 0] + dx, i0[:, 1] + dy, i0[:, 2] + dz]
                out = out + (w.reshape(-1, *([1] * (v.ndim - 1))) * v)
    return out


def descend(V: np.ndarray, esdf: Esdf, start: np.ndarray, goal: np.ndarray, stop_m: float) -> np.ndarray:
    """The path of steepest descent of the filled field V from ``start`` until within stop_m of the goal:
    normalised gradient steps of half a voxel (the field has no other minimum)."""
    G = np.stack(np.gradient(V, esdf.voxel), axis=-1)
    h = 0.5 * esdf.voxel
    p = np.asarray(start, dtype=np.float64).copy()
    pts = [p.copy()]
    v0 = float(_trilinear(V, esdf.origin, esdf.voxel, p[None])[0])
    for _ in range(int(8 * (v0 + 5.0) / h)):
        if np.linalg.norm(p - goal) <= stop_m:
            break
        g = _trilinear(G, esdf.origin, esdf.voxel, p[None])[0]
        n = np.linalg.norm(g)
        if n < 1e-9:
            break
        p = p - h * g / n
        pts.append(p.copy())
    pts.append(np.asarray(goal, dtype=np.float64))
    return np.array(pts)


def resample(points: np.ndarray, step: float) -> np.ndarray:
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return points[:1].copy()
    q = np.linspace(0.0, s[-1], max(2, int(np.ceil(s[-1] / step)) + 1))
    return np.stack([np.interp(q, s, points[:, i]) for i in range(3)], axis=1)


def _smooth(points: np.ndarray, esdf: Esdf, min_d: float, window: int = 5) -> np.ndarray:
    """A moving average over ``window`` points (ends fixed), kept only where it keeps min_d of room."""
    if len(points) <= window:
        return points
    k = np.ones(window) / window
    pad = window // 2
    sm = np.stack([np.convolve(np.pad(points[:, i], pad, mode="edge"), k, mode="valid") for i in range(3)], axis=1)
    sm[0], sm[-1] = points[0], points[-1]
    ok = esdf.query_planar_np(sm.T) >= min_d
    return np.where(ok[:, None], sm, points)


def route_frame(points: np.ndarray, esdf: Esdf) -> np.ndarray:
    """(nx, ny, 5): e_lat (+ left), the route's altitude, horizontal tangent (hx, hy) and slope at the
    route point nearest each horizontal grid node."""
    q = resample(points, 0.02) if len(points) > 1 else np.repeat(points[:1], 2, axis=0)
    n = len(q)
    w = max(1, int(round(0.3 / 0.02)))  # tangent over +-0.3 m of route
    a, b = np.clip(np.arange(n) - w, 0, n - 1), np.clip(np.arange(n) + w, 0, n - 1)
    d = q[b] - q[a]
    dh = np.hypot(d[:, 0], d[:, 1])
    good = dh > 1e-3
    if not good.any():  # a purely vertical route: any horizontal frame will do
        d[:, 0], d[:, 1], dh[:], good[:] = 1.0, 0.0, 1.0, True
    idx = np.arange(n)
    nearest_good = np.interp(idx, idx[good], idx[good]).round().astype(int)
    d, dh = d[nearest_good], dh[nearest_good]
    hx, hy = d[:, 0] / dh, d[:, 1] / dh
    slope = np.clip(d[:, 2] / dh, -3.0, 3.0)
    x, y, _ = _axes(esdf)
    X, Y = np.meshgrid(x, y, indexing="ij")
    from scipy.spatial import cKDTree

    _, i = cKDTree(q[:, :2]).query(np.stack([X.ravel(), Y.ravel()], axis=1))
    i = i.reshape(X.shape)
    e = hx[i] * (Y - q[i, 1]) - hy[i] * (X - q[i, 0])
    return np.stack([e, q[i, 2], hx[i], hy[i], slope[i]], axis=-1).astype(np.float32)


def _straight_frame(esdf: Esdf, mission: Mission) -> np.ndarray:
    return route_frame(np.stack([mission.start, mission.goal]), esdf)


# --- one mode's route -----------------------------------------------------------------------------------


def _character(key: str, params, points: np.ndarray, mission: Mission, rc, fenced: bool = False) -> str:
    """Why the route does not keep the mode's character, or ''. ``fenced``: the map folds in a geofence."""
    s = side_of(key)
    if s and len(points) > 1:
        e = (points - mission.start) @ mission.n_lat
        seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
        wrong = (-s * e[1:]) > rc.fallback_side_m
        length = float(seg[wrong].sum())
        if length > rc.fallback_length_m:
            prog = (points[1:] - mission.start) @ mission.n_long
            side, other = ("left", "right") if s > 0 else ("right", "left")
            a, b = float(prog[wrong].min()), float(prog[wrong].max())
            return (
                f"the {side} side is blocked: the route passes {other} of the axis for {length:.1f} m "
                f"(from {a:.1f} to {b:.1f} m along it)"
            )
    if key == "high_fly" and len(points):
        top = float(points[:, 2].max())
        if top < params.z_ref_m - rc.fallback_altitude_m:
            what = "the room and the geofence keep" if fenced else "the room keeps"
            return f"{what} the route below {top:.2f} m (cruise altitude {params.z_ref_m:.2f} m)"
    return ""


def build_mode_route(
    key: str, params, esdf: Esdf, mission: Mission, rc, radius: float, eps_nom: float, eps_loose: float
) -> ModeRoute:
    """Mode ``key``'s route, cost-to-go and frame (module docstring, steps 1-4)."""
    density = preference_density(key, params, esdf, mission, rc, radius)
    gap = esdf.grid - radius
    own = eps_loose if key == "aggressive" or not getattr(params, "nominal_margin", True) else eps_nom
    margins = sorted({own, min(own, eps_loose), 0.02}, reverse=True)
    for margin in margins:
        T = _cost_to_go(esdf, mission.goal, gap >= margin, density)
        if T is None:
            continue
        V0 = _fill(T, esdf.voxel)
        start_v = float(_trilinear(V0, esdf.origin, esdf.voxel, mission.start[None])[0])
        near_start = _trilinear(np.isfinite(T).astype(np.float64), esdf.origin, esdf.voxel, mission.start[None])[0]
        if near_start <= 0.0:  # no reached cell around the start at this margin
            continue
        pts = descend(V0, esdf, mission.start, mission.goal, stop_m=2.0 * esdf.voxel)
        pts = _smooth(resample(pts, 0.1), esdf, radius + 0.5 * margin)
        break
    else:
        x, y, z = _axes(esdf)
        g = mission.goal
        V = np.sqrt((x[:, None, None] - g[0]) ** 2 + (y[None, :, None] - g[1]) ** 2 + (z[None, None, :] - g[2]) ** 2)
        pts = resample(np.stack([mission.start, mission.goal]), 0.1)
        return ModeRoute(
            key=key,
            exists=False,
            points=pts,
            cost=float(np.linalg.norm(mission.goal - mission.start)),
            length_m=float(np.linalg.norm(mission.goal - mission.start)),
            margin_m=0.0,
            fallback=True,
            reason="no collision-free route to the goal (grid search on the ESDF): flying the straight line",
            V=V.astype(np.float32),
            frame=_straight_frame(esdf, mission),
        )
    reasons = []
    if margin < own:
        reasons.append(f"the narrowest passage leaves less than the mode's {own:.2f} m gap: routed with {margin:.2f} m")
    why = _character(key, params, pts, mission, rc, fenced=esdf.unfenced is not None)
    if why:
        reasons.append(why)
    # the cost-to-go: the preference without the hugs' side terms, plus the tube around the route. The
    # route already carries the side; a side term in the field pulls a drone that is off the route
    # towards its side even where the route cannot be there (a hug whose route crosses to the other
    # side through a single opening was pulled into the opening's edge)
    V = V0
    if rc.w_tube > 0:
        on_route = np.zeros(esdf.grid.shape, dtype=bool)
        ij = np.round((resample(pts, 0.5 * esdf.voxel) - esdf.origin) / esdf.voxel).astype(int)
        ij = np.clip(ij, 0, np.array(esdf.grid.shape) - 1)
        on_route[ij[:, 0], ij[:, 1], ij[:, 2]] = True
        from scipy import ndimage

        tube = ndimage.distance_transform_edt(~on_route) * esdf.voxel
        nav = density if not side_of(key) else preference_density(key, params, esdf, mission, rc, radius, side=False)
        T2 = _cost_to_go(esdf, mission.goal, gap >= margin, nav + rc.w_tube * np.maximum(tube - rc.tube_m, 0.0) ** 2)
        if T2 is not None:
            V = _fill(T2, esdf.voxel)
            start_v = float(_trilinear(V, esdf.origin, esdf.voxel, mission.start[None])[0])
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    return ModeRoute(
        key=key,
        exists=True,
        points=pts,
        cost=start_v,
        length_m=length,
        margin_m=margin,
        fallback=bool(reasons),
        reason="; ".join(reasons),
        V=V.astype(np.float32),
        frame=route_frame(pts, esdf),
    )


# --- caches ----------------------------------------------------------------------------------------------


def _route_key(key: str, params, esdf: Esdf, mission: Mission, rc, radius, eps_nom, eps_loose) -> str:
    h = hashlib.sha256()
    relevant = {
        "fmt": ROUTES_FORMAT,
        "esdf": esdf.key,
        "start": np.round(mission.start, 6).tolist(),
        "goal": np.round(mission.goal, 6).tolist(),
        "mode": key,
        "altitude": None
        if BY_KEY.get(key) is None
        else BY_KEY[key].route_altitude(params, esdf.ground_below(mission.start)),
        "params": params.model_dump(mode="json") if hasattr(params, "model_dump") else str(params),
        "routes": rc.model_dump(mode="json", exclude={"cache_dir", "enabled"}),
        "radius": radius,
        "eps": [eps_nom, eps_loose],
    }
    h.update(json.dumps(relevant, sort_keys=True).encode())
    return h.hexdigest()[:24]


_MEMORY: OrderedDict[str, ModeRoute] = OrderedDict()
_MEMORY_SIZE = 24


def load_or_build_route(
    key: str, params, esdf: Esdf, mission: Mission, rc, radius: float, eps_nom: float, eps_loose: float
) -> ModeRoute:
    """The mode's route from memory, the disk cache (``rc.cache_dir``), or built (and cached)."""
    k = _route_key(key, params, esdf, mission, rc, radius, eps_nom, eps_loose)
    if k in _MEMORY:
        _MEMORY.move_to_end(k)
        return _MEMORY[k]
    path = Path(rc.cache_dir) / f"{key}-{k}.npz" if rc.cache_dir else None
    route = None
    if path is not None and path.is_file():
        try:
            z = np.load(path)
            info = json.loads(str(z["info"]))
            route = ModeRoute(
                key=key,
                exists=info["exists"],
                points=z["points"],
                cost=info["cost"],
                length_m=info["length_m"],
                margin_m=info["margin_m"],
                fallback=info["fallback"],
                reason=info["reason"],
                V=z["V"],
                frame=z["frame"],
            )
        except Exception as e:  # a torn or foreign file: rebuild
            log.warning("route cache %s unreadable (%s); rebuilding", path, e)
    if route is None:
        route = build_mode_route(key, params, esdf, mission, rc, radius, eps_nom, eps_loose)
        if path is not None:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")  # parallel workers each their own
                info = {**route.info(), "cost": route.cost, "length_m": route.length_m, "margin_m": route.margin_m}
                np.savez_compressed(tmp, V=route.V, frame=route.frame, points=route.points, info=json.dumps(info))
                tmp.replace(path)
            except OSError as e:
                log.warning("cannot write route cache %s: %s", path, e)
    _MEMORY[k] = route
    while len(_MEMORY) > _MEMORY_SIZE:
        _MEMORY.popitem(last=False)
    return route


def mode_routes(settings_planning, modes_cfg, esdf: Esdf, mission: Mission, radius: float, keys: list[str]):
    """Every listed mode's route (cached), in order."""
    rc, col = settings_planning.routes, settings_planning.collision
    eps_loose = modes_cfg.aggressive.eps_loose_m
    return [
        load_or_build_route(k, modes_cfg.params(k), esdf, mission, rc, radius, col.eps_nom_m, eps_loose) for k in keys
    ]
