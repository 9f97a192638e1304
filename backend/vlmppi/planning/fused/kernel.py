"""The fused planner step: one compiled kernel per stage over all K x N samples.

Stage 1 (``score``): per mode row and sample, step through the horizon: clip the sampled controls,
roll the dynamics forward (the exact constant-acceleration step of dynamics.rollout), look up the
ESDF, and add every cost term of terms.py into each sample's S. Stage 2 (``update``): Boltzmann
weights (eq. 4) and the weighted update of the nominal sequence (eq. 3). Stage 3 (``optimal``): each
mode's updated mean rolled out in float64 and checked against the ESDF, as MppiEnsemble._optimal.

Layout as the reference's: eps and u are (4, K, N, H). Stage 1 runs one sample at a time through
the horizon with its state in registers (a loop over samples with the state in arrays does not
vectorise: LLVM will not vectorise the ESDF's gathers, and the arrays' aliasing checks are too many).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from . import tables as T
from . import terms

f32 = np.float32
_opts = dict(cache=True, error_model="numpy", fastmath=True)


@numba.njit(**_opts)
def score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, cells, frame, d0, z_now, u_out, S_out):
    """Stage 1 for mode row k: S_out[k, n] = the horizon's sum of J for sample n; the clipped controls
    go to u_out[:, k, n, :]. One sample at a time, its state in registers through the horizon."""
    N, H = eps.shape[2], eps.shape[3]
    dt = const[T.C_DT]
    half_dt2 = f32(0.5) * dt * dt
    radius, guide_w, w_terminal = const[T.C_RADIUS], const[T.C_GUIDE_W], const[T.C_W_TERMINAL]
    v_max, w_margin = coef[k, T.V_MAX], coef[k, T.W_MARGIN]
    for n in range(N):
        px, py, pz, vx, vy, vz, yaw = x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], x0[6]
        d_prev, crashed, S = d0, f32(0.0), f32(0.0)
        for h in range(H):
            # eq. 11: u ~ N(U + gamma^t mu_bias, Sigma), clipped to the limits; sample 0 is the mean
            noisy = f32(n > 0)
            ax = min(max(mean[0, k, h] + noisy * sigma[0] * eps[0, k, n, h], -u_hi[0]), u_hi[0])
            ay = min(max(mean[1, k, h] + noisy * sigma[1] * eps[1, k, n, h], -u_hi[1]), u_hi[1])
            az = min(max(mean[2, k, h] + noisy * sigma[2] * eps[2, k, n, h], -u_hi[2]), u_hi[2])
            ar = min(max(mean[3, k, h] + noisy * sigma[3] * eps[3, k, n, h], -u_hi[3]), u_hi[3])
            u_out[0, k, n, h], u_out[1, k, n, h], u_out[2, k, n, h], u_out[3, k, n, h] = ax, ay, az, ar
            # the exact step under constant acceleration: dp = dt v + dt^2/2 a, then v += dt a
            dpx = dt * vx + half_dt2 * ax
            dpy = dt * vy + half_dt2 * ay
            dpz = dt * vz + half_dt2 * az
            px, py, pz = px + dpx, py + dpy, pz + dpz
            vx, vy, vz = vx + dt * ax, vy + dt * ay, vz + dt * az
            yaw = yaw + dt * ar
            d = terms.esdf_distance(px, py, pz, cells, frame)
            gap = d - radius
            e_lat, progress, v_long, gx, gy, gz, dist_h, dist = terms.guide_frame(px, py, pz, vx, vy, vz, const)
            speed = math.sqrt(vx * vx + vy * vy + vz * vz)
            phi = terms.fade(dist_h, const)
            step_len = math.sqrt(dpx * dpx + dpy * dpy + dpz * dpz)
            # once crashed, crashed to the end of the horizon
            crashed = max(crashed, f32(terms.contact(d_prev, d, step_len, radius)))
            d_prev = d
            J = terms.nav_cost(dist, speed, v_max, yaw, phi, const)
            if h == H - 1:
                J += w_terminal * dist
            J += terms.collision_cost(crashed, gap, w_margin, const)
            J += terms.control_cost(ax, ay, az, ar, const)
            guide = terms.guide_cost(
                k, h, pz, d, gap, e_lat, progress, v_long, speed, (vx, vy, vz), (gx, gy, gz), dist_h, dist,
                f32(h + 1) * dt, z_now, coef, per_step, const,
            )  # fmt: skip
            S += J + guide_w * phi * guide
        S_out[k, n] = S


@numba.njit(**_opts)
def score(x0, mean, eps, sigma, u_hi, coef, per_step, const, cells, frame, d0, z_now, u_out, S_out):
    for k in range(eps.shape[1]):
        score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, cells, frame, d0, z_now, u_out, S_out)


@numba.njit(parallel=True, **_opts)
def score_parallel(x0, mean, eps, sigma, u_hi, coef, per_step, const, cells, frame, d0, z_now, u_out, S_out):
    """``score`` with the mode rows spread over numba's threads (planning.threads > 1)."""
    for k in numba.prange(eps.shape[1]):
        score_mode(k, x0, mean, eps, sigma, u_hi, coef, per_step, const, cells, frame, d0, z_now, u_out, S_out)


