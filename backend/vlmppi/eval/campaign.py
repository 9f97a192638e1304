"""`vlmppi eval --suite modes --scenes DIR`: every mode in every room of a folder (generated rooms), MPPI alone.

Reported per mode: success where a route exists (mission.yaml's ``route_exists``), flights with a stall,
collisions, timeouts (and those without a stall report: the ones nobody explained), route fallbacks,
mean time, path, lateral offset, altitude, p5 clearance, and the intra-mode RMSE over seeds (each room's
RMSE over its seeds; the mean and the worst). A contact sheet shows every room from above with all six
tracks. Each flight's result and track land in out/flights/ as it ends: the same command on the same
folder carries on where a run was cut short (delete the folder to fly everything again). Campaign
flights are not recorded as MCAP (600 records would be gigabytes); `vlmppi fly --scene ROOM` replays one.
"""

from __future__ import annotations

import csv
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from ..config import Settings
from ..modes import KEYS, MODES
from ..runtime.metrics import intra_mode_rmse
from .contact_sheet import contact_sheet, track_xyz
from .executors import process_pool

COLUMNS = ("time_s", "path_length_m", "mean_lateral_offset_m", "mean_altitude_m", "p5_clearance_m")


def list_rooms(folder: Path, only: str | None = None) -> list[Path]:
    """Scene folders (scene.xml + mission.yaml) under folder, sorted; ``only`` keeps those whose mission
    has that key true (e.g. axis_obstacle)."""
    rooms = sorted(p for p in Path(folder).iterdir() if (p / "scene.xml").is_file() and (p / "mission.yaml").is_file())
    if only:
        rooms = [p for p in rooms if (yaml.safe_load((p / "mission.yaml").read_text()) or {}).get(only)]
    return rooms


def _prepare(job) -> dict:
    """ESDF and every mode's route of one room, into the caches (so flights only read them)."""
    settings_json, room, threads = job
    _threads(threads)
    from ..planning.routes import mode_routes
    from ..runtime.flight import world_for
    from ..world.scene import load_scene

    s = Settings.model_validate_json(settings_json)
    scene = load_scene(str(room), s.world.scenes_dir)
    esdf = world_for(scene, s)
    routes = mode_routes(s.planning, s.modes, esdf, scene.mission, s.vehicle.radius_m, list(KEYS))
    return {"room": room.name, "routes": [r.info() for r in routes]}


def _fly(job) -> dict:
    """One flight; its result goes to out/flights/ at once, so a campaign cut short keeps what it flew
    and the same command carries on from there."""
    settings_json, room, mode, seed, threads, out = job
    done = Path(out) / "flights" / f"{room.name}-{mode}-{seed}"
    if done.with_suffix(".json").is_file() and done.with_suffix(".npy").is_file():
        res = json.loads(done.with_suffix(".json").read_text())
        res["track"] = np.load(done.with_suffix(".npy"))
        return res
    _threads(threads)
    from ..runtime.flight import fly_mode, track_arrays
    from ..world.scene import load_scene

    s = Settings.model_validate_json(settings_json)
    scene = load_scene(str(room), s.world.scenes_dir)
    f = fly_mode(s, scene, KEYS.index(mode), seed=seed, record=False)
    t, p, v, yaw = track_arrays(f.result)
    res = {"room": room.name, "mode": mode, "seed": seed, "summary": f.summary, "events": f.result.events}
    track = np.column_stack([t, p, v, yaw])
    np.save(done.with_suffix(".npy"), track)
    done.with_suffix(".json").write_text(json.dumps(res, default=float))
    return {**res, "track": track}


def _threads(n: int) -> None:
    """Torch's threads in a worker, if torch is loaded at all (the fused planner needs none; a torch
    planner sets its own from planning.threads)."""
    torch = sys.modules.get("torch")
    if n and torch is not None:
        torch.set_num_threads(n)


