"""Trials for the evaluation suites: fixed seeds, raw tracks kept; flown by eval/executors.py (this
process, worker processes, or Ray).

A trial is (suite, mode, trial number): the seed is the trial number, the instruction of a language
trial is fixed by (mode, trial number), so the same command gives the same numbers.
"""

from __future__ import annotations

import logging
from pathlib import Path

from ..config import Settings
from ..modes import BY_KEY, KEYS, MODES
from ..world.scene import Scene
from .executors import Campaign, FlightFailure, FlightSpec, Trial, progress_printer, run_flights

__all__ = ["LANGUAGE_INSTRUCTIONS", "Trial", "run_trials", "trial_specs", "FlightsFailed"]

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


def trial_specs(settings: Settings, scene: Scene, suite: str, trials: int, modes: list[str] | None = None):
    """The flights of one suite on one scene: each mode x seeds 0..trials-1 (language: with the mode's
    instructions, cycling)."""
    modes = modes or [m.key for m in MODES]
    if suite == "language":
        missing = [k for k in modes if not instructions_for(k)]
        if missing:
            log.warning("no language instructions for %s (Mode.instructions): left out of the language suite", missing)
        modes = [k for k in modes if instructions_for(k)]
    folder = _record_folder(settings, scene, suite)
    settings_json = settings.model_dump_json()
    specs = []
    for mode in modes:
        for i in range(trials):
            texts = instructions_for(mode)
            instr = texts[i % len(texts)] if suite == "language" else None
            record = False if folder is None else folder / f"{suite}-{mode}-{i}.mcap"
            specs.append(FlightSpec(suite, scene, mode, i, instr, settings_json, record))
    return specs


class FlightsFailed(Exception):
    """Some flights failed (each reported as it failed); the others finished (and are in the campaign)."""

    def __init__(self, failures: list[FlightFailure], trials: list[Trial]):
        self.failures, self.trials = failures, trials
        listed = "; ".join(f"{f.spec_label}: {f.error}" for f in failures)
        super().__init__(f"{len(failures)} flight(s) failed: {listed}")


def prepare_world(scene: Scene, settings: Settings):
    """Build and cache the scene's ESDF and the modes' routes once, before the workers start (each
    would build its own otherwise); returns the ESDF."""
    from ..runtime.flight import world_for

    esdf = world_for(scene, settings)
    if settings.planning.routes.enabled:
        from ..planning.routes import mode_routes

        mode_routes(settings.planning, settings.modes, esdf, scene.mission, settings.vehicle.radius_m, list(KEYS))
    return esdf


def run_trials(
    settings: Settings,
    scene: Scene,
    suite: str,
    trials: int,
    workers: int = 1,
    progress: bool = True,
    modes: list[str] | None = None,
    executor: str = "local",
    address: str | None = None,
    campaign: Campaign | None = None,
) -> list[Trial]:
    """Fly a suite's trials; FlightsFailed after the rest have flown when any failed."""
    prepare_world(scene, settings)
    specs = trial_specs(settings, scene, suite, trials, modes)
    tick = progress_printer(suite, len(specs), progress)
    run = run_flights(specs, executor=executor, workers=workers, address=address, campaign=campaign, progress=tick)
    if run.failures:
        raise FlightsFailed(run.failures, run.trials)
    return run.trials
