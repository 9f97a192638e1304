"""The fused step compiled for 256-bit and for 512-bit vectors, measured in alternating processes.

LLVM tunes Intel's server cores for 256-bit vectors (``prefer-256-bit``: AVX-512 cost clock speed on
Skylake-X); vlmppi compiles its kernels for 512-bit ones where the CPU has AVX-512
(planning/fused/__init__.vector_features). This script measures both on this machine: each round starts
one process per width (the width is fixed per process, when numba builds its target machine) that
times the fused step at 6x128x32 and 6x1024x64 and the noise alone on one thread, and prints the medians
and the ratios 256 / 512. The first round of each width may compile the kernels (about 15 s, once).

    python benchmarks/vector_width.py [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

from vlmppi.planning.fused import host_features

_CHILD = r"""
import json, statistics, time
import numpy as np
from vlmppi.config import Settings
from vlmppi.planning.backend import make_ensemble
from vlmppi.runtime.flight import world_for
from vlmppi.world.scene import load_scene
import numba

s = Settings()
scene = load_scene("apartment", s.world.scenes_dir)
esdf = world_for(scene, s)
x = np.concatenate([scene.mission.start, [0.0, 0.0, 0.0, 0.0]])
out = {"features": numba.config.CPU_FEATURES or "numba's default"}
for name, (n, h, iters) in {"paper_size": (128, 32, 300), "large": (1024, 64, 40)}.items():
    pl = make_ensemble(s.planning, s.modes, esdf, scene.mission, s.vehicle.radius_m, num_samples=n, horizon=h)
    assert pl.backend == "fused", pl.backend
    step, noise = [], []
    for i in range(iters + 10):
        t0 = time.perf_counter()
        pl.step(x, now_s=i * 0.05)
        t1 = time.perf_counter()
        pl.draw_noise()
        t2 = time.perf_counter()
        if i >= 10:
            step.append((t1 - t0) * 1e3)
            noise.append((t2 - t1) * 1e3)
    out[name] = {"step_ms": statistics.median(step), "noise_ms": statistics.median(noise)}
print(json.dumps(out))
"""


def run(width: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    env.pop("NUMBA_CPU_FEATURES", None)
    if width == 256:  # numba's default: the host's features as LLVM reports them
        env["NUMBA_CPU_FEATURES"] = host_features()
    done = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    if "+avx512f" not in (host_features() or "").split(","):
        sys.exit("this CPU has no AVX-512: vlmppi keeps numba's default vectors here, nothing to compare")
    runs: dict[int, list[dict]] = {256: [], 512: []}
    for r in range(args.rounds):
        for width in (256, 512):
            res = run(width)
            runs[width].append(res)
            figures = ", ".join(f"{k} step {v['step_ms']:.3f} ms noise {v['noise_ms']:.3f} ms"
                                for k, v in res.items() if k != "features")  # fmt: skip
            print(f"round {r + 1}, {width}-bit: {figures}", flush=True)
    summary = {}
    for size in ("paper_size", "large"):
        for figure in ("step_ms", "noise_ms"):
            a = statistics.median(x[size][figure] for x in runs[256])
            b = statistics.median(x[size][figure] for x in runs[512])
            summary[f"{size}.{figure}"] = {"256": round(a, 3), "512": round(b, 3), "256_over_512": round(a / b, 2)}
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
