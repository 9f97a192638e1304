"""`vlmppi ground --dataset` and `vlmppi vlm-bench` end to end: a real dataset rendered from a bundled and a
generated room, then benchmarked through the real openai and gemini clients against the local servers of
fake_vlm.py (one that reads the prompt, one that fails every third call) and with the offline selector."""

import json
import os
import re
import subprocess
import sys

import pytest
from PIL import Image

from conftest import ROOT
from fake_vlm import FakeVlm
from vlmppi.modes import MODES


def vlmppi(*args, env=None):
    e = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), OMP_NUM_THREADS="1", **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=e, cwd=ROOT, timeout=900
    )


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    folder = tmp_path_factory.mktemp("vlm") / "set"
    out = vlmppi("ground", "--dataset", str(folder), "--generated", "1", "--frames", "1", "--per-frame", "5", "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["rooms"] == 3 and summary["frames"] == 3 and summary["items"] == 15
    return folder


def test_the_dataset_holds_images_prompts_and_intended_indices(dataset):
    items = [json.loads(x) for x in (dataset / "manifest.jsonl").read_text().splitlines()]
    assert {i["room"] for i in items} >= {"apartment", "office"} and any(
        i["room"].startswith("generated") for i in items
    )
    for it in items:
        img = Image.open(dataset / it["image"])
        assert img.size == (640, 480) and img.format == "JPEG"
        assert it["intended"] in it["available"]  # never asks for a mode that is not on offer
        if it["intended_key"] != "none":
            assert MODES[it["intended"]].key == it["intended_key"]
        else:
            assert it["intended"] == it["flown"]  # fits no mode: keep the flown one, as the prompt says
        assert f'Current operator instruction: "{it["instruction"]}"' in it["prompt"]
        assert (dataset / it["candidates"]).is_file()
    from vlmppi.world.generate import generate_room

    generated = next((dataset / "rooms").glob("*.xml"))
    assert generated.read_text() == generate_room(0).xml  # the rooms of `vlmppi scenes generate`, seed 0


def keyword_model(prompt: str) -> int:
    """A stand-in VLM that reads the instruction from the prompt and picks by keyword (often wrong on
    purpose: the benchmark must count what it gets right and what not)."""
    text = re.search(r'Current operator instruction: "(.*)"', prompt).group(1).lower()
    for word, idx in (("left", 2), ("right", 3), ("high", 4), ("fast", 5), ("safe", 1)):
        if word in text:
            return idx
    return 0


def test_vlm_bench_against_an_openai_compatible_server(dataset, tmp_path):
    items = [json.loads(x) for x in (dataset / "manifest.jsonl").read_text().splitlines()]
    expected = sum(keyword_model(i["prompt"]) == i["intended"] for i in items)
    with FakeVlm(answer_fn=keyword_model) as fake:
        out = vlmppi(
            "vlm-bench", str(dataset), "--selector", "openai", "--base-url", fake.url + "/v1", "--model", "fake-vl",
            "--out", str(tmp_path / "r.json"), env={"OPENAI_API_KEY": "sk-local"},
        )  # fmt: skip
        assert out.returncode == 0, out.stderr
        assert len(fake.requests) == len(items)
        assert all(r["body"]["model"] == "fake-vl" for r in fake.requests)
    res = json.loads((tmp_path / "r.json").read_text())
    assert res["items"] == len(items) and res["correct"] == expected and res["failures"] == {}
    assert res["latency_s"]["p50"] > 0 and res["latency_s"]["p95"] >= res["latency_s"]["p50"]
    assert sum(v["n"] for v in res["per_mode"].values()) == len(items)
    assert "| mode | items | correct | accuracy |" in out.stdout and "latency p50" in out.stdout
    assert f"{expected}/{len(items)}" in out.stdout


def test_vlm_bench_counts_failures_by_cause_through_gemini(dataset):
    with FakeVlm(answer_fn=keyword_model, fail_every=3) as fake:
        out = vlmppi(
            "vlm-bench", str(dataset), "--selector", "gemini", "--base-url", fake.url, "--limit", "9", "--json",
            env={"GEMINI_API_KEY": "AIza-local"},
        )  # fmt: skip
        assert out.returncode == 0, out.stderr
        assert all(":generateContent" in r["path"] for r in fake.requests)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["items"] == 9 and res["failures"] == {"http": 3} and res["answered"] == 6


def test_vlm_bench_with_the_offline_selector(dataset):
    out = vlmppi("vlm-bench", str(dataset), "--selector", "offline", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["selector"] == "offline" and res["items"] == 15 and res["failures"] == {}
    assert res["accuracy"] >= 0.7  # it reads no image but has the candidates' geometry


@pytest.mark.parametrize(
    "args,env,needle",
    [
        (["vlm-bench", "/nonexistent/set", "--selector", "offline"], {}, "no manifest.jsonl"),
        (["vlm-bench", "DATASET", "--selector", "openai"], {"OPENAI_API_KEY": ""}, "OPENAI_API_KEY"),
        (["vlm-bench", "DATASET", "--selector", "offline", "--limit", "0"], {}, "--limit"),
        (["ground", "--dataset", "DATASET"], {}, "not empty"),
        (["ground"], {}, "--prompt"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(dataset, args, env, needle):
    out = vlmppi(*[str(dataset) if a == "DATASET" else a for a in args], env=env)
    assert out.returncode == 2 and needle in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
