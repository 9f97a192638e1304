"""Benchmarks measured in one run: the planner step at the paper's size and a large size, with the
default backend (``paper_size``, ``large``: the fused kernel) and the torch reference
(``paper_size_reference``, ``large_reference``) back to back in the same process, the default step on
every core (``paper_size_all_cores``, ``large_all_cores``: planning.threads = the cores, as for a planner
that has the machine to itself; the default of one thread is what concurrent processes share), the same
paper-size work as six separate planners, a headless flight's wall time, and the start-up of a ``fly``."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

import numpy as np

from .config import Settings
from .modes import MODES
from .planning.backend import make_ensemble
from .world.scene import load_scene


def _time_steps(planners: list, x: np.ndarray, iterations: int, warmup: int = 20) -> list[float]:
    out = []
    for i in range(iterations + warmup):
        t0 = time.perf_counter()
        for pl in planners:
            pl.step(x, now_s=i * 0.05)
        if i >= warmup:
            out.append((time.perf_counter() - t0) * 1e3)
    return out


def _figure(times: list[float], shape: list[int], backend: str) -> dict:
    med = statistics.median(times)
    return {
        "shape": shape,
        "backend": backend,
        "median_ms": round(med, 3),
        "p90_ms": round(float(np.percentile(times, 90)), 3),
        "min_ms": round(min(times), 3),  # the fastest step is what a busy machine disturbs least
        "state_steps_per_s": round(int(np.prod(shape)) / (med / 1e3)),
    }


def startup_seconds(scene_name: str = "apartment") -> float:
    """Wall time of a ``vlmppi fly`` that ends at its first planner steps (0.05 s of sim time, no
    record): process start, imports, scene, ESDF from the cache, kernels from their cache, the first
    steps, exit. An upper bound of the time to the first planner step."""
    cmd = [sys.executable, "-m", "vlmppi.cli", "fly", "--scene", scene_name, "--timeout", "0.05", "--no-record"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=os.environ.copy())
    return time.perf_counter() - t0


def run_bench(iterations: int = 200, scene_name: str = "apartment", flight: bool = True, startup: bool = True) -> dict:
    from .runtime.flight import fly_mode, world_for

    settings = Settings()
    scene = load_scene(scene_name, settings.world.scenes_dir)
    esdf = world_for(scene, settings)
    x = np.concatenate([scene.mission.start, [0.0, 0.0, 0.0, 0.0]])
    r = settings.vehicle.radius_m
    K = len(MODES)
    default = settings.planning.backend

    def ens(n, h, modes=None, backend=default, threads=None):
        cfg = settings.planning.model_copy(update={"backend": backend, "threads": threads or settings.planning.threads})
        return make_ensemble(cfg, settings.modes, esdf, scene.mission, r, modes=modes, num_samples=n, horizon=h)

    N, H = settings.planning.num_samples, settings.planning.horizon
    res: dict = {}
    if startup:  # first, while nothing of this process competes for the cores
        res["startup_s"] = round(startup_seconds(scene_name), 3)
    small, big = ens(N, H), ens(1024, 64)
    small_ref, big_ref = ens(N, H, backend="torch"), ens(1024, 64, backend="torch")
    res["paper_size"] = _figure(_time_steps([small], x, iterations), [K, N, H], small.backend)
    res["paper_size_reference"] = _figure(_time_steps([small_ref], x, iterations), [K, N, H], "torch")
    large_iters = max(30, iterations // 4)
    res["large"] = _figure(_time_steps([big], x, large_iters, warmup=5), [K, 1024, 64], big.backend)
    res["large_reference"] = _figure(_time_steps([big_ref], x, large_iters, warmup=5), [K, 1024, 64], "torch")
    cores = os.cpu_count() or 1
    if cores > 1 and settings.planning.threads != cores:  # the default step with the machine to itself
        for name, (n, h), iters, warm in (
            ("paper_size", (N, H), iterations, 20),
            ("large", (1024, 64), large_iters, 5),
        ):
            pl = ens(n, h, threads=cores)
            res[f"{name}_all_cores"] = {
                **_figure(_time_steps([pl], x, iters, warmup=warm), [K, n, h], pl.backend),
                "threads": cores,
            }
    res["fused_speedup"] = {
        "paper_size": round(res["paper_size_reference"]["median_ms"] / res["paper_size"]["median_ms"], 2),
        "large": round(res["large_reference"]["median_ms"] / res["large"]["median_ms"], 2),
    }
    # the default step without the modes' routes (J_nav and the guides on the straight start-goal line),
    # step for step alternating with the routed one so that a busy machine slows both alike
    settings.planning.routes.enabled = False
    line = ens(N, H)
    settings.planning.routes.enabled = True
    routed_t, line_t = [], []
    for i in range(iterations + 20):
        for pl, out in ((small, routed_t), (line, line_t)):
            t0 = time.perf_counter()
            pl.step(x, now_s=i * 0.05)
            if i >= 20:
                out.append((time.perf_counter() - t0) * 1e3)
    med = statistics.median
    res["straight_line"] = {"median_ms": round(med(line_t), 3), "min_ms": round(min(line_t), 3), "backend": default}
    res["routes_over_straight_line"] = round(med(routed_t) / med(line_t), 3)
    res["routes_over_straight_line_min"] = round(min(routed_t) / min(line_t), 3)
    separate = _time_steps([ens(N, H, modes=[k]) for k in range(K)], x, iterations)
    res["separate"] = {"median_ms": round(statistics.median(separate), 3), "backend": default}
    res["separate_over_batched"] = round(statistics.median(separate) / res["paper_size"]["median_ms"], 2)
    res["threads"] = settings.planning.threads
    res["device"] = settings.planning.device
    if default == "fused":  # which vectors the kernels were compiled for (planning/fused/__init__.py)
        import numba

        features = numba.config.CPU_FEATURES or ""
        res["vectors"] = "512-bit" if "-prefer-256-bit" in features.split(",") else "numba's default"
    if flight:
        t0 = time.perf_counter()
        f = fly_mode(settings, scene, 1, seed=0, esdf=esdf)  # safe_center: the longest of the modes
        wall = time.perf_counter() - t0
        sim = f.summary["time_s"]
        res["flight"] = {
            "mode": "safe_center",
            "backend": default,
            "sim_s": sim,
            "wall_s": round(wall, 3),
            "realtime_factor": round(sim / wall, 2),
            "wall_s_per_15s_sim": round(15.0 * wall / sim, 3),
        }
    return res
