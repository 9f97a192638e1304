"""`vlmppi ground --dataset DIR`: overlay images a VLM is asked to choose from, each with an instruction and
the index it should answer, from bundled and generated rooms.

For each room the drone flies the Shortest mode under MPPI and stops at a few instants (the start, then
every ``every_s``); at each the six candidates are planned from where it is (as a query would, warm
started from the flight's planner), the FPV frame and its depth are rendered and the overlay is drawn
with the flown mode marked. Each frame gets ``per_frame`` instructions of the held-out set whose
intended mode is available in that frame (and whose named object, if any, is in the room); a line that
fits no mode expects the flown mode (the prompt says: keep it). The manifest keeps the exact prompt and
the candidates, so `vlmppi vlm-bench` can ask any selector the same question, the offline one included.

Generated rooms are those of ``vlmppi scenes generate`` (world/generate.py: walls, shelves, tables, partitions,
clutter and obstacles on the axis, one in four turned by 90 degrees); their geoms' names ("table_top_7",
"shelf_3") are what object phrases can refer to.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np

from ..config import Settings
from ..modes import MODES
from ..world.scene import Scene, load_scene
from .instructions import load_instructions


def rooms_for(settings: Settings, scenes: list[str], generated: int, folder: Path, seed: int) -> list[Scene]:
    """The bundled scenes and ``generated`` rooms of ``vlmppi scenes generate`` (seeds seed*1000 + k, their
    MJCF kept in folder/rooms/)."""
    from ..world.generate import generate_room

    out = [load_scene(s, settings.world.scenes_dir) for s in scenes]
    (folder / "rooms").mkdir(parents=True, exist_ok=True)
    fmt = lambda p: ",".join(f"{v:.3f}" for v in p)  # noqa: E731
    for k in range(generated):
        room = generate_room(seed * 1000 + k)
        path = folder / "rooms" / f"generated_{room.seed}.xml"
        path.write_text(room.xml)
        out.append(load_scene(str(path), settings.world.scenes_dir, start=fmt(room.start), goal=fmt(room.goal)))
    return out


def _frames(settings: Settings, scene: Scene, times_s: list[float], seed: int):
    """(t, state, R, p, plan, image, depth) at each time of a Shortest flight."""
    from ..planning.ensemble import MppiEnsemble, heading_to_goal
    from ..runtime.flight import world_for
    from ..runtime.mission import MissionLoop
    from ..sim.vehicle import MujocoVehicle

    esdf = world_for(scene, settings)
    r = settings.vehicle.radius_m
    loop = MissionLoop(
        settings=settings,
        scene=scene,
        esdf=esdf,
        vehicle=MujocoVehicle(scene, settings, yaw=heading_to_goal(scene.mission)),
        planner=MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed),
        mode=0,
    )
    query = MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed + 7919)
    try:
        for t in times_s:
            while loop.outcome is None and loop.vehicle.state().t < t:
                loop.tick()
            if loop.outcome is not None:
                break
            st = loop.vehicle.state()
            query.U = loop.planner.U.clone() if loop.plan is not None else query.U
            for _ in range(max(settings.grounding.query_iterations, 30 if t == 0 else 0)):
                plan = query.step(st.x)
            yield st, plan, loop.vehicle.render_fpv(), loop.vehicle.render_fpv_depth()
    finally:
        loop.vehicle.close()


def build_dataset(
    settings: Settings,
    out: Path,
    scenes: list[str],
    generated: int = 2,
    every_s: float = 2.5,
    frames_per_room: int = 3,
    per_frame: int = 6,
    part: str = "heldout",
    seed: int = 0,
) -> dict:
    from ..grounding.camera import PinholeCamera
    from ..grounding.overlay import encode_jpeg, fpv_overlay
    from ..grounding.prompt import selection_prompt
    from ..grounding.selectors.geometry import match_objects, scene_objects
    from ..grounding.selectors.reading import read

    out = Path(out)
    (out / "images").mkdir(parents=True, exist_ok=True)
    (out / "candidates").mkdir(exist_ok=True)
    rng = random.Random(seed)
    pool = load_instructions(part)
    cam = PinholeCamera.from_config(settings.camera)
    items, frames = [], 0
    flown = 0  # the frames are taken while Shortest flies
    for scene in rooms_for(settings, scenes, generated, out, seed):
        objects = scene_objects(scene)
        times = [i * every_s for i in range(frames_per_room)]
        for st, plan, image, depth in _frames(settings, scene, times, seed):
            feasible = [bool(f) for f in plan.feasible]
            available = [i for i, f in enumerate(feasible) if f]
            overlay = fpv_overlay(
                image,
                {k: plan.states[k, :, :3] for k in range(len(MODES))},
                dict(enumerate(feasible)),
                st.R,
                st.p,
                cam,
                settings.camera.line_width_px,
                highlight=flown,
                depth=depth,
            )
            fid = f"{scene.name}_t{st.t:04.1f}"
            (out / "images" / f"{fid}.jpg").write_bytes(encode_jpeg(overlay, settings.grounding.openai.jpeg_quality))
            m = scene.mission
            (out / "candidates" / f"{fid}.json").write_text(
                json.dumps(
                    {
                        "states": np.round(plan.states, 4).tolist(),
                        "feasible": feasible,
                        "min_gap": np.round(plan.min_gap, 4).tolist(),
                        "mission_start": m.start.tolist(),
                        "n_lat": m.n_lat.tolist(),
                        "n_long": m.n_long.tolist(),
                        "room": scene.name,
                        "objects": [
                            {"name": o.name, "words": sorted(o.words), "lo": o.lo.tolist(), "hi": o.hi.tolist()}
                            for o in objects
                        ],
                    }
                )
            )
            frames += 1
            fits = []
            for it in pool:
                intended = flown if it.mode is None else next(mm.index for mm in MODES if mm.key == it.mode)
                if intended not in available:
                    continue
                rel = read(it.text, MODES).relations
                if any(not match_objects(x.obj, objects) for x in rel):
                    continue  # the thing it names is not in this room
                fits.append((it, intended))
            for it, intended in rng.sample(fits, min(per_frame, len(fits))):
                items.append(
                    {
                        "id": f"{fid}_{len(items):04d}",
                        "image": f"images/{fid}.jpg",
                        "candidates": f"candidates/{fid}.json",
                        "room": scene.name,
                        "t_s": round(float(st.t), 2),
                        "instruction": it.text,
                        "intended": intended,
                        "intended_key": it.mode or "none",
                        "style": it.style,
                        "available": available,
                        "flown": flown,
                        "prompt": selection_prompt(it.text, available, flown=flown),
                    }
                )
    with (out / "manifest.jsonl").open("w") as f:
        for item in items:
            f.write(json.dumps(item) + "\n")
    summary = {"dir": str(out), "rooms": len(scenes) + generated, "frames": frames, "items": len(items), "part": part}
    (out / "dataset.json").write_text(json.dumps(summary, indent=1))
    return summary
