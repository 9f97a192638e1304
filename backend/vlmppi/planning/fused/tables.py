"""What the fused kernel reads, as plain arrays: per-mode guide coefficients, the mission, the shared
weights, the ESDF's grid and, when the planner routes each mode (planning/routes.py), each mode's
cost-to-go and route frame.

Every paper mode's guide (eq. 6-10) is one row of coefficients over the same few terms (terms.py),
so the kernel has no per-mode code: J_guide = w_axis ||e_lat||^2 + w_vlong(t) v_long + w_speed(t) |v|
+ w_trk (e_lat - ref)^2 + w_barr (wrong_way e_lat)_+^2 - w_clr min(d, d_max) + w_z (z - z_ref(t))^2
- beta v_goal + w_soft (eps_loose - gap)_+^2 + offset(t). The quantities (e_lat, v_long, v_goal,
||e_lat||^2, the distance J_nav reads) are measured against the straight start-goal line or, routed,
against the mode's route (terms.line_frame / terms.route_frame), as MppiEnsemble._score does. A mode
that is not one of the paper's six classes (a plug-in with its own torch guide) has no coefficients
here: ``mode_coefficients`` returns None and the planner falls back to the torch reference
(planning/backend.py).
"""

from __future__ import annotations

import numpy as np

from ...modes import Aggressive, HighFly, LeftHug, RightHug, SafeCenter, Shortest

# columns of the per-mode coefficient table (K, N_COEF)
(
    W_AXIS,  # ||e_lat||^2 (eq. 6 w_lat, eq. 7 w_cen)
    W_TRK,  # (e_lat - hug_ref)^2 (eq. 8)
    HUG_REF,  # s_k delta_ref
    WRONG_WAY,  # -s_k: the barrier acts on (wrong_way e_lat)_+
    W_BARR,
    W_CLR,  # -w_clr min(d, d_max) (eq. 7)
    D_MAX,
    W_Z,  # (z - z_ref(t))^2 (eq. 9)
    Z_CRUISE,
    Z_RAMP_S,
    DESCEND_R,
    BETA,  # -beta v_goal (eq. 10)
    W_SOFT,  # (eps_loose - gap)_+^2 (eq. 10)
    EPS_LOOSE,
    V_MAX,  # J_nav's speed limit of the mode
    W_MARGIN,  # J_coll's nominal-margin weight of the mode
    E_SHIFT,  # routed: e_lat = e_route + s_k delta_ref (eq. 8's target is the route itself)
    Z_FROM_ROUTE,  # 1: the cruise altitude is the route's (high_fly, routed), 0: Z_CRUISE
) = range(18)
N_COEF = 18
# rows of the per-step table (K, N_STEP, H)
W_VLONG, W_SPEED_GUIDE, OFFSET = range(3)
N_STEP = 3

# the shared constants (one float32 vector)
(
    C_W_GOAL,
    C_W_TERMINAL,
    C_W_SPEED,
    C_W_YAW,
    C_W_ARRIVE,
    C_INV_SLOW_R,
    C_HIT_COST,
    C_EPS_NOM,
    C_RADIUS,
    C_CTRL_AX,  # 1/2 w_ctrl / sigma^2, four of them
    C_CTRL_AY,
    C_CTRL_AZ,
    C_CTRL_R,
    C_GUIDE_W,
    C_DT,
    C_START_X,
    C_START_Y,
    C_START_Z,
    C_GOAL_X,
    C_GOAL_Y,
    C_GOAL_Z,
    C_NLAT_X,
    C_NLAT_Y,
    C_NLONG_X,
    C_NLONG_Y,
    C_INV_LENGTH,  # 1 / horizontal start-goal length
    C_RISE,  # goal z - start z
    C_YAW_GOAL,
    C_SPEED_MARGIN,  # the contact hull grows by this x speed
) = range(29)
N_CONST = 29

_PAPER_MODES = {m.key: m for m in (Shortest, SafeCenter, LeftHug, RightHug, HighFly, Aggressive)}


def knows(mode) -> bool:
    """Whether the kernel has this mode's guide: one of the paper's six classes, not a plug-in (a
    plug-in subclass may override any of its methods)."""
    return _PAPER_MODES.get(mode.key) is type(mode)


