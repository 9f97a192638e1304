"""The fused planner step: one compiled kernel per stage over all K x N samples.

Stage 1 (``score_mode``): per mode row, through the horizon: clip the sampled controls, roll the
dynamics forward (the exact constant-acceleration step of dynamics.rollout), look up the ESDF, and add
every cost term of terms.py into each sample's S. Stage 2 (``_update_mode``): Boltzmann weights (eq. 4)
and the weighted update of the nominal sequence (eq. 3). ``score_update`` runs both per mode row, the
rows over numba's threads. Stage 3 (``finish``): each mode's updated mean rolled out in float64 and
checked against the ESDF, as MppiEnsemble._optimal, the smoothing and its guard, the progress watch's
cost-to-go. ``score`` is stage 1 alone (benchmarks/kernel_compare.py).

Layout: samples last, eps is (4, K, H, N). Stage 1 takes the samples in blocks of BLOCK; a block steps
through the horizon, at each step a few loops over its samples (their state in stack buffers of BLOCK):
the rollout step, the ESDF and route-table lookups, the cost terms. All three vectorise (AVX2/AVX-512,
the lookups as gathers), which makes this ~2.5x faster than one sample at a time with its state in
registers (measured here, benchmarks/kernel_compare.py). Constants enter the loops as tuples
(terms.const_tuple). The clipped samples are not stored: the update draws them again from eps.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from ..smoothing import keep_smoothed
from . import tables as T
from . import terms

f32 = np.float32
_opts = dict(cache=True, error_model="numpy", fastmath=True, nogil=True)  # nogil: the console serves while it plans
_W_CUT = f32(60.0)  # update: the weight exponent beyond which a sample weighs 0


@numba.njit(**_opts)
def sample_controls(e0, e1, e2, e3, m, sigma, u_hi, n):
    """Eq. 11: u ~ N(U + gamma^t mu_bias, Sigma) from the standard normals e, clipped to the limits;
    sample 0 is the mean itself. m is the mode's mean at this step (4 values)."""
    noisy = f32(n > 0)
    ax = min(max(m[0] + noisy * sigma[0] * e0, -u_hi[0]), u_hi[0])
    ay = min(max(m[1] + noisy * sigma[1] * e1, -u_hi[1]), u_hi[1])
    az = min(max(m[2] + noisy * sigma[2] * e2, -u_hi[2]), u_hi[2])
    ar = min(max(m[3] + noisy * sigma[3] * e3, -u_hi[3]), u_hi[3])
    return ax, ay, az, ar


BLOCK = 128  # samples per block of stage 1: their state lives in stack buffers of this size
_ROWS = 22  # the block's rows: 12 of state, 10 of the guides' frame
_STACK = BLOCK * _ROWS


@intrinsic
def _stack_buffer(typingctx, count):
    """A pointer to ``count`` (a compile-time constant) float32 in the calling function's stack frame.
    Why: LLVM vectorises a loop of gathers (the ESDF and route-table lookups) only when it can prove
    the loop's stores do not alias the gathered tables, and it can prove that for a stack buffer
    that does not escape (a heap array from np.empty, or an argument, it cannot: that loop stayed
    scalar and was half of the step)."""
    if not isinstance(count, types.IntegerLiteral):
        return None
    size = count.literal_value

    def codegen(context, builder, sig, args):
        return cgutils.alloca_once(builder, context.get_value_type(types.float32), size=size)

    return types.CPointer(types.float32)(count), codegen


