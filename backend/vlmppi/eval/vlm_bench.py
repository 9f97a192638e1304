"""`vlmppi vlm-bench DIR --selector openai|gemini|offline`: ask a selector every item of a dataset made by
`vlmppi ground --dataset DIR` and measure it before flying it.

Each item is asked exactly as in flight: the overlay JPEG, the item's prompt, its candidates. The answer
is right when it is the intended index; an answer of "fits no mode" (the offline selector's none) counts as
keeping the flown mode, which is what a line that fits no mode expects. A failure (timeout, HTTP error,
refused connection, unparseable or out-of-range or infeasible answer) counts as wrong and is tallied by
cause. Latency percentiles are over the answered calls (wall time of each call, measured here).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ..modes import MODES


class DatasetError(ValueError):
    pass


def load_manifest(folder: Path) -> list[dict]:
    folder = Path(folder)
    path = folder / "manifest.jsonl"
    if not path.is_file():
        raise DatasetError(f"{folder} holds no manifest.jsonl: make one with `vlmppi ground --dataset {folder}`")
    items = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            item = json.loads(line)
            for k in ("image", "instruction", "intended", "prompt", "candidates"):
                item[k]
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise DatasetError(f"{path}:{n}: not a dataset item ({type(e).__name__}: {e})") from None
        items.append(item)
    if not items:
        raise DatasetError(f"{path} is empty")
    return items


def _candidates(folder: Path, rel: str, cache: dict):
    from ..grounding.selectors.base import Candidates
    from ..grounding.selectors.geometry import SceneObject

    if rel not in cache:
        d = json.loads((folder / rel).read_text())
        objects = tuple(
            SceneObject(o["name"], frozenset(o["words"]), np.array(o["lo"]), np.array(o["hi"]))
            for o in d.get("objects", [])
        )
        cache[rel] = Candidates(
            states=np.array(d["states"]),
            feasible=np.array(d["feasible"], dtype=bool),
            min_gap=np.array(d["min_gap"]),
            mission_start=np.array(d["mission_start"]),
            n_lat=np.array(d["n_lat"]),
            n_long=np.array(d["n_long"]),
            objects=objects,
        )
    return cache[rel]


def run_bench(selector, folder: Path, limit: int | None = None, progress=None) -> dict:
    from ..grounding.selectors.base import SelectorError

    folder = Path(folder)
    items = load_manifest(folder)[:limit] if limit else load_manifest(folder)
    cache: dict = {}
    rows = []
    for i, item in enumerate(items):
        jpeg = (folder / item["image"]).read_bytes()
        cands = _candidates(folder, item["candidates"], cache)
        t0 = time.monotonic()
        try:
            choice = selector.select(jpeg, item["instruction"], cands, item["prompt"])
            answer, cause = choice.index, None
        except SelectorError as e:
            answer, cause = (item.get("flown"), None) if e.cause == "no_match" else (None, e.cause)
        except Exception as e:  # an SDK surprise is a failure of that item, not of the benchmark
            answer, cause = None, f"error:{type(e).__name__}"
        latency = time.monotonic() - t0
        rows.append({"id": item.get("id", str(i)), "key": item.get("intended_key"), "intended": item["intended"],
                     "answer": answer, "cause": cause, "latency_s": latency})  # fmt: skip
        if progress:
            progress(i + 1, len(items))
    return summarize(rows, selector)


def summarize(rows: list[dict], selector) -> dict:
    keys = [m.key for m in MODES] + ["none"]
    per_mode = {}
    for k in keys:
        sel = [r for r in rows if r["key"] == k]
        if sel:
            c = sum(r["answer"] == r["intended"] for r in sel)
            per_mode[k] = {"n": len(sel), "correct": c, "accuracy": round(c / len(sel), 4)}
    answered = [r["latency_s"] for r in rows if r["cause"] is None]
    failures: dict[str, int] = {}
    for r in rows:
        if r["cause"]:
            failures[r["cause"]] = failures.get(r["cause"], 0) + 1
    correct = sum(r["answer"] == r["intended"] for r in rows)
    return {
        "selector": selector.name,
        "model": getattr(getattr(selector, "cfg", None), "model", None) if selector.name != "offline" else None,
        "items": len(rows),
        "correct": correct,
        "accuracy": round(correct / len(rows), 4) if rows else None,
        "per_mode": per_mode,
        "latency_s": {
            "p50": round(float(np.percentile(answered, 50)), 4) if answered else None,
            "p95": round(float(np.percentile(answered, 95)), 4) if answered else None,
        },
        "failures": failures,
        "answered": len(answered),
    }


def format_bench(res: dict) -> str:
    lines = [
        f"selector {res['selector']}" + (f" ({res['model']})" if res.get("model") else "")
        + f": {res['correct']}/{res['items']} = {100 * (res['accuracy'] or 0):.1f} % intended",
        "",
        "| mode | items | correct | accuracy |",
        "|---|---|---|---|",
    ]  # fmt: skip
    for k, v in res["per_mode"].items():
        lines.append(f"| {k} | {v['n']} | {v['correct']} | {100 * v['accuracy']:.1f} % |")
    lat = res["latency_s"]
    fmt = lambda x: "—" if x is None else f"{x:.3f} s"  # noqa: E731
    lines += ["", f"latency p50 {fmt(lat['p50'])}, p95 {fmt(lat['p95'])} over {res['answered']} answered calls"]
    fails = ", ".join(f"{k} {v}" for k, v in sorted(res["failures"].items())) or "none"
    lines.append(f"failures by cause: {fails}")
    return "\n".join(lines)
