"""Ask the offline selector one instruction at the mission start and save the FPV overlay it saw.

    .venv/bin/python examples/ground_one_prompt.py "go over the boxes" overlay.png

Shows: the six candidates planned at the start, projected on the rendered FPV image, the selector's answer.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from vlmppi.config import Settings
from vlmppi.runtime.ground import ground
from vlmppi.world import load_scene

settings = Settings()
scene = load_scene("apartment", settings.world.scenes_dir)
prompt = sys.argv[1] if len(sys.argv) > 1 else "go over the boxes"
out = sys.argv[2] if len(sys.argv) > 2 else "overlay.png"
print(json.dumps(ground(settings, scene, [prompt], overlay_path=out)[0]))
