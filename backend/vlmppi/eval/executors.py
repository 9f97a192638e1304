"""Where evaluation flights are flown: this process, local worker processes, or a Ray cluster; and
the campaign folder that makes a run resumable.

A flight is a ``FlightSpec`` (scene, suite, mode, seed, instruction, settings); an executor takes a
list of them, whatever made the list (one scene's suites, many generated rooms), and returns a
``Trial`` or a ``FlightFailure`` for each. Flights are deterministic in their spec (SimClock, seeded
planner, one compute thread each), so every executor gives the same numbers.

Ray (``pip install .[ray]``): each flight is a task with one CPU and one thread (OMP_NUM_THREADS=1);
the scene, its ESDF and the settings are put in the object store once and every task reads them
from there. ``address=None`` starts a local Ray with this machine's cores; otherwise it joins the
cluster at ``address`` (``ray start --head`` prints it; ``auto`` finds a local one).

Campaign: with a folder, each finished flight is written there at once (``flights/<key>.pkl``, the
key a hash of scene geometry, suite, mode, seed, instruction, settings and the program's sources) and
a rerun of the same campaign flies only the flights missing from it; failed flights are not stored,
so a rerun retries them. The pickles are this program's own cache: delete the folder to fly everything again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import multiprocessing
import os
import pickle
import sys
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..modes import MODES

log = logging.getLogger(__name__)
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def process_pool(workers: int) -> ProcessPoolExecutor:
    """Worker processes started fresh (spawn), not forked: a process that has planned already runs GNU
    OpenMP (numba's threading layer for the fused step, torch's), and a fork of it aborts at its first
    parallel loop. Each worker imports vlmppi once (a second or two) and loads the plug-ins its flights'
    settings name (modes.plugins)."""
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


@dataclass
class Trial:
    suite: str  # "modes" | "language"
    mode: str  # the mode flown (modes) or intended (language)
    trial: int
    instruction: str | None
    summary: dict
    track: np.ndarray  # (M, 8): t, x, y, z, vx, vy, vz, yaw
    track_modes: list[str]  # the mode flown at each track sample
    decisions: list[dict]
    scene: str = ""


@dataclass
class FlightSpec:
    suite: str  # "modes": the mode flown by MPPI alone; "language": the instruction given to the selector
    scene: object  # world.scene.Scene
    mode: str
    trial: int  # the seed
    instruction: str | None
    settings_json: str
    record: Path | bool = False

    def key(self) -> str:
        """Same flight, same key: scene geometry and mission, suite, mode, seed, instruction, the
        settings that change a flight (not where records or caches go), and the program's code (a
        changed planner makes other flights)."""
        from ..config import Settings

        s = Settings.model_validate_json(self.settings_json)
        relevant = s.model_dump(mode="json", exclude={"record": True, "world": {"cache_dir", "scenes_dir"}})
        m = self.scene.mission
        blob = json.dumps(
            [
                self.scene.content_hash,
                [float(v) for v in (*m.start, *m.goal)],
                self.suite,
                self.mode,
                self.trial,
                self.instruction,
                relevant,
                code_fingerprint(),
            ],
            sort_keys=True,
        )
        return hashlib.sha256(blob.encode()).hexdigest()[:24]

    @property
    def label(self) -> str:
        return f"{self.scene.name}/{self.suite}/{self.mode}/seed {self.trial}"


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hash of the package's Python sources: campaign entries flown by other code are not reused."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


@dataclass
class FlightFailure:
    spec_label: str
    error: str  # one line: type and message
    detail: str  # the traceback


def fly_spec(spec: FlightSpec, esdf=None) -> Trial:
    """Fly one spec in this process (the ESDF is loaded from the cache when not given)."""
    from ..config import Settings
    from ..runtime.flight import fly_language, fly_mode, track_arrays

    settings = Settings.model_validate_json(spec.settings_json)
    index = [m.key for m in MODES].index(spec.mode)
    if spec.suite == "modes":
        f = fly_mode(settings, spec.scene, index, seed=spec.trial, record=spec.record, esdf=esdf)
    else:
        instructions = [(0.0, spec.instruction)]
        f = fly_language(settings, spec.scene, instructions, seed=spec.trial, record=spec.record, esdf=esdf)
    t, p, v, yaw = track_arrays(f.result)
    return Trial(
        suite=spec.suite,
        mode=spec.mode,
        trial=spec.trial,
        instruction=spec.instruction,
        summary=f.summary,
        track=np.column_stack([t, p, v, yaw]),
        track_modes=[MODES[s.mode].key for s in f.result.track],
        decisions=f.result.decisions,
        scene=spec.scene.name,
    )


def _fly_or_fail(spec: FlightSpec, esdf=None, threads: int = 0) -> Trial | FlightFailure:
    if threads:  # a worker process: one compute thread, so the workers share the cores
        os.environ.update(ONE_THREAD)
        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(threads)
    try:
        return fly_spec(spec, esdf)
    except Exception as e:
        return FlightFailure(spec.label, f"{type(e).__name__}: {e}", traceback.format_exc())


class Campaign:
    """A folder of finished flights, one file each, written as each flight ends."""

    def __init__(self, folder: Path):
        self.dir = Path(folder) / "flights"
        self.dir.mkdir(parents=True, exist_ok=True)

    def load(self, key: str) -> Trial | None:
        path = self.dir / f"{key}.pkl"
        if not path.is_file():
            return None
        try:
            with path.open("rb") as f:
                return pickle.load(f)
        except Exception as e:  # a torn file from a killed run: fly it again
            log.warning("campaign: %s unreadable (%s); flying it again", path.name, e)
            return None

    def store(self, key: str, trial: Trial) -> None:
        tmp = self.dir / f".{key}.tmp"
        with tmp.open("wb") as f:
            pickle.dump(trial, f)
        tmp.replace(self.dir / f"{key}.pkl")


@dataclass
class FlightRun:
    """What an executor returns: one outcome per spec, in spec order, and how many were flown now."""

    outcomes: list  # Trial | FlightFailure
    flown: int
    reused: int

    @property
    def trials(self) -> list[Trial]:
        return [o for o in self.outcomes if isinstance(o, Trial)]

    @property
    def failures(self) -> list[FlightFailure]:
        return [o for o in self.outcomes if isinstance(o, FlightFailure)]


def progress_printer(label: str, total: int, enabled: bool = True) -> Callable[[int, int], None]:
    def tick(done: int, failed: int = 0) -> None:
        if enabled:
            bar = "#" * int(30 * done / max(total, 1))
            end = "\n" if done == total else ""
            extra = f", {failed} failed" if failed else ""
            print(f"\r{label:9s} [{bar:<30s}] {done}/{total} flights{extra}", end=end, file=sys.stderr, flush=True)

    return tick


def run_flights(
    specs: list[FlightSpec],
    executor: str = "local",
    workers: int = 1,
    address: str | None = None,
    campaign: Campaign | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> FlightRun:
    """Fly every spec (those the campaign already holds are read from it) on ``executor``."""
    outcomes: list = [None] * len(specs)
    keys = [s.key() for s in specs] if campaign is not None else [None] * len(specs)
    todo = []
    for i, key in enumerate(keys):
        done = campaign.load(key) if campaign is not None else None
        if done is not None:
            outcomes[i] = done
        else:
            todo.append(i)
    reused = len(specs) - len(todo)
    counts = {"done": reused, "failed": 0}
    tick = progress or (lambda done, failed=0: None)
    tick(counts["done"], 0)

    def finished(i: int, outcome) -> None:
        outcomes[i] = outcome
        if isinstance(outcome, Trial):
            if campaign is not None:
                campaign.store(keys[i], outcome)
        else:
            counts["failed"] += 1
            print(f"\nflight {outcome.spec_label} failed: {outcome.error}", file=sys.stderr, flush=True)
        counts["done"] += 1
        tick(counts["done"], counts["failed"])

    if executor == "ray":
        _run_ray(specs, todo, address, finished)
    elif executor == "local" and workers > 1 and len(todo) > 1:
        with process_pool(workers) as ex:
            futures = {ex.submit(_fly_or_fail, specs[i], None, 1): i for i in todo}
            for fut in as_completed(futures):
                finished(futures[fut], fut.result())
    elif executor == "local":
        for i in todo:
            finished(i, _fly_or_fail(specs[i]))
    else:
        raise ValueError(f"unknown executor {executor!r}; choose local or ray")
    return FlightRun(outcomes=outcomes, flown=len(todo), reused=reused)


def _ray_task(spec: FlightSpec, scene, esdf, settings_json: str):
    """One flight on a Ray worker; scene, ESDF and settings come from the object store (shipped once)."""
    spec.scene, spec.settings_json = scene, settings_json
    return _fly_or_fail(spec, esdf, threads=1)


def _start_ray(ray, address: str | None, attempts: int = 3) -> None:
    """ray.init, tried again when a local node does not register in time: Ray gives its raylet a fixed
    30 s, which a machine busy with other work can exceed."""
    for attempt in range(attempts):
        try:
            ray.init(
                address=address,
                num_cpus=None if address else (os.cpu_count() or 1),
                include_dashboard=False,
                log_to_driver=False,
                runtime_env={"env_vars": ONE_THREAD},
            )
            return
        except Exception as e:
            if "timed out during startup" not in str(e) or attempt == attempts - 1:
                raise
            log.warning("Ray did not start in time (attempt %d of %d); trying again", attempt + 1, attempts)
            ray.shutdown()


def _run_ray(specs: list[FlightSpec], todo: list[int], address: str | None, finished) -> None:
    try:
        import ray
    except ImportError:
        raise RuntimeError("the ray executor needs Ray: pip install 'vlmppi[ray]'") from None
    from ..runtime.flight import world_for

    started_here = not ray.is_initialized()
    if started_here:
        _start_ray(ray, address)
    try:
        task = ray.remote(num_cpus=1)(_ray_task)
        shipped: dict = {}  # per scene and settings: (scene_ref, esdf_ref, settings_ref), put once
        refs = {}
        for i in todo:
            spec = specs[i]
            ident = (spec.scene.content_hash, spec.scene.name, spec.settings_json)
            if ident not in shipped:
                from ..config import Settings

                esdf = world_for(spec.scene, Settings.model_validate_json(spec.settings_json))
                shipped[ident] = (ray.put(spec.scene), ray.put(esdf), ray.put(spec.settings_json))
            scene_ref, esdf_ref, settings_ref = shipped[ident]
            light = FlightSpec(spec.suite, None, spec.mode, spec.trial, spec.instruction, "", spec.record)
            refs[task.remote(light, scene_ref, esdf_ref, settings_ref)] = i
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                i = refs[ref]
                try:
                    outcome = ray.get(ref)
                except Exception as e:  # the worker died (out of memory, killed): this flight failed
                    outcome = FlightFailure(specs[i].label, f"{type(e).__name__}: {e}".splitlines()[0], str(e))
                finished(i, outcome)
    finally:
        if started_here:
            ray.shutdown()
