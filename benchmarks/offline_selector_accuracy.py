"""Accuracy of the offline selector on the instruction set (benchmarks/instructions/).

    .venv/bin/python benchmarks/offline_selector_accuracy.py [--part learn|heldout|both] [--json]

Reads each instruction as the selector does (words only, no geometry) and reports, per mode, per style and
overall, how often it names the intended mode ("none" for the lines that fit no mode). Misses are listed.
The held-out part is evaluation only: tune on the learn part.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))

from vlmppi.config import Settings  # noqa: E402
from vlmppi.eval.instructions import PARTS, load_instructions, score  # noqa: E402
from vlmppi.grounding.selectors.offline import OfflineSelector  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--part", choices=[*PARTS, "both"], default="both")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    selector = OfflineSelector(Settings().grounding.offline)
    parts = PARTS if args.part == "both" else (args.part,)
    res = {p: score(selector, load_instructions(p)) for p in parts}
    if args.json:
        print(json.dumps(res))
        return 0
    for p, r in res.items():
        print(f"{p}: {r['correct']}/{r['n']} = {100 * r['accuracy']:.1f} %")
        for k, v in r["per_mode"].items():
            print(f"  {k:12s} {v['correct']:3d}/{v['n']:3d}  {100 * v['accuracy']:.0f} %")
        print("  by style: " + ", ".join(f"{s} {v['correct']}/{v['n']}" for s, v in r["per_style"].items()))
        for m in r["misses"]:
            print(f"  miss [{m['style']}]: {m['instruction']!r} -> {m['got']} (meant {m['expected']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
