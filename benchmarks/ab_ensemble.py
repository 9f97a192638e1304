"""The ensemble step of another checkout (A) against this one (B), interleaved in one process: on a shared
machine only the ratio means something.

    git archive main | tar -x -C /tmp/main
    .venv/bin/python benchmarks/ab_ensemble.py /tmp/main

Prints one JSON line: the median step of each at the paper's size (6x128x32) and a large one (6x1024x64)
and B/A. A's package is copied under another name (vlmppi_a) so the two live side by side.
"""

import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))


def load_a(checkout: Path):
    tmp = Path(tempfile.mkdtemp(prefix="vlmppi-a-"))
    shutil.copytree(checkout / "backend" / "vlmppi", tmp / "vlmppi_a")
    sys.path.insert(0, str(tmp))
    import vlmppi_a.config
    import vlmppi_a.planning.ensemble
    import vlmppi_a.runtime.flight
    import vlmppi_a.world.scene

    return vlmppi_a


def planner(pkg, n: int, h: int):
    s = pkg.config.Settings()
    scene = pkg.world.scene.load_scene("apartment", ROOT / "scenes")
    esdf = pkg.runtime.flight.world_for(scene, s)
    ens = pkg.planning.ensemble.MppiEnsemble(
        s.planning, s.modes, esdf, scene.mission, s.vehicle.radius_m, num_samples=n, horizon=h
    )
    return ens, np.concatenate([scene.mission.start, [0.0, 0.0, 0.0, 0.0]])


def main() -> None:
    import vlmppi.config
    import vlmppi.planning.ensemble
    import vlmppi.runtime.flight
    import vlmppi.world.scene

    a_pkg, b_pkg = load_a(Path(sys.argv[1]).resolve()), vlmppi
    out = {}
    for label, (n, h, iters) in {"paper_size": (128, 32, 600), "large": (1024, 64, 60)}.items():
        (a, x), (b, _) = planner(a_pkg, n, h), planner(b_pkg, n, h)
        times = {"a": [], "b": []}
        for i in range(iters + 20):
            order = (("a", a), ("b", b)) if i % 2 else (("b", b), ("a", a))  # alternate who goes first
            for name, ens in order:
                t0 = time.perf_counter()
                ens.step(x, now_s=i * 0.05)
                if i >= 20:
                    times[name].append((time.perf_counter() - t0) * 1e3)
        ma, mb = statistics.median(times["a"]), statistics.median(times["b"])
        out[label] = {"a_ms": round(ma, 3), "b_ms": round(mb, 3), "b_over_a": round(mb / ma, 3)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