@numba.njit(inline="always", **_opts)
def _rollout_step(n0, px, py, pz, vx, vy, vz, yaw, step_len, e0, e1, e2, e3, m, sigma, u_hi, dt):
    """One step of every sample of a block (global indices n0 + n): the exact step under constant
    acceleration (dp = dt v + dt^2/2 a, then v += dt a), as dynamics.rollout."""
    half_dt2 = f32(0.5) * dt * dt
    for n in range(px.shape[0]):
        ax, ay, az, ar = sample_controls(e0[n], e1[n], e2[n], e3[n], m, sigma, u_hi, n0 + n)
        dpx = dt * vx[n] + half_dt2 * ax
        dpy = dt * vy[n] + half_dt2 * ay
        dpz = dt * vz[n] + half_dt2 * az
        px[n] += dpx
        py[n] += dpy
        pz[n] += dpz
        vx[n] += dt * ax
        vy[n] += dt * ay
        vz[n] += dt * az
        yaw[n] += dt * ar
        step_len[n] = math.sqrt(dpx * dpx + dpy * dpy + dpz * dpz)


@numba.njit(inline="always", **_opts)
def _lookup_step(px, py, pz, routed, grid, Vk, Ek, Mk, frame, cst, d, fr):
    """The ESDF at every sample's position into d, and the frame every guide reads into the rows of
    ``fr`` (10, n) in terms.line_frame's order: routed, the ESDF, the mode's cost-to-go and route frame
    from one cell index; on the line, the ESDF and the line's frame. Both loops vectorise, their gathers
    too (the outputs are stack buffers, see _stack_buffer)."""
    if routed:
        for n in range(px.shape[0]):
            q = terms.route_frame(px[n], py[n], pz[n], grid, Vk, Ek, Mk, frame, cst)
            d[n], fr[0, n], fr[1, n], fr[2, n], fr[3, n], fr[4, n], fr[5, n], fr[6, n], fr[7, n], fr[8, n], \
                fr[9, n] = q  # fmt: skip
    else:
        for n in range(px.shape[0]):
            d[n] = terms.esdf_distance(px[n], py[n], pz[n], grid, frame)
            q = terms.line_frame(px[n], py[n], pz[n], cst)
            fr[0, n], fr[1, n], fr[2, n], fr[3, n], fr[4, n], fr[5, n], fr[6, n], fr[7, n], fr[8, n], fr[9, n] = q


@numba.njit(inline="always", **_opts)
def _cost_step(n0, vx, vy, vz, pz, yaw, step_len, d, fr, d_prev, crashed, S, e0, e1, e2, e3, m, sigma, u_hi, cf,
               step_w, t, terminal, z_now, cst):  # fmt: skip
    """Every cost term of every sample of a block at one step, added into S (J_nav + J_coll + control
    effort + lambda phi J_guide); the contact flag carried in ``crashed``."""
    radius, guide_w, v_max, w_margin = cst[T.C_RADIUS], cst[T.C_GUIDE_W], cf[T.V_MAX], cf[T.W_MARGIN]
    e_shift = cf[T.E_SHIFT]
    for n in range(vx.shape[0]):
        ax, ay, az, ar = sample_controls(e0[n], e1[n], e2[n], e3[n], m, sigma, u_hi, n0 + n)
        z, wx, wy, wz, dd = pz[n], vx[n], vy[n], vz[n], d[n]
        dist_nav, e_0, z_axis, lx, ly = fr[0, n], fr[1, n], fr[2, n], fr[3, n], fr[4, n]
        gx, gy, gz, inv_g, dist_h = fr[5, n], fr[6, n], fr[7, n], fr[8, n], fr[9, n]
        gap = dd - radius
        speed = math.sqrt(wx * wx + wy * wy + wz * wz)
        phi = terms.fade(dist_h, cst)
        hull = terms.contact_radius(radius, speed, cst)
        c = max(crashed[n], f32(terms.contact(d_prev[n], dd, step_len[n], hull)))  # crashed to the end
        crashed[n], d_prev[n] = c, dd
        J = terms.nav_cost(dist_nav, speed, v_max, yaw[n], phi, cst) + terminal * dist_nav
        J += terms.collision_cost(c, gap, w_margin, cst)
        J += terms.control_cost(ax, ay, az, ar, cst)
        v_long = wx * lx + wy * ly
        v_goal = terms.goal_speed(wx, wy, wz, gx, gy, gz, inv_g)
        e_axis_sq = terms.axis_deviation_sq(z, e_0, z_axis)
        g = terms.guide_cost(
            step_w, z, dd, gap, e_0 + e_shift, e_axis_sq, v_long, speed, v_goal, z_axis, dist_h, t, z_now, cf, cst,
        )  # fmt: skip
        S[n] += J + guide_w * phi * g


