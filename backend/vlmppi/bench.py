"""Benchmarks measured in one run: the batched ensemble at the paper's size and a large size, the same
paper-size work as six separate planners, and a headless flight's wall time per sim second."""

from __future__ import annotations

import statistics
import time

import numpy as np
import torch

from .config import Settings
from .modes import MODES
from .planning.ensemble import MppiEnsemble
from .world.scene import load_scene


def _time_steps(planners: list[MppiEnsemble], x: np.ndarray, iterations: int, warmup: int = 20) -> list[float]:
    out = []
    for i in range(iterations + warmup):
        t0 = time.perf_counter()
        for pl in planners:
            pl.step(x, now_s=i * 0.05)
        if i >= warmup:
            out.append((time.perf_counter() - t0) * 1e3)
    return out


def run_bench(iterations: int = 200, scene_name: str = "apartment", flight: bool = True) -> dict:
    from .runtime.flight import fly_mode, world_for

    settings = Settings()
    scene = load_scene(scene_name, settings.world.scenes_dir)
    esdf = world_for(scene, settings)
    x = np.concatenate([scene.mission.start, [0.0, 0.0, 0.0, 0.0]])
    r = settings.vehicle.radius_m
    K = len(MODES)

    def ens(n, h, modes=None):
        return MppiEnsemble(
            settings.planning, settings.modes, esdf, scene.mission, r, modes=modes, num_samples=n, horizon=h
        )

    N, H = settings.planning.num_samples, settings.planning.horizon
    routed = ens(N, H)
    # the same step without the modes' routes (J_nav and the guides on the straight start-goal line, as
    # before planning/routes.py), step for step alternating with it so a busy machine slows both alike
    settings.planning.routes.enabled = False
    line = ens(N, H)
    settings.planning.routes.enabled = True
    paper, straight = [], []
    for i in range(iterations + 20):
        for pl, out in ((routed, paper), (line, straight)):
            t0 = time.perf_counter()
            pl.step(x, now_s=i * 0.05)
            if i >= 20:
                out.append((time.perf_counter() - t0) * 1e3)
    separate = _time_steps([ens(N, H, modes=[k]) for k in range(K)], x, iterations)
    large = _time_steps([ens(1024, 64)], x, max(30, iterations // 4), warmup=5)
    med = statistics.median
    res = {
        "paper_size": {
            "shape": [K, N, H],
            "median_ms": round(med(paper), 3),
            "p90_ms": round(float(np.percentile(paper, 90)), 3),
            "min_ms": round(min(paper), 3),
            "state_steps_per_s": round(K * N * H / (med(paper) / 1e3)),
        },
        "large": {
            "shape": [K, 1024, 64],
            "median_ms": round(med(large), 3),
            "state_steps_per_s": round(K * 1024 * 64 / (med(large) / 1e3)),
        },
        "straight_line": {"median_ms": round(med(straight), 3), "min_ms": round(min(straight), 3)},
        "routes_over_straight_line": round(med(paper) / med(straight), 3),
        # the fastest step of each is what a busy machine disturbs least
        "routes_over_straight_line_min": round(min(paper) / min(straight), 3),
        "separate": {"median_ms": round(med(separate), 3)},
        "separate_over_batched": round(med(separate) / med(paper), 2),
        "torch_threads": torch.get_num_threads(),
        "device": settings.planning.device,
    }
    if flight:
        t0 = time.perf_counter()
        f = fly_mode(settings, scene, 1, seed=0, esdf=esdf)  # safe_center: the longest of the modes
        wall = time.perf_counter() - t0
        sim = f.summary["time_s"]
        res["flight"] = {
            "mode": "safe_center",
            "sim_s": sim,
            "wall_s": round(wall, 3),
            "realtime_factor": round(sim / wall, 2),
            "wall_s_per_15s_sim": round(15.0 * wall / sim, 3),
        }
    return res
