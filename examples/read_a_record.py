"""Read a flight record (MCAP) back: the channels, their counts, and one figure computed from telemetry.

    .venv/bin/python examples/read_a_record.py                      # flies high_fly, then reads its record
    .venv/bin/python examples/read_a_record.py runs/.../flight.mcap

Shows: the record every flight writes, read with the `mcap` library's stream reader through
`read_record` (which also reads a file cut short by a crash). Times are seconds from the flight's start.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from vlmppi.config import Settings
from vlmppi.runtime.records import read_record

if len(sys.argv) > 1:
    path = Path(sys.argv[1])
else:
    from vlmppi.runtime.flight import fly_mode
    from vlmppi.world import load_scene

    settings = Settings()
    path = fly_mode(settings, load_scene("apartment", settings.world.scenes_dir), 4).record
rec = read_record(path)
altitude = [m["altitude_m"] for _, m in rec.messages["/telemetry"]]
print(
    json.dumps(
        {
            "record": str(path),
            "complete": rec.complete,
            "outcome": rec.outcome,
            "duration_s": rec.duration_s,
            "counts": {t: len(v) for t, v in sorted(rec.messages.items())},
            "max_altitude_m": max(altitude),
        }
    )
)