@numba.njit(**_opts)
def score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, grid, frame, d0, z_now, routed, Vt, Et, Mt,
               S_out):  # fmt: skip
    """Stage 1 for mode row k: S_out[k, n] = the horizon's sum of J for sample n. The samples in blocks
    of BLOCK, each block through the whole horizon, step by step a few loops over the block's samples
    (their state in stack buffers), each loop vectorised. Routed (``routed``), the guides and J_nav read
    row k of the route tables Vt, Et, Mt."""
    H, N = eps.shape[2], eps.shape[3]
    cst = terms.const_tuple(const)
    cf = terms.coef_row(coef, k)
    dt = cst[T.C_DT]
    kr = np.int64(k) if routed else np.int64(0)  # k is unsigned under prange
    Vk, Ek, Mk = Vt[kr], Et[kr], Mt[kr]
    buf = numba.carray(_stack_buffer(_STACK), (_ROWS, BLOCK))
    for n0 in range(0, N, BLOCK):
        nb = min(BLOCK, N - n0)
        px, py, pz, vx, vy, vz = buf[0, :nb], buf[1, :nb], buf[2, :nb], buf[3, :nb], buf[4, :nb], buf[5, :nb]
        yaw, d_prev, step_len, d, crashed, S = buf[6, :nb], buf[7, :nb], buf[8, :nb], buf[9, :nb], buf[10, :nb], \
            buf[11, :nb]  # fmt: skip
        fr = buf[12:22, :nb]
        for n in range(nb):
            px[n], py[n], pz[n], vx[n], vy[n], vz[n] = x0[0], x0[1], x0[2], x0[3], x0[4], x0[5]
            yaw[n], d_prev[n], crashed[n], S[n] = x0[6], d0, f32(0.0), f32(0.0)
        for h in range(H):
            m = (mean[0, k, h], mean[1, k, h], mean[2, k, h], mean[3, k, h])
            e0, e1 = eps[0, k, h, n0 : n0 + nb], eps[1, k, h, n0 : n0 + nb]
            e2, e3 = eps[2, k, h, n0 : n0 + nb], eps[3, k, h, n0 : n0 + nb]
            _rollout_step(n0, px, py, pz, vx, vy, vz, yaw, step_len, e0, e1, e2, e3, m, sigma, u_hi, dt)
            _lookup_step(px, py, pz, routed, grid, Vk, Ek, Mk, frame, cst, d, fr)
            step_w = (per_step[k, 0, h], per_step[k, 1, h], per_step[k, 2, h])
            terminal = cst[T.C_W_TERMINAL] if h == H - 1 else f32(0.0)
            _cost_step(n0, vx, vy, vz, pz, yaw, step_len, d, fr, d_prev, crashed, S, e0, e1, e2, e3, m, sigma, u_hi,
                       cf, step_w, f32(h + 1) * dt, terminal, z_now, cst)  # fmt: skip
        for n in range(nb):
            S_out[k, n0 + n] = S[n]


@numba.njit(parallel=True, **_opts)
def score(x0, mean, eps, sigma, u_hi, coef, per_step, const, grid, frame, d0, z_now, routed, Vt, Et, Mt, S_out):
    """Stage 1 for every mode row, the rows spread over numba's threads (numba.set_num_threads, from
    planning.threads). One compilation for every thread count: a row is the same machine code on one
    thread as on two, so the step's result does not depend on planning.threads (a serial compilation
    of the same loops differs from this one in the last bits under fastmath)."""
    for k in numba.prange(eps.shape[1]):
        score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, grid, frame, d0, z_now, routed, Vt, Et, Mt,
                   S_out)  # fmt: skip