def _map(fn, jobs, workers: int, label: str, progress: bool):
    out = []

    def tick():
        if progress:
            bar = "#" * int(30 * len(out) / max(1, len(jobs)))
            end = "\n" if len(out) == len(jobs) else ""
            print(f"\r{label:9s} [{bar:<30s}] {len(out)}/{len(jobs)}", end=end, file=sys.stderr, flush=True)

    tick()
    if workers > 1:
        with process_pool(workers) as ex:
            for r in ex.map(fn, jobs, chunksize=1):
                out.append(r)
                tick()
    else:
        for j in jobs:
            out.append(fn(j))
            tick()
    return out


def run_campaign(
    settings: Settings,
    folder: Path,
    trials: int,
    workers: int,
    out: Path,
    modes: list[str] | None = None,
    only: str | None = None,
    progress: bool = True,
    partial: bool = False,
) -> dict:
    """``partial``: fly nothing, report the rooms whose flights out/flights/ already holds (a campaign
    still running, or cut short)."""
    from ..world.scene import load_scene

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rooms = list_rooms(folder, only)
    modes = modes or list(KEYS)
    if partial:
        done = lambda r: all(  # noqa: E731
            (out / "flights" / f"{r.name}-{m}-{s}.json").is_file() for m in modes for s in range(trials)
        )
        rooms = [r for r in rooms if done(r)]
    if not rooms:
        raise ValueError(
            f"no rooms (folders with scene.xml and mission.yaml{f' and {only}: true' if only else ''}) in {folder}"
        )
    t0 = time.monotonic()
    sj = settings.model_dump_json()
    threads = 1 if workers > 1 else 0
    prep_jobs = [(sj, r, threads) for r in rooms]
    prepared = {p["room"]: p for p in _map(_prepare, prep_jobs, 1 if partial else workers, "routes", progress)}
    (out / "flights").mkdir(exist_ok=True)
    jobs = [(sj, r, m, seed, threads, out) for r in rooms for m in modes for seed in range(trials)]
    flights = _map(_fly, jobs, workers, "flights", progress)
    missions = {r.name: yaml.safe_load((r / "mission.yaml").read_text()) for r in rooms}
    rows = mode_rows(flights, missions, modes, trials)
    overall = _overall(flights, missions)
    result = {
        "folder": str(folder),
        "rooms": len(rooms),
        "rooms_with_route": sum(bool(missions[r.name].get("route_exists", True)) for r in rooms),
        "trials": trials,
        "only": only,
        "partial": partial,
        "modes": rows,
        "overall": overall,
        "wall_s": round(time.monotonic() - t0, 1),
        "routes": {k: v["routes"] for k, v in prepared.items()},
        "flights": [{k: v for k, v in f.items() if k != "track"} for f in flights],
    }
    (out / "campaign.json").write_text(json.dumps(result, indent=1, default=float))
    _write_csv(rows, out / "table_campaign.csv")
    panels = []
    for r in rooms:
        fs = [f for f in flights if f["room"] == r.name]
        tracks: dict[str, list] = {}
        for f in fs:
            tracks.setdefault(f["mode"], []).append(track_xyz(f["track"]))
        failed = sorted({f["mode"] for f in fs if not f["summary"]["reached_goal"]}, key=KEYS.index)
        tag = "" if missions[r.name].get("route_exists", True) else " (no route)"
        panels.append(
            {
                "scene": load_scene(str(r), settings.world.scenes_dir),
                "tracks": tracks,
                "failed": failed,
                "label": r.name + tag,
            }
        )
    contact_sheet(panels, out / "contact_sheet.png")
    (out / "report.md").write_text(report_markdown(result, rows))
    return result


