"""Fly one behaviour mode headless with MPPI alone and print the flight's figures.

    .venv/bin/python examples/fly_one_mode.py left_hug

Shows: loading a bundled scene, the cached ESDF, one flight under SimClock (faster than real time).
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from vlmppi.config import Settings
from vlmppi.modes import resolve_mode
from vlmppi.runtime.flight import fly_mode
from vlmppi.world import load_scene

settings = Settings()
scene = load_scene("apartment", settings.world.scenes_dir)
mode = resolve_mode(sys.argv[1] if len(sys.argv) > 1 else "left_hug")
flight = fly_mode(settings, scene, mode.index, seed=0)
print(json.dumps({"mode": mode.key, **flight.summary}))
