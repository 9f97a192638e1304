"""The cost terms of one state, as scalar compiled functions: the fused kernel's twin of costs.py.

One function per term (J_nav, the contact test, J_coll, the control effort, and the pieces of the
guide costs of eq. 6-10), each written as costs.py and the modes write it, in float32. ``line_frame``
and ``route_frame`` compute, in one place each, the quantities the guides and J_nav read (J_nav's
distance, e_lat, the axis' altitude, the long direction, the direction of v_goal): against the
straight start-goal line, or against the mode's route and its cost-to-go (planning/routes.py), as
the two branches of MppiEnsemble._score. tests/test_fused.py pins each term to the reference.

No function here branches per sample: the kernel's loops over samples vectorise.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from . import tables as T

jit = numba.njit(cache=True, inline="always", error_model="numpy", fastmath=True)
f32 = np.float32
_TWO_PI = f32(2.0 * math.pi)
_INV_TWO_PI = f32(1.0 / (2.0 * math.pi))


@jit
def cos32(x):
    """cos x for any float32 x: reduced to [-pi, pi], then 1 - 2 sin^2(x/2) with sin as a Taylor
    polynomial of degree 11 (error < 1e-7; math.cos would be a libm call that stops vectorisation)."""
    x = x - _TWO_PI * np.floor(x * _INV_TWO_PI + f32(0.5))  # np.floor stays float32; math.floor is an int
    h = f32(0.5) * x
    h2 = h * h
    s = f32(1.0 / 362880.0) + h2 * f32(-1.0 / 39916800.0)
    s = f32(-1.0 / 5040.0) + h2 * s
    s = f32(1.0 / 120.0) + h2 * s
    s = f32(-1.0 / 6.0) + h2 * s
    s = h * (f32(1.0) + h2 * s)
    return f32(1.0) - f32(2.0) * s * s


@intrinsic
def load(typingctx, arr, idx):
    """arr[idx] of a 1-D C-contiguous array at an index the caller keeps in range (the lookups clamp
    their cell to the grid): one load, without numba's wraparound of negative indices (a compare and
    a select per access: 1.5x the time of a loop of two trilinear lookups alone, about 5 % of the
    6x128x32 step; the same bits either way). Anything but a 1-D C array and an integer index does not
    compile."""
    if not (isinstance(arr, types.Array) and arr.ndim == 1 and arr.layout == "C" and isinstance(idx, types.Integer)):
        return None
    signed = idx.signed

    def codegen(context, builder, sig, args):
        data = context.make_array(sig.args[0])(context, builder, args[0]).data
        i = args[1]
        if i.type.width < 64:
            i = builder.sext(i, ir.IntType(64)) if signed else builder.zext(i, ir.IntType(64))
        return builder.load(builder.gep(data, [i], inbounds=True))

    return arr.dtype(arr, idx), codegen


@jit
def positive(x):
    return max(x, f32(0.0))


@jit
def trilinear(grid, i, j, k, fx, fy, fz, frame):
    """The trilinear value in cell (i, j, k) at fractions (fx, fy, fz) of a flattened padded grid (the
    ESDF's, or a cost-to-go on the same cells): lerps along x, then y, then z, as the torch tables."""
    sx, sy = np.int32(frame[7]), np.int32(frame[8])
    r = i * sx + j * sy + k  # corner (0, 0, 0); the others at +1 (z), +sy (y), +sx (x)
    g000, g100, g001, g101 = load(grid, r), load(grid, r + sx), load(grid, r + 1), load(grid, r + sx + 1)
    g010, g110 = load(grid, r + sy), load(grid, r + sx + sy)
    g011, g111 = load(grid, r + sy + 1), load(grid, r + sx + sy + 1)
    x00 = g000 + fx * (g100 - g000)
    x01 = g001 + fx * (g101 - g001)
    x10 = g010 + fx * (g110 - g010)
    x11 = g011 + fx * (g111 - g011)
    y0 = x00 + fy * (x10 - x00)
    y1 = x01 + fy * (x11 - x01)
    return y0 + fz * (y1 - y0)


@jit
def esdf_distance(px, py, pz, grid, frame):
    """Trilinear signed distance at (px, py, pz), as Esdf.query_planar: clamped to the grid, the cell's
    eight corners read from the flattened grid (a 1.2 MB grid stays in L2; the reference's table of
    eight corners per cell is 8x that)."""
    ix = min(max((px - frame[0]) * frame[3], f32(0.0)), frame[4])
    iy = min(max((py - frame[1]) * frame[3], f32(0.0)), frame[5])
    iz = min(max((pz - frame[2]) * frame[3], f32(0.0)), frame[6])
    i, j, k = np.int32(ix), np.int32(iy), np.int32(iz)  # >= 0: truncation is floor
    return trilinear(grid, i, j, k, ix - f32(i), iy - f32(j), iz - f32(k), frame)


@jit
def line_frame(px, py, pz, cst):
    """The frame the guides are measured in when the planner does not route: the straight start-goal
    line (MppiEnsemble._score's straight branch). Returns (dist_nav, e0, z_axis, lx, ly, gx, gy, gz,
    inv_g, dist_h): J_nav's distance |goal - p|, e_lat (+ = left), the line's altitude at the same
    progress (||e_lat||^2 = e0^2 + (z - z_axis)^2), n_long, the direction v_goal projects on
    (g = goal - p) and 1 / |g|, and the horizontal distance to the goal."""
    rx, ry = px - cst[T.C_START_X], py - cst[T.C_START_Y]
    e0 = rx * cst[T.C_NLAT_X] + ry * cst[T.C_NLAT_Y]
    progress = rx * cst[T.C_NLONG_X] + ry * cst[T.C_NLONG_Y]
    s = min(max(progress * cst[T.C_INV_LENGTH], f32(0.0)), f32(1.0))
    z_axis = cst[T.C_START_Z] + s * cst[T.C_RISE]
    gx, gy, gz = cst[T.C_GOAL_X] - px, cst[T.C_GOAL_Y] - py, cst[T.C_GOAL_Z] - pz
    dist_h = math.sqrt(gx * gx + gy * gy)
    dist = math.sqrt(dist_h * dist_h + gz * gz)
    inv_g = f32(1.0) / max(dist, f32(1e-6))
    return dist, e0, z_axis, cst[T.C_NLONG_X], cst[T.C_NLONG_Y], gx, gy, gz, inv_g, dist_h


@jit
def route_frame(px, py, pz, grid, V, E, M, frame, cst):
    """The ESDF's distance and the frame of a mode's route at one point (MppiEnsemble._score's routed
    branch, route_tables.RouteTables' lookup), from one cell index: J_nav's distance is the cost-to-go V
    (trilinear on the ESDF's cells), e0 the route's e_lat (bilinear), z_axis the route's altitude,
    (lx, ly) its horizontal tangent, v_goal the speed along the route's 3D direction (hx, hy, slope) /
    sqrt(1 + slope^2) (cell means). V, E, M are the mode's rows of tables.route_tables. Returns d, then
    line_frame's values."""
    ix = min(max((px - frame[0]) * frame[3], f32(0.0)), frame[4])
    iy = min(max((py - frame[1]) * frame[3], f32(0.0)), frame[5])
    iz = min(max((pz - frame[2]) * frame[3], f32(0.0)), frame[6])
    i, j, k = np.int32(ix), np.int32(iy), np.int32(iz)
    fx, fy, fz = ix - f32(i), iy - f32(j), iz - f32(k)
    d = trilinear(grid, i, j, k, fx, fy, fz, frame)
    dist = trilinear(V, i, j, k, fx, fy, fz, frame)
    s2 = np.int32(frame[9])  # the padded horizontal grid's x stride
    r2 = i * s2 + j
    e00, e10, e01, e11 = load(E, r2), load(E, r2 + s2), load(E, r2 + 1), load(E, r2 + s2 + 1)
    e_y0 = e00 + fx * (e10 - e00)
    e_y1 = e01 + fx * (e11 - e01)
    e0 = e_y0 + fy * (e_y1 - e_y0)
    c = (i * np.int32(frame[10]) + j) * 4  # the cell's means: z_route, hx, hy, slope
    z_axis, hx, hy, slope = load(M, c), load(M, c + 1), load(M, c + 2), load(M, c + 3)
    gx, gy = cst[T.C_GOAL_X] - px, cst[T.C_GOAL_Y] - py
    dist_h = math.sqrt(gx * gx + gy * gy)
    inv_g = f32(1.0) / math.sqrt(f32(1.0) + slope * slope)
    return d, dist, e0, z_axis, hx, hy, hx, hy, slope, inv_g, dist_h


@jit
def fade(dist_h, const):
    """phi(x) = min(d_goal_h / r_slow, 1): the guides fade out near the goal."""
    return min(dist_h * const[T.C_INV_SLOW_R], f32(1.0))


@jit
def nav_cost(dist, speed, v_max, yaw, phi, const):
    """J_nav of one state (costs.nav_cost without the terminal term, which the kernel adds at t = H)."""
    over = positive(speed - v_max)
    cost = const[T.C_W_GOAL] * dist + const[T.C_W_SPEED] * over * over
    cost += const[T.C_W_YAW] * (f32(1.0) - cos32(yaw - const[T.C_YAW_GOAL]))
    return cost + const[T.C_W_ARRIVE] * speed * speed * (f32(1.0) - phi)


@jit
def contact(d_prev, d, step_len, radius):
    """costs.collisions for one step: the state's hull (``radius``: the drone's, grown with the speed, see
    ``contact_radius``) reaches an obstacle, or the segment that led to it is not covered by the two free
    balls of radius d_prev and d (it may cross a thin wall)."""
    return (d_prev + d < step_len) | (d < radius)


@jit
def contact_radius(radius, speed, const):
    """costs.contact_radius: the hull the contact check uses at this speed."""
    return radius + const[T.C_SPEED_MARGIN] * speed


@jit
def collision_cost(crashed, gap, w_margin, const):
    """J_coll of one state: hit_cost once crashed (carried to the horizon's end), plus the nominal
    margin w_margin (eps_nom - gap)_+^2."""
    short = positive(const[T.C_EPS_NOM] - gap)
    return const[T.C_HIT_COST] * f32(crashed) + w_margin * short * short


@jit
def control_cost(ax, ay, az, yaw_rate, const):
    """1/2 w_ctrl u^T Sigma^-1 u of one step (eq. 2)."""
    return (
        const[T.C_CTRL_AX] * ax * ax
        + const[T.C_CTRL_AY] * ay * ay
        + const[T.C_CTRL_AZ] * az * az
        + const[T.C_CTRL_R] * yaw_rate * yaw_rate
    )


@jit
def axis_deviation_sq(pz, e0, z_axis):
    """||e_lat||^2 of eq. 6-7: the horizontal offset from the line (or route) and the height off it
    (costs.axis_deviation_sq; routed, MppiEnsemble._score's e_axis_sq)."""
    dz = pz - z_axis
    return e0 * e0 + dz * dz


@jit
def hug_cost(e_lat, w_trk, ref, wrong_way, w_barr):
    """Eq. 8: w_trk (e_lat - s_k delta_ref)^2 + w_barr max(0, -s_k e_lat)^2."""
    err = e_lat - ref
    wrong = positive(wrong_way * e_lat)
    return w_trk * err * err + w_barr * wrong * wrong


@jit
def clearance_reward(d, w_clr, d_max):
    """Eq. 7's -w_clr min(d(x), d_max)."""
    return -w_clr * min(d, d_max)


@jit
def high_fly_reference(z_now, z_cruise, z_goal, dist_h, t, z_ramp_s, descend_r):
    """z_ref(t) of eq. 9 (costs.high_fly_reference)."""
    s = min(max(dist_h / max(descend_r, f32(1e-9)), f32(0.0)), f32(1.0))
    s = s if descend_r > f32(0.0) else f32(1.0)
    z_target = z_goal + (z_cruise - z_goal) * s
    return z_now + (z_target - z_now) * min(t / z_ramp_s, f32(1.0))


@jit
def altitude_cost(pz, z_ref, w_z):
    dz = pz - z_ref
    return w_z * dz * dz


@jit
def goal_speed(vx, vy, vz, gx, gy, gz, inv_g):
    """v . g / |g| (eq. 10), g = goal - p or, routed, the route's direction (hx, hy, slope)."""
    return (vx * gx + vy * gy + vz * gz) * inv_g


@jit
def soft_margin(gap, w_soft, eps_loose):
    """Eq. 10's w_soft (eps_loose - gap)_+^2."""
    short = positive(eps_loose - gap)
    return w_soft * short * short


@jit
def const_tuple(c):
    """The shared constants (tables.shared_constants) as a tuple: read in a loop, a tuple element is a
    register, an array element a load LLVM cannot hoist past the loop's stores (it then keeps the loop
    scalar)."""
    return (
        c[0],
        c[1],
        c[2],
        c[3],
        c[4],
        c[5],
        c[6],
        c[7],
        c[8],
        c[9],
        c[10],
        c[11],
        c[12],
        c[13],
        c[14],
        c[15],
        c[16],
        c[17],
        c[18],
        c[19],
        c[20],
        c[21],
        c[22],
        c[23],
        c[24],
        c[25],
        c[26],
        c[27],
        c[28],
    )


@jit
def coef_row(coef, k):
    """Mode row k's coefficients (tables.N_COEF) as a tuple, for the same reason."""
    return (
        coef[k, 0],
        coef[k, 1],
        coef[k, 2],
        coef[k, 3],
        coef[k, 4],
        coef[k, 5],
        coef[k, 6],
        coef[k, 7],
        coef[k, 8],
        coef[k, 9],
        coef[k, 10],
        coef[k, 11],
        coef[k, 12],
        coef[k, 13],
        coef[k, 14],
        coef[k, 15],
        coef[k, 16],
        coef[k, 17],
    )


@jit
def guide_cost(step_w, pz, d, gap, e_lat, e_axis_sq, v_long, speed, v_goal, z_axis, dist_h, t, z_now, c, const):
    """J_guide of one mode at one step, lifted by its offset (each paper mode's guide_terms +
    guide_offset): the weighted sum of the terms above with the mode's coefficients ``c`` (coef_row)
    and its per-step weights ``step_w`` = (w_vlong(t), w_speed(t), offset(t)). e_lat, e_axis_sq, v_long
    and v_goal are measured in the line's or the route's frame; z_axis is the route's altitude, the
    cruise altitude of high_fly when routed. Branch-free: a term whose weight is zero adds zero, and
    the loop over samples vectorises."""
    J = step_w[T.OFFSET] + step_w[T.W_VLONG] * v_long + step_w[T.W_SPEED_GUIDE] * speed
    J += c[T.W_AXIS] * e_axis_sq
    J += hug_cost(e_lat, c[T.W_TRK], c[T.HUG_REF], c[T.WRONG_WAY], c[T.W_BARR])
    J += clearance_reward(d, c[T.W_CLR], c[T.D_MAX])
    z_cruise = z_axis if c[T.Z_FROM_ROUTE] > f32(0.5) else c[T.Z_CRUISE]
    z_ref = high_fly_reference(z_now, z_cruise, const[T.C_GOAL_Z], dist_h, t, c[T.Z_RAMP_S], c[T.DESCEND_R])
    J += altitude_cost(pz, z_ref, c[T.W_Z])
    J -= c[T.BETA] * v_goal
    return J + soft_margin(gap, c[T.W_SOFT], c[T.EPS_LOOSE])
