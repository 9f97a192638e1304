"""`vlmppi ground --dataset DIR`: overlay images a VLM is asked to choose from, each with an instruction and
the index it should answer, from bundled and generated rooms.

For each room the drone flies the Shortest mode under MPPI and stops at a few instants (the start, then
every ``every_s``); at each the six candidates are planned from where it is (as a query would, warm
started from the flight's planner), the FPV frame and its depth are rendered and the overlay is drawn
with the flown mode marked. Each frame gets ``per_frame`` instructions of the held-out set whose
intended mode is available in that frame (and whose named object, if any, is in the room); a line that
fits no mode expects the flown mode (the prompt says: keep it). The manifest keeps the exact prompt and
the candidates, so `vlmppi vlm-bench` can ask any selector the same question, the offline one included.

Generated rooms: a walled room of random size with random furniture boxes near the axis (names such as
"table", "cabinet", "crate", "shelf", so object phrases can refer to them), start and goal at either end.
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

FURNITURE = (
    ("table", 0.4, 0.75),
    ("cabinet", 0.3, 1.1),
    ("crate", 0.35, 0.9),
    ("shelf", 0.2, 1.6),
    ("desk", 0.45, 0.8),
)


def generated_room_xml(seed: int) -> tuple[str, list[float], list[float]]:
    """An MJCF room with a few named furniture boxes, and its mission (start, goal)."""
    rng = random.Random(seed)
    length, width, height = rng.uniform(8.0, 10.0), rng.uniform(4.0, 5.5), rng.uniform(2.6, 3.0)
    x_lo, x_hi, hw, hh = -1.1, length + 0.1, width / 2, height / 2
    cx, hx = (x_lo + x_hi) / 2, (x_hi - x_lo) / 2
    goal_x = length - 1.0

    def box(name, size, pos, extra=' material="wall"'):
        return f'<geom name="{name}" type="box" size="{size[0]:.2f} {size[1]:.2f} {size[2]:.2f}"' + (
            f' pos="{pos[0]:.2f} {pos[1]:.2f} {pos[2]:.2f}"{extra}/>'
        )

    geoms = [
        box("floor", (hx, hw + 0.1, 0.05), (cx, 0, -0.05), ' material="floor"'),
        box("ceiling", (hx, hw + 0.1, 0.05), (cx, 0, height + 0.05), ' material="wall" rgba="0.9 0.9 0.9 0.15"'),
        box("wall_back", (0.05, hw, hh), (x_lo + 0.05, 0, hh)),
        box("wall_front", (0.05, hw, hh), (x_hi - 0.05, 0, hh)),
        box("wall_left", (hx, 0.05, hh), (cx, hw + 0.05, hh)),
        box("wall_right", (hx, 0.05, hh), (cx, -hw - 0.05, hh)),
    ]
    colours = ["0.6 0.45 0.3 1", "0.45 0.5 0.6 1", "0.7 0.6 0.4 1", "0.35 0.4 0.35 1", "0.55 0.35 0.35 1"]
    x = rng.uniform(2.0, 2.6)
    for i in range(rng.randint(2, 3)):
        name, half, top = FURNITURE[rng.randrange(len(FURNITURE))]
        sx, sy = rng.uniform(0.3, 0.6), half + rng.uniform(0.1, 0.4)
        if x + sx > goal_x - 1.0:
            break
        y = rng.choice([-1, 1]) * rng.uniform(0.2, 0.8)
        geoms.append(box(f"{name}_{i}", (sx, sy, top / 2), (x, y, top / 2), f' rgba="{colours[i % len(colours)]}"'))
        x += rng.uniform(1.8, 2.4)
    xml = (
        f'<mujoco model="generated_{seed}"><visual><headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>'
        '<global offwidth="640" offheight="480"/></visual><asset>'
        '<texture name="floor" type="2d" builtin="checker" width="256" height="256" rgb1="0.42 0.36 0.3"'
        ' rgb2="0.38 0.32 0.27"/><material name="floor" texture="floor" texrepeat="8 5"/>'
        '<material name="wall" rgba="0.86 0.85 0.82 1"/></asset><worldbody>'
        f'<light pos="{cx:.2f} 0 {height - 0.1:.2f}" dir="0 0 -1" diffuse="0.5 0.5 0.5"/>'
        + "".join(geoms)
        + "</worldbody></mujoco>"
    )
    return xml, [0.0, 0.0, 1.0], [round(goal_x, 2), 0.0, 1.0]


def rooms_for(settings: Settings, scenes: list[str], generated: int, folder: Path, seed: int) -> list[Scene]:
    out = [load_scene(s, settings.world.scenes_dir) for s in scenes]
    (folder / "rooms").mkdir(parents=True, exist_ok=True)
    for k in range(generated):
        xml, start, goal = generated_room_xml(seed * 1000 + k)
        path = folder / "rooms" / f"generated_{seed * 1000 + k}.xml"
        path.write_text(xml)
        fmt = lambda p: ",".join(str(v) for v in p)  # noqa: E731
        out.append(load_scene(str(path), settings.world.scenes_dir, start=fmt(start), goal=fmt(goal)))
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
