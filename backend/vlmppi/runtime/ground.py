"""One-shot grounding at the mission start: plan every mode's candidate, render the overlay, ask."""

from __future__ import annotations

import time

from ..config import Settings
from ..grounding.camera import PinholeCamera
from ..grounding.overlay import encode_jpeg, fpv_overlay, save_png
from ..grounding.prompt import selection_prompt
from ..grounding.scheduler import check_instruction
from ..grounding.selectors import SelectorError, make_selector
from ..grounding.selectors.base import Candidates
from ..grounding.selectors.geometry import scene_objects
from ..modes import MODES
from ..planning.backend import make_ensemble
from ..planning.result import heading_to_goal
from ..sim.vehicle import MujocoVehicle
from ..world.scene import Scene
from .flight import world_for


def ground(
    settings: Settings,
    scene: Scene,
    prompts: list[str],
    selector_name: str | None = None,
    overlay_path: str | None = None,
    seed: int = 0,
    iterations: int = 30,
) -> list[dict]:
    prompts = [check_instruction(p, settings.grounding.instruction_max_chars) for p in prompts]
    selector = make_selector(settings, selector_name)
    esdf = world_for(scene, settings)
    vehicle = MujocoVehicle(scene, settings, yaw=heading_to_goal(scene.mission))
    try:
        st = vehicle.state()
        planner = make_ensemble(
            settings.planning, settings.modes, esdf, scene.mission, settings.vehicle.radius_m, seed=seed
        )
        for _ in range(iterations):
            plan = planner.step(st.x)
        m = scene.mission
        cands = Candidates(
            states=plan.states,
            feasible=plan.feasible,
            min_gap=plan.min_gap,
            mission_start=m.start,
            n_lat=m.n_lat,
            n_long=m.n_long,
            objects=scene_objects(scene),
        )
        cam = PinholeCamera.from_config(settings.camera)
        image = vehicle.render_fpv()
        depth = vehicle.render_fpv_depth() if settings.camera.occlusion else None
        overlay = fpv_overlay(
            image,
            {k: plan.states[k, :, :3] for k in range(len(MODES))},
            {k: bool(plan.feasible[k]) for k in range(len(MODES))},
            st.R,
            st.p,
            cam,
            settings.camera.line_width_px,
            depth=depth,
        )
        if overlay_path:
            save_png(overlay, overlay_path)
        jpeg = encode_jpeg(overlay) if selector.reads_image else None
        out = []
        for text in prompts:
            t0 = time.monotonic()
            try:
                choice = selector.select(jpeg, text, cands, selection_prompt(text, cands.available, flown=None))
                out.append(
                    {
                        "prompt": text,
                        "index": choice.index,
                        "key": MODES[choice.index].key,
                        "reason": choice.reason,
                        "latency_s": round(time.monotonic() - t0, 4),
                        "outcome": "ok",
                    }
                )
            except SelectorError as e:
                out.append(
                    {
                        "prompt": text,
                        "index": None,
                        "key": None,
                        "reason": str(e),
                        "latency_s": round(time.monotonic() - t0, 4),
                        "outcome": e.cause,
                    }
                )
        return out
    finally:
        vehicle.close()
