"""`vlmppi eval`: the paper's tables and figures, reproduced headless, written to one folder."""

from __future__ import annotations

import json
import time
from pathlib import Path

from ..config import Settings
from ..world.scene import Scene
from . import figures
from .executors import Campaign, progress_printer, run_flights
from .report import (
    LANGUAGE_COLUMNS,
    MODES_COLUMNS,
    language_markdown,
    language_table,
    modes_markdown,
    modes_table,
    write_csv,
    write_tracks,
)
from .trials import FlightsFailed, prepare_world, trial_specs


def run_eval(
    settings: Settings,
    scene: Scene,
    suite: str,
    trials: int,
    workers: int,
    out: Path,
    progress: bool = True,
    modes: list[str] | None = None,
    executor: str = "local",
    address: str | None = None,
) -> dict:
    """The suites' flights go to ``executor`` (local processes or Ray); the campaign folder
    ``out/flights`` keeps every finished flight, so the same command run again flies only the
    missing ones (FlightsFailed when some failed: the rest are kept)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    esdf = prepare_world(scene, settings)
    r = settings.vehicle.radius_m
    suites = ["modes", "language"] if suite == "all" else [suite]
    t0 = time.monotonic()
    result = {"scene": scene.name, "trials": trials, "suites": {}}
    sections = []
    campaign = Campaign(out)
    for s in suites:
        specs = trial_specs(settings, scene, s, trials, modes)
        tick = progress_printer(s, len(specs), progress)
        run = run_flights(specs, executor=executor, workers=workers, address=address, campaign=campaign, progress=tick)
        if run.failures:
            raise FlightsFailed(run.failures, run.trials)
        ts = run.trials
        write_tracks(ts, out / "tracks")
        if s == "modes":
            rows = modes_table(ts, scene, esdf, r)
            write_csv(rows, MODES_COLUMNS, out / "table_modes.csv")
            md = modes_markdown(rows)
            title = "MPPI alone, each mode (Table I)"
        else:
            rows = language_table(ts, scene, esdf, r)
            write_csv(rows, LANGUAGE_COLUMNS, out / "table_language.csv")
            md = language_markdown(rows)
            title = f"Language-conditioned, {settings.grounding.selector} selector (Table II)"
            figures.fig5(rows, out / "fig5_language.png")
        (out / f"table_{s}.md").write_text(md + "\n")
        figures.topdown(ts, scene, out / f"topdown_{s}.png", f"{scene.name}: {title}")
        figures.view3d(ts, scene, out / f"view3d_{s}.png", f"{scene.name}: {title}")
        result["suites"][s] = {
            "rows": rows,
            "flights": len(ts),
            "reached": sum(x.summary["reached_goal"] for x in ts),
            "collisions": sum(x.summary["collided"] for x in ts),
            "flown": run.flown,  # flown by this run; the rest came from the campaign folder
            "reused": run.reused,
        }
        sections.append((s, title, md))
    result["wall_s"] = round(time.monotonic() - t0, 1)
    (out / "results.json").write_text(json.dumps(result, indent=1, default=float))
    write_report(out, scene, settings, trials, sections, result)
    return result


def write_report(out: Path, scene: Scene, settings: Settings, trials: int, sections, result) -> None:
    m = scene.mission
    lines = [
        f"# vlmppi evaluation: {scene.name}",
        "",
        f"Start {tuple(round(float(v), 2) for v in m.start)}, goal {tuple(round(float(v), 2) for v in m.goal)}; "
        f"{trials} trial(s) per mode, seeds 0..{trials - 1}; MuJoCo sim, headless (SimClock). "
        f"Columns marked *paper* are the paper's own values (its Isaac Sim apartment), shown for "
        f"comparison, not measured here. Lateral offsets are signed (+ = left of the start→goal axis); the "
        f"paper's Table I reports them unsigned. Clearance = ESDF distance minus the drone's "
        f"{settings.vehicle.radius_m:.2f} m radius. Made in {result['wall_s']} s.",
        "",
    ]
    for s, title, md in sections:
        info = result["suites"][s]
        lines += [
            f"## {title}",
            "",
            f"{info['reached']}/{info['flights']} flights reached the goal, {info['collisions']} collided.",
            "",
            md,
            "",
            f"![top-down](topdown_{s}.png)",
            "",
            f"![3D](view3d_{s}.png)",
            "",
        ]
        if s == "language":
            lines += [
                "Active flight time excludes the idle start (waiting for the first answer) and end.",
                "",
                "![Fig. 5](fig5_language.png)",
                "",
            ]
    lines += [
        "Raw tracks: `tracks/<suite>_<mode>_<trial>.csv`; tables as CSV beside the Markdown; "
        "everything in `results.json`.",
        "",
    ]
    (out / "report.md").write_text("\n".join(lines))
