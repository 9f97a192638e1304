"""The fused step's stage 1 (rollout + every cost term for all K x N samples) in each candidate
compiler, timed back to back in one process on the same samples, and checked against each other.

    python benchmarks/kernel_compare.py [--samples 128] [--horizon 32] [--iterations 200]

- numba: planning/fused/kernel.py, what vlmppi ships (the whole step: `fused_step_ms`).
- warp: the same kernel ported to NVIDIA Warp (one thread per sample, its horizon in a loop; Warp runs
  CPU kernels serially, compiled by the LLVM/Clang inside its wheel).
- torch eager: MppiEnsemble._score, the reference (the whole step: `reference_step_ms`).
- torch inductor: torch.compile of the same _score (inductor generates C++ and needs a C++ compiler
  on the machine at run time).
A C++ extension is not measured: it needs a compiler on the user's machine (or a wheel per platform
and torch version), which the issue rules out.
Prints one JSON object: median microseconds of each, and the largest relative difference of its
costs S from numba's (the same samples in all).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

import warp as wp

f32 = np.float32


@wp.func
def wp_pos(x: float):
    return wp.max(x, 0.0)


@wp.func
def wp_esdf(px: float, py: float, pz: float, grid: wp.array(dtype=float), frame: wp.array(dtype=float)):
    ix = wp.min(wp.max((px - frame[0]) * frame[3], 0.0), frame[4])
    iy = wp.min(wp.max((py - frame[1]) * frame[3], 0.0), frame[5])
    iz = wp.min(wp.max((pz - frame[2]) * frame[3], 0.0), frame[6])
    i = int(ix)
    j = int(iy)
    k = int(iz)
    fx = ix - float(i)
    fy = iy - float(j)
    fz = iz - float(k)
    sx = int(frame[7])
    sy = int(frame[8])
    r = i * sx + j * sy + k
    x00 = grid[r] + fx * (grid[r + sx] - grid[r])
    x01 = grid[r + 1] + fx * (grid[r + sx + 1] - grid[r + 1])
    x10 = grid[r + sy] + fx * (grid[r + sx + sy] - grid[r + sy])
    x11 = grid[r + sy + 1] + fx * (grid[r + sx + sy + 1] - grid[r + sy + 1])
    y0 = x00 + fy * (x10 - x00)
    y1 = x01 + fy * (x11 - x01)
    return y0 + fz * (y1 - y0)


@wp.kernel
def wp_score(
    x0: wp.array(dtype=float),
    mean: wp.array3d(dtype=float),
    eps: wp.array4d(dtype=float),
    sigma: wp.array(dtype=float),
    u_hi: wp.array(dtype=float),
    coef: wp.array2d(dtype=float),
    per_step: wp.array3d(dtype=float),
    c: wp.array(dtype=float),
    grid: wp.array(dtype=float),
    frame: wp.array(dtype=float),
    d0: float,
    z_now: float,
    H: int,
    S_out: wp.array2d(dtype=float),
):
    k, n = wp.tid()
    dt = c[14]
    px = x0[0]
    py = x0[1]
    pz = x0[2]
    vx = x0[3]
    vy = x0[4]
    vz = x0[5]
    yaw = x0[6]
    d_prev = d0
    crashed = float(0.0)  # noqa: UP018  (warp: a variable a loop may change, not a constant)
    S = float(0.0)  # noqa: UP018
    noisy = float(0.0)  # noqa: UP018
    if n > 0:
        noisy = 1.0
    radius = c[8]
    for h in range(H):
        ax = wp.clamp(mean[0, k, h] + noisy * sigma[0] * eps[0, k, n, h], -u_hi[0], u_hi[0])
        ay = wp.clamp(mean[1, k, h] + noisy * sigma[1] * eps[1, k, n, h], -u_hi[1], u_hi[1])
        az = wp.clamp(mean[2, k, h] + noisy * sigma[2] * eps[2, k, n, h], -u_hi[2], u_hi[2])
        ar = wp.clamp(mean[3, k, h] + noisy * sigma[3] * eps[3, k, n, h], -u_hi[3], u_hi[3])
        dpx = dt * vx + 0.5 * dt * dt * ax
        dpy = dt * vy + 0.5 * dt * dt * ay
        dpz = dt * vz + 0.5 * dt * dt * az
        px = px + dpx
        py = py + dpy
        pz = pz + dpz
        vx = vx + dt * ax
        vy = vy + dt * ay
        vz = vz + dt * az
        yaw = yaw + dt * ar
        d = wp_esdf(px, py, pz, grid, frame)
        gap = d - radius
        rx = px - c[15]
        ry = py - c[16]
        e_lat = rx * c[21] + ry * c[22]
        progress = rx * c[23] + ry * c[24]
        v_long = vx * c[23] + vy * c[24]
        gx = c[18] - px
        gy = c[19] - py
        gz = c[20] - pz
        dist_h = wp.sqrt(gx * gx + gy * gy)
        dist = wp.sqrt(dist_h * dist_h + gz * gz)
        speed = wp.sqrt(vx * vx + vy * vy + vz * vz)
        phi = wp.min(dist_h * c[5], 1.0)
        step_len = wp.sqrt(dpx * dpx + dpy * dpy + dpz * dpz)
        if d_prev + d < step_len or d < radius:
            crashed = 1.0
        d_prev = d
        over = wp_pos(speed - coef[k, 14])
        J = c[0] * dist + c[2] * over * over + c[3] * (1.0 - wp.cos(yaw - c[27]))
        J = J + c[4] * speed * speed * (1.0 - phi)
        if h == H - 1:
            J = J + c[1] * dist
        short = wp_pos(c[7] - gap)
        J = J + c[6] * crashed + coef[k, 15] * short * short
        J = J + c[9] * ax * ax + c[10] * ay * ay + c[11] * az * az + c[12] * ar * ar
        t = float(h + 1) * dt
        g = per_step[k, 2, h] + per_step[k, 0, h] * v_long + per_step[k, 1, h] * speed
        s_line = wp.clamp(progress * c[25], 0.0, 1.0)
        dz = pz - c[17] - s_line * c[26]
        g = g + coef[k, 0] * (e_lat * e_lat + dz * dz)
        err = e_lat - coef[k, 2]
        wrong = wp_pos(coef[k, 3] * e_lat)
        g = g + coef[k, 1] * err * err + coef[k, 4] * wrong * wrong
        g = g - coef[k, 5] * wp.min(d, coef[k, 6])
        if coef[k, 7] != 0.0:
            s_d = 1.0
            if coef[k, 10] > 0.0:
                s_d = wp.clamp(dist_h / coef[k, 10], 0.0, 1.0)
            z_target = c[20] + (coef[k, 8] - c[20]) * s_d
            z_ref = z_now + (z_target - z_now) * wp.min(t / coef[k, 9], 1.0)
            g = g + coef[k, 7] * (pz - z_ref) * (pz - z_ref)
        if coef[k, 11] != 0.0:
            g = g - coef[k, 11] * (vx * gx + vy * gy + vz * gz) / wp.max(dist, 1e-6)
        soft = wp_pos(coef[k, 13] - gap)
        g = g + coef[k, 12] * soft * soft
        S = S + J + c[13] * phi * g
    S_out[k, n] = S


def _median_us(fn, iterations: int) -> float:
    for _ in range(10):
        fn()
    times = []
    for _ in range(iterations):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e6)
    return statistics.median(times)


def main() -> None:
    import torch

    from vlmppi.config import Settings
    from vlmppi.planning.ensemble import MppiEnsemble
    from vlmppi.planning.fused import kernel
    from vlmppi.planning.fused.planner import FusedEnsemble
    from vlmppi.runtime.flight import world_for
    from vlmppi.world import load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=128)
    ap.add_argument("--horizon", type=int, default=32)
    ap.add_argument("--iterations", type=int, default=200)
    args = ap.parse_args()
    torch.set_num_threads(1)
    s = Settings()
    s.planning.routes.enabled = False  # the Warp port is of the straight-line step (before planning/routes.py)
    scene = load_scene("apartment", s.world.scenes_dir)
    esdf = world_for(scene, s)
    r = s.vehicle.radius_m
    kw = dict(num_samples=args.samples, horizon=args.horizon)
    fu = FusedEnsemble(s.planning, s.modes, esdf, scene.mission, r, **kw)
    ref = MppiEnsemble(s.planning, s.modes, esdf, scene.mission, r, **kw)
    x = np.concatenate([scene.mission.start, [0.3, 0.1, 0.0, 0.2]])
    for i in range(5):  # a warmed-up nominal, shared by all below
        fu.step(x, now_s=0.05 * i)
    ref.U = torch.from_numpy(fu.U.copy())
    eps = fu.draw_noise().copy()  # (4, K, H, N), the fused layout
    eps_ref = np.ascontiguousarray(eps.transpose(0, 1, 3, 2))  # (4, K, N, H), the reference's
    mean = (fu.U + fu.bias).astype(f32)
    d0, z_now = f32(esdf.distance_at(x[0:3])), f32(x[2])
    K, N, H = fu.K, fu.N, fu.H
    out: dict = {"shape": [K, N, H]}

    S_nb = np.empty((K, N), f32)
    nb_args = (x.astype(f32), mean, eps, fu.sigma, fu.u_hi, fu.coef, fu.per_step, fu.const, fu._cells, fu._frame)
    nb_args = (*nb_args, d0, z_now, False, *fu._no_routes, S_nb)
    numba.set_num_threads(1)  # one thread, as torch and Warp here
    out["numba_us"] = round(_median_us(lambda: kernel.score(*nb_args), args.iterations), 1)

    wp.init()
    dev = "cpu"
    wa = [
        wp.array(x.astype(f32), dtype=float, device=dev),
        wp.array(mean, dtype=float, device=dev),
        wp.array(eps_ref, dtype=float, device=dev),
        wp.array(fu.sigma, dtype=float, device=dev),
        wp.array(fu.u_hi, dtype=float, device=dev),
        wp.array(fu.coef, dtype=float, device=dev),
        wp.array(fu.per_step, dtype=float, device=dev),
        wp.array(fu.const, dtype=float, device=dev),
        wp.array(fu._cells, dtype=float, device=dev),
        wp.array(fu._frame, dtype=float, device=dev),
        float(d0),
        float(z_now),
        H,
    ]
    S_wp = wp.zeros((K, N), dtype=float, device=dev)
    t0 = time.perf_counter()
    wp.launch(wp_score, dim=(K, N), inputs=wa, outputs=[S_wp], device=dev)
    wp.synchronize()
    out["warp_first_launch_s"] = round(time.perf_counter() - t0, 2)

    def warp_run():
        wp.launch(wp_score, dim=(K, N), inputs=wa, outputs=[S_wp], device=dev)
        wp.synchronize()

    out["warp_us"] = round(_median_us(warp_run, args.iterations), 1)

    x0 = torch.as_tensor(x.astype(f32))
    ref._d0 = float(d0)
    teps = torch.from_numpy(eps_ref)
    u_t = torch.minimum(torch.maximum(torch.from_numpy(mean)[:, :, None] + teps * ref.sigma, ref.u_lo), ref.u_hi)
    u_t[:, :, 0] = torch.minimum(torch.maximum(torch.from_numpy(mean), ref.u_lo[:, :, 0]), ref.u_hi[:, :, 0])
    with torch.inference_mode():
        S_eager = ref._score(x0, u_t, float(z_now)).numpy()
        out["torch_eager_us"] = round(_median_us(lambda: ref._score(x0, u_t, float(z_now)), args.iterations), 1)
    try:
        compiled = torch.compile(ref._score, dynamic=False)
        t0 = time.perf_counter()
        with torch.inference_mode():
            S_ind = compiled(x0, u_t, float(z_now)).numpy()
            out["inductor_compile_s"] = round(time.perf_counter() - t0, 1)
            out["torch_inductor_us"] = round(_median_us(lambda: compiled(x0, u_t, float(z_now)), args.iterations), 1)
        out["torch_inductor_rel_diff"] = float(np.abs(S_ind - S_nb).max() / np.abs(S_nb).max())
    except Exception as e:  # no C++ compiler, or a graph inductor cannot take
        out["torch_inductor_error"] = f"{type(e).__name__}: {e}".splitlines()[0][:200]
    out["warp_rel_diff"] = float(np.abs(S_wp.numpy() - S_nb).max() / np.abs(S_nb).max())
    out["torch_eager_rel_diff"] = float(np.abs(S_eager - S_nb).max() / np.abs(S_nb).max())
    # the whole step, each backend, for scale
    out["fused_step_us"] = round(_median_us(lambda: fu.step(x), args.iterations), 1)
    out["reference_step_us"] = round(_median_us(lambda: ref.step(x), args.iterations), 1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