@numba.njit(parallel=True, **_opts)
def score_update(x0, mean, eps, sigma, u_hi, coef, per_step, const, grid, frame, d0, z_now, routed, Vt, Et, Mt, S, U,
                 inv_temperature, step_size, w):  # fmt: skip
    """Stages 1 and 2 for every mode row, one row after the other on each of numba's threads (as
    ``score``): its samples' costs into S (score_mode), then eq. 4 and 3 (_update_mode): U updated in
    place, ``w`` (K, N) the normalised weights. A row's update needs its own costs only, so both run in
    one pass while the row's noise is still in the cache."""
    for k in numba.prange(eps.shape[1]):
        score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, grid, frame, d0, z_now, routed, Vt, Et, Mt, S)
        _update_mode(k, U, mean, eps, S, sigma, u_hi, inv_temperature, step_size, w)


@numba.njit(**_opts)
def _update_mode(k, U, mean, eps, S, sigma, u_hi, inv_temperature, step_size, w):
    """Eq. 4 and 3 for mode row k: w_n = exp(-(S_n - min S) / lambda) / sum, U += eta (sum_n w_n u_n -
    mean), on the clipped samples u_n (drawn again from eps, as stage 1 drew them)."""
    H, N = eps.shape[2], eps.shape[3]
    s_min = S[k, 0]
    for n in range(N):
        s_min = min(s_min, S[k, n])
    z = 0.0
    for n in range(N):
        # exp(-x) for x >= 60 (< 1e-26 of the best sample's weight of 1) is taken as 0: float32 sums
        # cannot see it, and the subnormal weights it would give make each product ~100x slower
        x = (S[k, n] - s_min) * inv_temperature
        e = math.exp(-min(x, _W_CUT)) * f32(x < _W_CUT)
        w[k, n] = e
        z += e
    inv_z = f32(1.0 / z)
    for n in range(N):
        w[k, n] *= inv_z
    wk = w[k]
    for h in range(H):
        m = (mean[0, k, h], mean[1, k, h], mean[2, k, h], mean[3, k, h])
        e0, e1, e2, e3 = eps[0, k, h], eps[1, k, h], eps[2, k, h], eps[3, k, h]
        a0 = a1 = a2 = a3 = f32(0.0)
        for n in range(N):
            ax, ay, az, ar = sample_controls(e0[n], e1[n], e2[n], e3[n], m, sigma, u_hi, n)
            a0 += wk[n] * ax
            a1 += wk[n] * ay
            a2 += wk[n] * az
            a3 += wk[n] * ar
        U[0, k, h] += step_size * (a0 - m[0])
        U[1, k, h] += step_size * (a1 - m[1])
        U[2, k, h] += step_size * (a2 - m[2])
        U[3, k, h] += step_size * (a3 - m[3])


@numba.njit(cache=True, error_model="numpy")
def esdf_distance64(px, py, pz, grid, origin, inv_voxel, hi):
    """Esdf.query_planar_np for one point: float64 lerps of the float32 grid."""
    ix = min(max((px - origin[0]) * inv_voxel, 0.0), hi[0])
    iy = min(max((py - origin[1]) * inv_voxel, 0.0), hi[1])
    iz = min(max((pz - origin[2]) * inv_voxel, 0.0), hi[2])
    i, j, k = int(ix), int(iy), int(iz)
    fx, fy, fz = ix - i, iy - j, iz - k
    c00 = grid[i, j, k] * (1 - fx) + grid[i + 1, j, k] * fx
    c01 = grid[i, j, k + 1] * (1 - fx) + grid[i + 1, j, k + 1] * fx
    c10 = grid[i, j + 1, k] * (1 - fx) + grid[i + 1, j + 1, k] * fx
    c11 = grid[i, j + 1, k + 1] * (1 - fx) + grid[i + 1, j + 1, k + 1] * fx
    c0 = c00 * (1 - fy) + c10 * fy
    c1 = c01 * (1 - fy) + c11 * fy
    return c0 * (1 - fz) + c1 * fz


