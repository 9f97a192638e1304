"""Trials for the evaluation suites: flights spread over worker processes, fixed seeds, raw tracks kept.

A trial is (suite, mode, trial number): the seed is the trial number, the instruction of a language
trial is fixed by (mode, trial number), so the same command gives the same numbers.
"""

from __future__ import annotations

import logging
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import Settings
from ..modes import BY_KEY, KEYS, MODES
from ..world.scene import Scene

log = logging.getLogger(__name__)

# natural instructions per mode in the spirit of the paper's Table II; trial i uses the i-th (cycling). A
# plug-in mode brings its own (``Mode.instructions``). None of them is among the offline selector's phrases.
LANGUAGE_INSTRUCTIONS: dict[str, list[str]] = {
    "shortest": [
        "fly to the goal efficiently",
        "take the most direct path",
        "go straight to the goal",
        "fly there the efficient way",
        "head directly for the target",
    ],
    "safe_center": [
        "fly safely and stay away from obstacles",
        "keep a safe distance from everything",
        "stay in the middle of the room",
        "fly carefully with lots of clearance",
        "play it safe",
    ],
    "left_hug": [
        "fly along the left side",
        "hug the left wall",
        "keep to the left",
        "stay on the left side",
        "follow the left wall",
    ],
    "right_hug": [
        "fly along the right side",
        "hug the right wall",
        "keep to the right",
        "stay on the right side",
        "follow the right wall",
    ],
    "high_fly": [
        "fly higher to avoid obstacles",
        "go over the boxes",
        "climb and fly high",
        "fly above the furniture",
        "stay high near the ceiling",
    ],
    "aggressive": ["go as fast as you can", "hurry up", "fly fast to the goal", "full speed", "get there quickly"],
}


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


def _run(job) -> Trial:
    suite, settings_json, scene, mode, trial, instruction, threads, record = job
    if threads:
        import torch

        torch.set_num_threads(threads)
    from ..runtime.flight import fly_language, fly_mode, track_arrays

    settings = Settings.model_validate_json(settings_json)
    index = [m.key for m in MODES].index(mode)
    if suite == "modes":
        f = fly_mode(settings, scene, index, seed=trial, record=record)
    else:
        f = fly_language(settings, scene, [(0.0, instruction)], seed=trial, record=record)
    t, p, v, yaw = track_arrays(f.result)
    track = np.column_stack([t, p, v, yaw])
    return Trial(
        suite=suite,
        mode=mode,
        trial=trial,
        instruction=instruction,
        summary=f.summary,
        track=track,
        track_modes=[MODES[s.mode].key for s in f.result.track],
        decisions=f.result.decisions,
    )


def _record_folder(settings: Settings, scene: Scene, suite: str) -> Path | None:
    """One run folder for a suite's flights (runs/<time>-<scene>-<suite>/), or None: recording off, or the
    folder cannot be made (one warning; the trials fly)."""
    if not settings.record.enabled:
        return None
    from ..runtime.recording import run_folder

    folder = run_folder(settings.record.dir, f"{scene.name}-{suite}")
    try:
        folder.mkdir(parents=True)
    except OSError as e:
        log.warning("flight record: cannot write %s (%s); these trials are not recorded", folder, e)
        return None
    return folder


def instructions_for(key: str) -> list[str]:
    """The language suite's instructions for mode ``key``: the evaluation's own for the paper's modes."""
    return list(LANGUAGE_INSTRUCTIONS.get(key) or BY_KEY[key].instructions)


def run_trials(
    settings: Settings,
    scene: Scene,
    suite: str,
    trials: int,
    workers: int = 1,
    progress: bool = True,
    modes: list[str] | None = None,
) -> list[Trial]:
    from ..runtime.flight import world_for

    esdf = world_for(scene, settings)  # build and cache the ESDF once, before the workers start
    if settings.planning.routes.enabled:  # and the modes' routes
        from ..planning.routes import mode_routes

        mode_routes(settings.planning, settings.modes, esdf, scene.mission, settings.vehicle.radius_m, list(KEYS))
    modes = modes or [m.key for m in MODES]
    if suite == "language":
        missing = [k for k in modes if not instructions_for(k)]
        if missing:
            log.warning("no language instructions for %s (Mode.instructions): left out of the language suite", missing)
        modes = [k for k in modes if instructions_for(k)]
    folder = _record_folder(settings, scene, suite)
    jobs = []
    for mode in modes:
        for i in range(trials):
            texts = instructions_for(mode)
            instr = texts[i % len(texts)] if suite == "language" else None
            record = False if folder is None else folder / f"{suite}-{mode}-{i}.mcap"
            jobs.append((suite, settings.model_dump_json(), scene, mode, i, instr, 1 if workers > 1 else 0, record))
    out: list[Trial] = []

    def tick(done):
        if progress:
            bar = "#" * int(30 * done / len(jobs))
            end = "\n" if done == len(jobs) else ""
            print(f"\r{suite:9s} [{bar:<30s}] {done}/{len(jobs)} flights", end=end, file=sys.stderr, flush=True)

    tick(0)
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as ex:
            for r in ex.map(_run, jobs):
                out.append(r)
                tick(len(out))
    else:
        for j in jobs:
            out.append(_run(j))
            tick(len(out))
    return out