def mode_rows(flights: list[dict], missions: dict, modes: list[str], trials: int) -> list[dict]:
    rows = []
    for m in modes:
        fs = [f for f in flights if f["mode"] == m]
        with_route = [f for f in fs if missions[f["room"]].get("route_exists", True)]
        ok = [f for f in fs if f["summary"]["reached_goal"]]
        timeouts = [f for f in fs if f["summary"]["outcome"] == "timeout"]
        row = {
            "mode": m,
            "flights": len(fs),
            "with_route": len(with_route),
            "reached": sum(f["summary"]["reached_goal"] for f in with_route),
            "success": (sum(f["summary"]["reached_goal"] for f in with_route) / len(with_route)) if with_route else 0.0,
            "stalled": sum(f["summary"]["stalls"] > 0 for f in fs),
            "collisions": sum(f["summary"]["collided"] for f in fs),
            "timeouts": len(timeouts),
            "timeouts_unreported": sum(f["summary"]["stalls"] == 0 for f in timeouts),
            "fallbacks": sum(bool(f["summary"]["route_fallback"]) for f in fs),
        }
        for c in COLUMNS:
            vals = [f["summary"][c] for f in ok]
            row[c] = round(statistics.mean(vals), 3) if vals else None
        if trials > 1:
            per_room = []
            for room in sorted({f["room"] for f in fs}):
                tr = [f["track"][:, 1:4] for f in fs if f["room"] == room and f["summary"]["reached_goal"]]
                if len(tr) > 1:
                    per_room.append(intra_mode_rmse(tr))
            row["rmse_m"] = round(float(np.mean(per_room)), 3) if per_room else None
            row["rmse_max_m"] = round(float(np.max(per_room)), 3) if per_room else None
        rows.append(row)
    return rows


def _overall(flights: list[dict], missions: dict) -> dict:
    with_route = [f for f in flights if missions[f["room"]].get("route_exists", True)]
    reached = sum(f["summary"]["reached_goal"] for f in with_route)
    timeouts = [f for f in flights if f["summary"]["outcome"] == "timeout"]
    return {
        "flights": len(flights),
        "with_route": len(with_route),
        "reached": reached,
        "success": reached / len(with_route) if with_route else 0.0,
        "collisions": sum(f["summary"]["collided"] for f in flights),
        "timeouts": len(timeouts),
        "timeouts_unreported": sum(f["summary"]["stalls"] == 0 for f in timeouts),
        "flights_with_stall": sum(f["summary"]["stalls"] > 0 for f in flights),
    }


def _write_csv(rows: list[dict], path: Path) -> None:
    cols = list(rows[0]) if rows else []
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)


def _n(x, d=2) -> str:
    return "—" if x is None else f"{x:.{d}f}"


def campaign_markdown(rows: list[dict]) -> str:
    rmse = any("rmse_m" in r for r in rows)
    head = ["mode", "success", "stalled", "collisions", "timeouts (unreported)", "fallback routes", "time s", "path m"]
    head += ["lat m", "alt m", "p5 clr m"] + (["RMSE m (mean / worst)"] if rmse else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [
            MODES[KEYS.index(r["mode"])].name,
            f"{r['reached']}/{r['with_route']} ({100 * r['success']:.1f} %)",
            str(r["stalled"]),
            str(r["collisions"]),
            f"{r['timeouts']} ({r['timeouts_unreported']})",
            str(r["fallbacks"]),
            *(_n(r[c]) for c in COLUMNS),
        ]
        if rmse:
            cells.append(f"{_n(r.get('rmse_m'), 3)} / {_n(r.get('rmse_max_m'), 3)}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def report_markdown(result: dict, rows: list[dict]) -> str:
    o = result["overall"]
    only = f", only rooms with {result['only']}" if result["only"] else ""
    if result.get("partial"):
        only += " (partial: the rooms whose flights were all done when this report was made)"
    return "\n".join(
        [
            f"# vlmppi campaign: {result['folder']}",
            "",
            f"{result['rooms']} rooms ({result['rooms_with_route']} with a collision-free route by the grid "
            f"search), {len(rows)} modes, {result['trials']} seed(s) each{only}; MPPI alone, MuJoCo, headless. "
            f"Made in {result['wall_s']} s.",
            "",
            f"**{o['reached']}/{o['with_route']} flights ({100 * o['success']:.1f} %) reached the goal where a "
            f"route exists**; {o['collisions']} collisions; {o['timeouts']} timeouts, {o['timeouts_unreported']} "
            f"of them without a stall report; {o['flights_with_stall']} flights reported a stall.",
            "",
            campaign_markdown(rows),
            "",
            "Success counts rooms with a route; time, path, lateral offset (+ left of the start-goal axis), "
            "altitude and p5 clearance are means over the flights that arrived; a fallback route is one that "
            "cannot keep the mode's character (its side walled off, no room to climb, a passage narrower than "
            "its margin).",
            "",
            "![contact sheet](contact_sheet.png)",
            "",
        ]
    )