@numba.njit(cache=True, error_model="numpy", nogil=True)
def optimal(U, bias, u_hi, x0, dt, grid, origin, inv_voxel, hi, radius, d0, clearance, states, min_gap, feasible):
    """Stage 3: each mode's optimal trajectory (its clipped mean rolled out, float64) into states
    (K, H+1, 7), its smallest hull gap and its feasibility (MppiEnsemble._optimal)."""
    K, H = U.shape[1], U.shape[2]
    p, v = np.empty(3), np.empty(3)
    for k in range(K):
        p[:] = x0[0:3]
        v[:] = x0[3:6]
        yaw = x0[6]
        states[k, 0, :] = x0
        d_prev, gap_min, crossing = d0, np.inf, False
        for h in range(H):
            step2 = 0.0
            for c in range(3):
                a = min(max(float(U[c, k, h]) + float(bias[c, k, h]), -u_hi[c]), u_hi[c])
                dp = dt * v[c] + 0.5 * dt * dt * a
                p[c] += dp
                v[c] += dt * a
                step2 += dp * dp
            yaw += dt * min(max(float(U[3, k, h]) + float(bias[3, k, h]), -u_hi[3]), u_hi[3])
            states[k, h + 1, 0:3] = p
            states[k, h + 1, 3:6] = v
            states[k, h + 1, 6] = yaw
            d = esdf_distance64(p[0], p[1], p[2], grid, origin, inv_voxel, hi)
            gap_min = min(gap_min, d - radius)
            crossing = crossing or d < radius or d_prev + d < math.sqrt(step2)
            d_prev = d
        min_gap[k] = gap_min
        feasible[k] = gap_min >= clearance and not crossing


_keep_smoothed = numba.njit(cache=True, error_model="numpy")(keep_smoothed)  # the one rule, compiled


@numba.njit(cache=True, error_model="numpy", nogil=True)
def finish(U, bias, smooth_T, u_hi, x0, dt, grid, origin, inv_voxel, hi, radius, d0, clearance, margin, routed, V,
           shape, voxel, goal, states, min_gap, feasible, to_go, progress):  # fmt: skip
    """Stage 3 and what follows the update, in one call: each mode's optimal trajectory (``optimal``);
    with a smoother (``smooth_T`` (H, H), planning/smoothing: U' = (U + bias) S^T - bias, in float32),
    the smoothed nominal's, and the rows keep_smoothed refuses get the update's own sequence and plan
    back (smoothing.raw_rows_back); then each mode's cost-to-go at the planned-from state and its gain
    along its optimal trajectory (MppiEnsemble._progress): the route's (route_values) or, not routed,
    the distance to the goal. ``smooth_T`` with no rows: no smoothing."""
    optimal(U, bias, u_hi, x0, dt, grid, origin, inv_voxel, hi, radius, d0, clearance, states, min_gap, feasible)
    K, H = U.shape[1], U.shape[2]
    if smooth_T.shape[0] > 0:
        raw_U, raw_states, raw_gap, raw_feasible = U.copy(), states.copy(), min_gap.copy(), feasible.copy()
        flown = np.empty(H, f32)
        for c in range(4):
            for k in range(K):
                for j in range(H):
                    flown[j] = raw_U[c, k, j] + bias[c, k, j]
                for t in range(H):
                    acc = f32(0.0)
                    for j in range(H):
                        acc += flown[j] * smooth_T[j, t]
                    U[c, k, t] = acc - bias[c, k, t]
        optimal(U, bias, u_hi, x0, dt, grid, origin, inv_voxel, hi, radius, d0, clearance, states, min_gap, feasible)
        keep = _keep_smoothed(min_gap, feasible, raw_gap, raw_feasible, margin)
        for k in range(K):
            if not keep[k]:
                U[:, k, :] = raw_U[:, k, :]
                states[k] = raw_states[k]
                min_gap[k], feasible[k] = raw_gap[k], raw_feasible[k]
    if routed:
        v = np.empty((K, 2))
        route_values(V, shape, origin, voxel, states, v)
        for k in range(K):
            to_go[k], progress[k] = v[k, 0], v[k, 0] - v[k, 1]
    else:
        last = states.shape[1] - 1
        for k in range(K):
            a = b = 0.0
            for c in range(3):
                a += (states[k, 0, c] - goal[c]) ** 2
                b += (states[k, last, c] - goal[c]) ** 2
            to_go[k], progress[k] = math.sqrt(a), math.sqrt(a) - math.sqrt(b)


