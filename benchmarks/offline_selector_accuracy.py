"""Accuracy of the offline selector on the project's paraphrase set (benchmarks/paraphrases.yaml).

    .venv/bin/python benchmarks/offline_selector_accuracy.py [--json]

Reads each instruction as the selector does (embedding + cue words) and reports, per mode and overall,
how often it names the intended mode. Misses are listed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))

from vlmppi.config import Settings  # noqa: E402
from vlmppi.grounding.selectors.base import SelectorError  # noqa: E402
from vlmppi.grounding.selectors.offline import OfflineSelector  # noqa: E402
from vlmppi.modes import MODES  # noqa: E402


def accuracy(selector: OfflineSelector, phrases: dict[str, list[str]]) -> dict:
    per_mode, misses = {}, []
    for key, texts in phrases.items():
        hits = 0
        for text in texts:
            try:
                got = MODES[selector.intended_mode(text)[0]].key
            except SelectorError:
                got = "no match"
            hits += got == key
            if got != key:
                misses.append({"instruction": text, "expected": key, "got": got})
        per_mode[key] = {"n": len(texts), "correct": hits, "accuracy": round(hits / len(texts), 3)}
    n = sum(v["n"] for v in per_mode.values())
    c = sum(v["correct"] for v in per_mode.values())
    return {"overall": round(c / n, 4), "n": n, "correct": c, "per_mode": per_mode, "misses": misses}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    phrases = yaml.safe_load((ROOT / "benchmarks" / "paraphrases.yaml").read_text())
    res = accuracy(OfflineSelector(Settings().grounding.offline), phrases)
    if args.json:
        print(json.dumps(res))
    else:
        for k, v in res["per_mode"].items():
            print(f"{k:12s} {v['correct']:2d}/{v['n']:2d}  {100 * v['accuracy']:.0f} %")
        print(f"overall      {res['correct']}/{res['n']}  {100 * res['overall']:.1f} %")
        for m in res["misses"]:
            print(f"  miss: {m['instruction']!r} -> {m['got']} (meant {m['expected']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
