"""Candidate legibility over the frames sent to the selector in the language suite.

    .venv/bin/python benchmarks/candidate_legibility.py [--scene apartment] [--trials 5] [--out DIR] [--json]

Flies the language suite (each mode's natural instructions, eval/trials.py, seed = trial) with the offline
selector, renders the FPV frame at every query (as a VLM selector would be shown it) and measures each
candidate drawn on it (grounding/legibility.py): the share that self-intersect in the image and the mean
turning per metre of their 3D trajectories. The overlays of trial 0 are saved into --out to look at.
The planner is the configured one (planning.backend, planning.smoothing_window: set them with
VLMPPI_PLANNING__BACKEND=torch, VLMPPI_PLANNING__SMOOTHING_WINDOW=9 and so on).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))

from vlmppi.config import Settings  # noqa: E402
from vlmppi.eval.trials import LANGUAGE_INSTRUCTIONS  # noqa: E402
from vlmppi.grounding import legibility  # noqa: E402
from vlmppi.grounding.camera import PinholeCamera  # noqa: E402
from vlmppi.grounding.overlay import drawn_polylines, save_png  # noqa: E402
from vlmppi.grounding.scheduler import GroundingScheduler  # noqa: E402
from vlmppi.grounding.selectors import make_selector  # noqa: E402
from vlmppi.planning.backend import make_ensemble  # noqa: E402
from vlmppi.planning.result import heading_to_goal  # noqa: E402
from vlmppi.runtime.flight import world_for  # noqa: E402
from vlmppi.runtime.mission import MissionLoop  # noqa: E402
from vlmppi.sim.vehicle import MujocoVehicle  # noqa: E402
from vlmppi.world import load_scene  # noqa: E402


class CapturingScheduler(GroundingScheduler):
    """The real scheduler; keeps what each query showed (candidates, camera pose, the overlay)."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.frames = []

    def query(self, t, candidates, image, R_WB, t_WB, predicted_state, current_mode, **kw):
        d = super().query(t, candidates, image, R_WB, t_WB, predicted_state, current_mode, **kw)
        self.frames.append({"t": t, "candidates": candidates, "R": R_WB, "p": t_WB, "frame": self.last_frame, **kw})
        return d


def fly(settings, scene, esdf, instruction, seed):
    cam = PinholeCamera.from_config(settings.camera)
    g = CapturingScheduler(
        settings.grounding, make_selector(settings), cam, line_width=settings.camera.line_width_px, always_render=True
    )
    r = settings.vehicle.radius_m
    loop = MissionLoop(
        settings=settings,
        scene=scene,
        esdf=esdf,
        vehicle=MujocoVehicle(scene, settings, yaw=heading_to_goal(scene.mission)),
        planner=make_ensemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed),
        grounding=g,
        query_planner=make_ensemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed + 7919),
        instructions=[(0.0, instruction)],
    )
    try:
        res = loop.run()
    finally:
        loop.vehicle.close()
    return res, g.frames, cam


def measure(scene_name: str, trials: int, out: Path | None) -> dict:
    settings = Settings()
    settings.record.enabled = False
    scene = load_scene(scene_name, settings.world.scenes_dir)
    esdf = world_for(scene, settings)
    records, flights = [], []
    for key, texts in LANGUAGE_INSTRUCTIONS.items():
        for i in range(trials):
            text = texts[i % len(texts)]
            res, frames, cam = fly(settings, scene, esdf, text, seed=i)
            flights.append({"mode": key, "trial": i, "outcome": res.outcome, "frames": len(frames)})
            for f in frames:
                c = f["candidates"]
                pts = {k: c.states[k, :, 0:3] for k in range(len(c.states))}
                feas = {k: bool(c.feasible[k]) for k in pts}
                drawn = drawn_polylines(pts, feas, f["R"], f["p"], cam, f.get("depth"))
                records += legibility.frame_legibility(drawn, pts)
                if out is not None and i == 0 and f["frame"].overlay is not None:
                    save_png(f["frame"].overlay, out / f"{scene.name}_{key}_t{f['t']:05.2f}.png")  # a path's too
    return {
        "scene": scene_name,
        "flights": len(flights),
        "reached": sum(f["outcome"] == "goal" for f in flights),
        "frames": sum(f["frames"] for f in flights),
        **legibility.summarize(records),
    }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", action="append", help="repeatable; default apartment and office")
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--out", help="save the overlays of trial 0 here (PNG)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    out = Path(args.out) if args.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    results = [measure(s, args.trials, out) for s in (args.scene or ["apartment", "office"])]
    if args.json:
        print(json.dumps(results, default=float))
    else:
        for r in results:
            print(
                f"{r['scene']:10s} flights {r['reached']}/{r['flights']} at the goal, {r['frames']} frames, "
                f"{r['candidates']} candidates drawn: self-intersecting {100 * r['self_intersecting_share']:.1f} %, "
                f"turning {r['turning_deg_per_m']:.0f} deg/m (median {r['turning_deg_per_m_median']:.0f})"
            )
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())