def mode_coefficients(mode, mc, v_max: float, w_margin: float, t: np.ndarray, horizon_s: float, routed: bool):
    """(coef (N_COEF,), per_step (N_STEP, H)) of ``mode`` with parameters ``mc``, or None for a mode the
    kernel does not know. Mirrors each paper mode's guide_terms + guide_offset term by term."""
    if not knows(mode):
        return None
    key = mode.key
    c = np.zeros(N_COEF)
    s = np.zeros((N_STEP, t.shape[0]))
    c[V_MAX], c[W_MARGIN] = v_max, w_margin
    c[D_MAX] = c[Z_RAMP_S] = 1.0  # unused by the modes that zero their weight; keeps divisions finite
    if key == "shortest":  # eq. 6
        c[W_AXIS] = mc.w_lat
        s[W_VLONG] = -mc.alpha_fwd
        s[OFFSET] = mc.alpha_fwd * v_max
    elif key == "safe_center":  # eq. 7
        c[W_AXIS], c[W_CLR], c[D_MAX] = mc.w_cen, mc.w_clr, mc.d_max_m
        s[OFFSET] = mc.w_clr * mc.d_max_m
    elif key in ("left_hug", "right_hug"):  # eq. 8
        side = mode.side
        c[W_TRK], c[HUG_REF], c[WRONG_WAY], c[W_BARR] = mc.w_trk, side * mc.delta_ref_m, -side, mc.w_barr
        c[E_SHIFT] = side * mc.delta_ref_m if routed else 0.0
    elif key == "high_fly":  # eq. 9: alpha(t) = alpha0 alpha_decay^(t/dt), eta(t) = eta_max t / T
        alpha = mc.alpha0 * mc.alpha_decay ** (t / t[0])
        c[W_Z], c[Z_CRUISE], c[Z_RAMP_S], c[DESCEND_R] = mc.w_z, mc.z_ref_m, mc.z_ramp_s, mc.descend_radius_m
        c[Z_FROM_ROUTE] = 1.0 if routed else 0.0
        s[W_VLONG], s[W_SPEED_GUIDE] = -alpha, mc.eta_max * t / horizon_s
        s[OFFSET] = alpha * v_max
    elif key == "aggressive":  # eq. 10
        c[BETA], c[W_SOFT], c[EPS_LOOSE], c[W_AXIS] = mc.beta, mc.w_soft, mc.eps_loose_m, mc.w_route
        s[OFFSET] = mc.beta * v_max
    return c, s


def shared_constants(cfg, mission, radius_m: float, yaw_goal: float) -> np.ndarray:
    nav, col = cfg.nav, cfg.collision
    c = np.zeros(N_CONST)
    c[C_W_GOAL], c[C_W_TERMINAL], c[C_W_SPEED], c[C_W_YAW] = nav.w_goal, nav.w_terminal, nav.w_speed, nav.w_yaw
    c[C_W_ARRIVE], c[C_INV_SLOW_R] = nav.w_arrive, 1.0 / nav.slow_radius_m
    c[C_HIT_COST], c[C_EPS_NOM], c[C_RADIUS] = col.hit_cost, col.eps_nom_m, radius_m
    c[C_CTRL_AX : C_CTRL_R + 1] = 0.5 * nav.w_ctrl / np.asarray(cfg.sigma, dtype=np.float64) ** 2
    c[C_GUIDE_W], c[C_DT] = cfg.guide_weight, cfg.dt_s
    start, goal = np.asarray(mission.start, float), np.asarray(mission.goal, float)
    c[C_START_X : C_START_Z + 1] = start
    c[C_GOAL_X : C_GOAL_Z + 1] = goal
    c[C_NLAT_X : C_NLAT_Y + 1] = np.asarray(mission.n_lat, float)[:2]
    c[C_NLONG_X : C_NLONG_Y + 1] = np.asarray(mission.n_long, float)[:2]
    c[C_INV_LENGTH] = 1.0 / float(np.hypot(*(goal - start)[:2]))
    c[C_RISE] = goal[2] - start[2]
    c[C_YAW_GOAL] = yaw_goal
    c[C_SPEED_MARGIN] = col.speed_margin_s
    return c.astype(np.float32)


def _pad_edge(a: np.ndarray, axes: int) -> np.ndarray:
    """One more node on the far side of each of the first ``axes`` axes, a copy of the last (as the
    torch tables' replicate padding: a cell at the border reads its own values)."""
    return np.pad(a, [(0, 1)] * axes + [(0, 0)] * (a.ndim - axes), mode="edge")


def esdf_tables(esdf) -> tuple[np.ndarray, np.ndarray]:
    """The ESDF as the kernel reads it: the grid padded by one node on the far side of each axis,
    flattened, and the lookup's frame [origin(3), 1/voxel, hi(3), strides x, y of the padded grid,
    the stride x of the padded horizontal grid, ny]."""
    g = _pad_edge(np.asarray(esdf.grid, dtype=np.float32), 3)
    shape = np.array(esdf.grid.shape)
    frame = np.array(
        [*esdf.origin, 1.0 / esdf.voxel, *(shape - 1 - 1e-4), g.shape[1] * g.shape[2], g.shape[2], g.shape[1], shape[1]]
    )
    return np.ascontiguousarray(g).reshape(-1), frame.astype(np.float32)


def route_tables(routes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each mode's route as the kernel reads it, rows in the ensemble's order (as route_tables.RouteTables
    builds them for torch): the cost-to-go V (K, padded grid flattened, trilinear, same cells as the
    ESDF), e_lat of the route frame (K, padded horizontal grid flattened, bilinear) and the other frame
    channels (z_route, hx, hy, slope) as the mean of each horizontal cell's four corners
    (K, nx * ny * 4), summed in the torch tables' order."""
    V = np.stack([np.ascontiguousarray(_pad_edge(np.asarray(r.V, dtype=np.float32), 3)).reshape(-1) for r in routes])
    E, M = [], []
    for r in routes:
        f = _pad_edge(np.asarray(r.frame, dtype=np.float32), 2)  # (nx+1, ny+1, C)
        nx, ny = f.shape[0] - 1, f.shape[1] - 1
        E.append(np.ascontiguousarray(f[..., 0]).reshape(-1))
        corners = [f[i : i + nx, j : j + ny, 1:] for i in (0, 1) for j in (0, 1)]
        mean = np.float32(0.0)
        for c in corners:
            mean = mean + c
        M.append(np.ascontiguousarray(mean * np.float32(0.25), dtype=np.float32).reshape(-1))
    return V, np.stack(E), np.stack(M)