@numba.njit(**_opts)
def update(U, mean, u, S, inv_temperature, step_size, w, acc):
    """Eq. 4 and 3 per mode: w_n = exp(-(S_n - min S) / lambda) / sum, U += eta (sum_n w_n u_n - mean)
    (on the clipped samples, as the reference). ``w`` (K, N) receives the normalised weights, ``acc``
    (4, H) is scratch."""
    K, N, H = u.shape[1], u.shape[2], u.shape[3]
    for k in range(K):
        s_min = S[k, 0]
        for n in range(N):
            s_min = min(s_min, S[k, n])
        z = 0.0
        for n in range(N):
            e = math.exp(-(S[k, n] - s_min) * inv_temperature)
            w[k, n] = e
            z += e
        inv_z = f32(1.0 / z)
        acc[:] = 0.0
        for n in range(N):
            wn = w[k, n] * inv_z
            w[k, n] = wn
            for c in range(4):
                for h in range(H):
                    acc[c, h] += wn * u[c, k, n, h]
        for c in range(4):
            for h in range(H):
                U[c, k, h] += step_size * (acc[c, h] - mean[c, k, h])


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


@numba.njit(cache=True, error_model="numpy")
def optimal(U, bias, u_hi, x0, dt, grid, origin, inv_voxel, hi, radius, d0, clearance, states, min_gap, feasible):
    """Stage 3: each mode's optimal trajectory (its clipped mean rolled out, float64) into states
    (K, H+1, 7), its smallest hull gap and its feasibility (MppiEnsemble._optimal)."""
    K, H = U.shape[1], U.shape[2]
    for k in range(K):
        p = x0[0:3].copy()
        v = x0[3:6].copy()
        yaw = x0[6]
        states[k, 0, :] = x0
        d_prev, gap_min, crossing = d0, np.inf, False
        for h in range(H):
            a = np.empty(4)
            for c in range(4):
                a[c] = min(max(float(U[c, k, h]) + float(bias[c, k, h]), -u_hi[c]), u_hi[c])
            step2 = 0.0
            for c in range(3):
                dp = dt * v[c] + 0.5 * dt * dt * a[c]
                p[c] += dp
                v[c] += dt * a[c]
                step2 += dp * dp
            yaw += dt * a[3]
            states[k, h + 1, 0:3] = p
            states[k, h + 1, 3:6] = v
            states[k, h + 1, 6] = yaw
            d = esdf_distance64(p[0], p[1], p[2], grid, origin, inv_voxel, hi)
            gap_min = min(gap_min, d - radius)
            crossing = crossing or d < radius or d_prev + d < math.sqrt(step2)
            d_prev = d
        min_gap[k] = gap_min
        feasible[k] = gap_min >= clearance and not crossing


@numba.njit(**_opts)
def score_terms(p, v, yaw, u, d, step_len, d0, z_now, coef, per_step, const, out):
    """For tests: every term of terms.py on given states (the reference's layout: p, v (3, K, N, H),
    yaw, d, step_len (K, N, H), u (4, K, N, H)) into out (13, K, N, H): nav (with the terminal term),
    collision, control, guide (lifted, before the fade), ||e_lat||^2, hug, clearance reward, altitude,
    goal speed, soft margin, fade, e_lat, v_long."""
    K, N, H = yaw.shape
    dt = const[T.C_DT]
    radius = const[T.C_RADIUS]
    for k in range(K):
        c = coef[k]
        for n in range(N):
            crashed = f32(0.0)
            d_prev = d0
            for h in range(H):
                x, y, z = p[0, k, n, h], p[1, k, n, h], p[2, k, n, h]
                wx, wy, wz = v[0, k, n, h], v[1, k, n, h], v[2, k, n, h]
                dd = d[k, n, h]
                gap = dd - radius
                t = f32(h + 1) * dt
                e_lat, progress, v_long, gx, gy, gz, dist_h, dist = terms.guide_frame(x, y, z, wx, wy, wz, const)
                speed = math.sqrt(wx * wx + wy * wy + wz * wz)
                phi = terms.fade(dist_h, const)
                crashed = max(crashed, f32(terms.contact(d_prev, dd, step_len[k, n, h], radius)))
                d_prev = dd
                v_goal = terms.goal_speed(wx, wy, wz, gx, gy, gz, dist)
                terminal = const[T.C_W_TERMINAL] * dist if h == H - 1 else f32(0.0)
                out[0, k, n, h] = terms.nav_cost(dist, speed, c[T.V_MAX], yaw[k, n, h], phi, const) + terminal
                out[1, k, n, h] = terms.collision_cost(crashed, gap, c[T.W_MARGIN], const)
                out[2, k, n, h] = terms.control_cost(u[0, k, n, h], u[1, k, n, h], u[2, k, n, h], u[3, k, n, h], const)
                out[3, k, n, h] = terms.guide_cost(
                    k, h, z, dd, gap, e_lat, progress, v_long, speed, (wx, wy, wz), (gx, gy, gz), dist_h, dist, t,
                    z_now, coef, per_step, const,
                )  # fmt: skip
                out[4, k, n, h] = terms.axis_deviation_sq(z, e_lat, progress, const)
                out[5, k, n, h] = terms.hug_cost(e_lat, c[T.W_TRK], c[T.HUG_REF], c[T.WRONG_WAY], c[T.W_BARR])
                out[6, k, n, h] = terms.clearance_reward(dd, c[T.W_CLR], c[T.D_MAX])
                z_ref = terms.high_fly_reference(
                    z_now, c[T.Z_CRUISE], const[T.C_GOAL_Z], dist_h, t, c[T.Z_RAMP_S], c[T.DESCEND_R]
                )
                out[7, k, n, h] = terms.altitude_cost(z, z_ref, c[T.W_Z])
                out[8, k, n, h] = v_goal
                out[9, k, n, h] = terms.soft_margin(gap, c[T.W_SOFT], c[T.EPS_LOOSE])
                out[10, k, n, h], out[11, k, n, h], out[12, k, n, h] = phi, e_lat, v_long