@numba.njit(**_opts)
def score_terms(p, v, yaw, u, d, step_len, d0, z_now, coef, per_step, const, grid, frame, routed, Vt, Et, Mt, out):
    """For tests: every term of terms.py on given states (the reference's layout: p, v (3, K, N, H),
    yaw, d, step_len (K, N, H), u (4, K, N, H)) into out (14, K, N, H): nav (with the terminal term),
    collision, control, guide (lifted, before the fade), ||e_lat||^2, hug, clearance reward, altitude,
    v_goal, soft margin, fade, e_lat, v_long, J_nav's distance."""
    K, N, H = yaw.shape
    dt = const[T.C_DT]
    radius = const[T.C_RADIUS]
    cst = terms.const_tuple(const)
    for k in range(K):
        c = terms.coef_row(coef, k)
        kr = k if routed else 0
        for n in range(N):
            crashed = f32(0.0)
            d_prev = d0
            for h in range(H):
                x, y, z = p[0, k, n, h], p[1, k, n, h], p[2, k, n, h]
                wx, wy, wz = v[0, k, n, h], v[1, k, n, h], v[2, k, n, h]
                dd = d[k, n, h]
                gap = dd - radius
                t = f32(h + 1) * dt
                if routed:
                    q = terms.route_frame(x, y, z, grid, Vt[kr], Et[kr], Mt[kr], frame, cst)[1:]
                else:
                    q = terms.line_frame(x, y, z, cst)
                dist, e0, z_axis, lx, ly, gx, gy, gz, inv_g, dist_h = q
                e_lat = e0 + c[T.E_SHIFT]
                v_long = wx * lx + wy * ly
                speed = math.sqrt(wx * wx + wy * wy + wz * wz)
                phi = terms.fade(dist_h, cst)
                hull = terms.contact_radius(radius, speed, cst)
                crashed = max(crashed, f32(terms.contact(d_prev, dd, step_len[k, n, h], hull)))
                d_prev = dd
                v_goal = terms.goal_speed(wx, wy, wz, gx, gy, gz, inv_g)
                e_axis_sq = terms.axis_deviation_sq(z, e0, z_axis)
                terminal = cst[T.C_W_TERMINAL] * dist if h == H - 1 else f32(0.0)
                out[0, k, n, h] = terms.nav_cost(dist, speed, c[T.V_MAX], yaw[k, n, h], phi, cst) + terminal
                out[1, k, n, h] = terms.collision_cost(crashed, gap, c[T.W_MARGIN], cst)
                out[2, k, n, h] = terms.control_cost(u[0, k, n, h], u[1, k, n, h], u[2, k, n, h], u[3, k, n, h], cst)
                step_w = (per_step[k, 0, h], per_step[k, 1, h], per_step[k, 2, h])
                out[3, k, n, h] = terms.guide_cost(
                    step_w, z, dd, gap, e_lat, e_axis_sq, v_long, speed, v_goal, z_axis, dist_h, t, z_now, c, cst
                )
                out[4, k, n, h] = e_axis_sq
                out[5, k, n, h] = terms.hug_cost(e_lat, c[T.W_TRK], c[T.HUG_REF], c[T.WRONG_WAY], c[T.W_BARR])
                out[6, k, n, h] = terms.clearance_reward(dd, c[T.W_CLR], c[T.D_MAX])
                z_cruise = z_axis if c[T.Z_FROM_ROUTE] > f32(0.5) else c[T.Z_CRUISE]
                z_ref = terms.high_fly_reference(
                    z_now, z_cruise, cst[T.C_GOAL_Z], dist_h, t, c[T.Z_RAMP_S], c[T.DESCEND_R]
                )
                out[7, k, n, h] = terms.altitude_cost(z, z_ref, c[T.W_Z])
                out[8, k, n, h] = v_goal
                out[9, k, n, h] = terms.soft_margin(gap, c[T.W_SOFT], c[T.EPS_LOOSE])
                out[10, k, n, h], out[11, k, n, h], out[12, k, n, h], out[13, k, n, h] = phi, e_lat, v_long, dist


