"""Two evaluations at once against one alone: do concurrent vlmppi processes share the cores?

    python benchmarks/concurrency_bench.py [--trials 1] [--suite modes] [--scene apartment]

Runs `vlmppi eval` (one worker, no records, a fresh output folder each time so nothing is reused from
a campaign) once alone, then twice started together, and prints each wall time and the ratio of the
slower concurrent run to the run alone. On 2 cores two single-threaded evaluations should each take
about as long as one alone; threads that spin against each other show as a ratio far above 2.
The environment is passed through unchanged except that OMP_NUM_THREADS and friends are removed, so
the program's own thread choices (planning.threads, the CLI's defaults) are what is measured.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _cmd(out: Path, args) -> list[str]:
    return [
        sys.executable, "-m", "vlmppi.cli", "eval", "--suite", args.suite, "--trials", str(args.trials),
        "--workers", "1", "--scene", args.scene, "--out", str(out), "--no-record", "--json",
    ]  # fmt: skip


def _env() -> dict:
    drop = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "VLMPPI_PLANNING__THREADS")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PYTHONPATH"] = str(ROOT / "backend")
    return env


def _run_together(n: int, args, tmp: Path) -> list[float]:
    # a new output folder for every run: a reused one would hand back its finished flights (the campaign)
    outs = [Path(tempfile.mkdtemp(dir=tmp)) for _ in range(n)]
    t0 = time.perf_counter()
    procs = [subprocess.Popen(_cmd(out, args), env=_env(), cwd=ROOT, stdout=subprocess.DEVNULL) for out in outs]
    walls = [0.0] * n
    pending = set(range(n))
    while pending:
        for i in list(pending):
            if procs[i].poll() is not None:
                walls[i] = time.perf_counter() - t0
                pending.discard(i)
                if procs[i].returncode != 0:
                    raise SystemExit(f"eval {i} failed with exit code {procs[i].returncode}")
        time.sleep(0.02)
    return walls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--suite", default="modes", choices=["modes", "language", "all"])
    ap.add_argument("--scene", default="apartment")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        _run_together(1, args, tmp)  # warm the ESDF and kernel caches so both runs below start alike
        alone = _run_together(1, args, tmp)[0]
        together = _run_together(2, args, tmp)
    res = {
        "alone_s": round(alone, 2),
        "together_s": [round(w, 2) for w in together],
        "together_over_alone": round(max(together) / alone, 2),
        "cpus": os.cpu_count(),
    }
    print(json.dumps(res))


if __name__ == "__main__":
    main()