@numba.njit(cache=True, error_model="numpy", nogil=True)
def route_bias(frames, origin, voxel, p, bias_mission, decay, out):
    """eq. 11's mu_bias of every mode in its route's frame at the drone's position p, decayed over the
    horizon, into out (4, K, H) (MppiEnsemble._route_bias: the route frame's tangent, bilinear in
    float64, as RouteFields.frames_np). frames (K, nx, ny, C) float32, bias_mission (K, 4)."""
    K, nx, ny = frames.shape[0], frames.shape[1], frames.shape[2]
    ix = min(max((p[0] - origin[0]) / voxel, 0.0), nx - 1 - 1e-6)
    iy = min(max((p[1] - origin[1]) / voxel, 0.0), ny - 1 - 1e-6)
    i, j = int(ix), int(iy)
    tx, ty = ix - i, iy - j
    for k in range(K):
        h2 = np.empty(2)
        for c in range(2):
            a = float(frames[k, i, j, 2 + c]) * (1 - ty) + float(frames[k, i, j + 1, 2 + c]) * ty
            b = float(frames[k, i + 1, j, 2 + c]) * (1 - ty) + float(frames[k, i + 1, j + 1, 2 + c]) * ty
            h2[c] = a * (1 - tx) + b * tx
        n = max(math.hypot(h2[0], h2[1]), 1e-9)
        hx, hy = h2[0] / n, h2[1] / n
        bl, bt, bz, br = bias_mission[k, 0], bias_mission[k, 1], bias_mission[k, 2], bias_mission[k, 3]
        world = (bl * hx - bt * hy, bl * hy + bt * hx, bz, br)
        for h in range(decay.shape[0]):
            for c in range(4):
                out[c, k, h] = world[c] * decay[h]


@numba.njit(cache=True, error_model="numpy", nogil=True)
def route_values(V, shape, origin, voxel, states, out):
    """Each mode's cost-to-go at the first and last state of its optimal trajectory, into out (K, 2)
    (MppiEnsemble._progress, as RouteFields.values_np: trilinear in float64). V is tables.route_tables'
    (K, padded grid) float32, shape the unpadded grid's (nx, ny, nz)."""
    K, last = states.shape[0], states.shape[1] - 1
    sy, sx = shape[2] + 1, (shape[1] + 1) * (shape[2] + 1)  # the padded grid's strides
    for k in range(K):
        idx = np.empty(3)
        for col in range(2):
            s = 0 if col == 0 else last
            for c in range(3):
                idx[c] = min(max((states[k, s, c] - origin[c]) / voxel, 0.0), shape[c] - 1 - 1e-6)
            i, j, m = int(idx[0]), int(idx[1]), int(idx[2])
            fx, fy, fz = idx[0] - i, idx[1] - j, idx[2] - m
            acc = 0.0
            for dx in range(2):
                for dy in range(2):
                    for dz in range(2):
                        w = (fx if dx else 1 - fx) * (fy if dy else 1 - fy) * (fz if dz else 1 - fz)
                        acc = acc + w * float(V[k, (i + dx) * sx + (j + dy) * sy + m + dz])
            out[k, col] = acc
