"""Selectors: the tolerant parser, the offline selector (embedding, paraphrases, geometry), and the
openai and gemini clients against local servers speaking their protocols."""

import io
import sys

import numpy as np
import pytest
import yaml
from PIL import Image

from conftest import ROOT
from fake_vlm import FakeVlm, gemini_image_and_prompt, openai_image_and_prompt
from vlmppi.config import GeminiSelectorConfig, OfflineSelectorConfig, OpenAISelectorConfig
from vlmppi.grounding.selectors import SelectorError, parse_choice
from vlmppi.grounding.selectors.base import Candidates
from vlmppi.modes import MODES


@pytest.mark.parametrize(
    "text,idx",
    [
        ('{"index": 2, "reason": "left"}', 2),
        ('```json\n{"index": 4}\n```', 4),
        ('Answer: {"index": "1", "reason": "x"} done', 1),
        ("3", 3),
        ("Mode 5.", 5),
    ],
)
def test_parser_accepts(text, idx):
    assert parse_choice(text)[0] == idx


@pytest.mark.parametrize(
    "text,cause",
    [
        ("", "unparseable"),
        ("no idea", "unparseable"),
        ('{"index": 9}', "out_of_range"),
        ("between 2 and 3", "unparseable"),
        ('{"index": 1.5}', "unparseable"),
    ],
)
def test_parser_refuses(text, cause):
    with pytest.raises(SelectorError) as e:
        parse_choice(text)
    assert e.value.cause == cause


def test_parser_refuses_an_infeasible_index():
    with pytest.raises(SelectorError) as e:
        parse_choice('{"index": 2}', available=[0, 1, 3])
    assert e.value.cause == "infeasible"


def test_embedding_matches_the_reference_implementation():
    """Cosines measured with sentence-transformers on the same weights (all-MiniLM-L6-v2)."""
    from vlmppi.grounding.embedding import default_encoder

    enc = default_encoder()
    ref = [
        ("hug the right wall", "keep to the right side", 0.479),
        ("fly to the goal efficiently", "take the most direct route", 0.518),
        ("go as fast as you can", "hurry up", 0.472),
        ("fly higher", "go as fast as you can", 0.351),
    ]
    for a, b, cos in ref:
        e = enc.encode([a, b])
        assert float(e[0] @ e[1]) == pytest.approx(cos, abs=0.005)


@pytest.fixture(scope="module")
def offline():
    from vlmppi.grounding.selectors.offline import OfflineSelector

    return OfflineSelector(OfflineSelectorConfig())


def test_offline_paraphrase_accuracy(offline):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from offline_selector_accuracy import accuracy

    phrases = yaml.safe_load((ROOT / "benchmarks" / "paraphrases.yaml").read_text())
    assert all(len(v) >= 10 for v in phrases.values()) and set(phrases) == {m.key for m in MODES}
    res = accuracy(offline, phrases)
    assert res["overall"] >= 0.95, res["misses"]


def test_offline_negation_and_no_match(offline):
    assert MODES[offline.intended_mode("don't go left, keep right")[0]].key == "right_hug"
    with pytest.raises(SelectorError) as e:
        offline.intended_mode("what's the weather like in Lisbon")
    assert e.value.cause == "no_match"


def fake_candidates(feasible=(True,) * 6, lateral=(0.0, 0.1, 0.8, -0.8, 0.0, 0.05)):
    """Six straight 3 m candidates along +x at the given lateral offsets; high_fly climbs to 2 m."""
    K, H = 6, 33
    s = np.zeros((K, H, 7))
    t = np.linspace(0, 1, H)
    for k in range(K):
        s[k, :, 0] = 3.0 * t
        s[k, :, 1] = lateral[k] * t
        s[k, :, 2] = 1.0 + (1.0 * t if k == 4 else 0.0)
        s[k, :, 3] = 1.6 if k == 5 else 1.0
    return Candidates(
        states=s,
        feasible=np.array(feasible),
        min_gap=np.array([0.2, 0.6, 0.3, 0.3, 0.4, 0.1]),
        mission_start=np.array([0.0, 0.0, 1.0]),
        n_lat=np.array([0.0, 1.0, 0.0]),
        n_long=np.array([1.0, 0.0, 0.0]),
    )


def test_offline_checks_the_geometry(offline):
    c = offline.select(None, "keep to the left", fake_candidates(), "")
    assert c.key == "left_hug" and "no image" in c.reason
    # left_hug infeasible now: the feasible candidate that goes most left
    c = offline.select(None, "keep to the left", fake_candidates(feasible=(True, True, False, True, True, True)), "")
    assert c.key == "safe_center" and "not feasible" in c.reason
    # the left_hug candidate is not actually left, another one is
    c = offline.select(None, "keep to the left", fake_candidates(lateral=(0.0, 0.9, -0.1, -0.8, 0.0, 0.0)), "")
    assert c.key == "safe_center"
    with pytest.raises(SelectorError):
        offline.select(None, "keep left", fake_candidates(feasible=(False,) * 6), "")


JPEG = None


def a_jpeg():
    global JPEG
    if JPEG is None:
        buf = io.BytesIO()
        img = np.zeros((480, 640, 3), np.uint8)
        img[200:220, :, :] = (255, 0, 255)
        Image.fromarray(img).save(buf, format="JPEG")
        JPEG = buf.getvalue()
    return JPEG


def openai_selector(url, **kw):
    from vlmppi.grounding.selectors.openai_compat import OpenAISelector

    return OpenAISelector(
        OpenAISelectorConfig(base_url=url + "/v1", model="fake-vl", api_key="sk-local", **kw),
        timeout_s=kw.pop("timeout_s", 1.0) if "timeout_s" in kw else 1.0,
    )


def gemini_selector(url):
    from vlmppi.grounding.selectors.gemini import GeminiSelector

    return GeminiSelector(GeminiSelectorConfig(base_url=url, api_key="AIza-local"), timeout_s=1.0)


@pytest.mark.parametrize(
    "make,extract", [(openai_selector, openai_image_and_prompt), (gemini_selector, gemini_image_and_prompt)]
)
def test_vlm_clients_round_trip(make, extract):
    with FakeVlm(answer_index=3) as fake:
        sel = make(fake.url)
        c = sel.select(a_jpeg(), "hug the right wall", fake_candidates(), "PROMPT TEXT")
        assert c.index == 3 and c.reason == "the fake picked it" and c.latency_s > 0
        jpeg, prompt = extract(fake.requests[0])
        assert jpeg == a_jpeg() and prompt == "PROMPT TEXT"


def test_openai_asks_for_structured_output_and_sends_the_key():
    with FakeVlm() as fake:
        openai_selector(fake.url).select(a_jpeg(), "x", fake_candidates(), "p")
        req = fake.requests[0]
        assert req["path"] == "/v1/chat/completions"
        assert req["headers"]["authorization"] == "Bearer sk-local"
        rf = req["body"]["response_format"]
        assert rf["type"] == "json_schema" and rf["json_schema"]["schema"]["required"] == ["index", "reason"]
        assert req["body"]["model"] == "fake-vl"


def test_gemini_request_shape():
    with FakeVlm() as fake:
        gemini_selector(fake.url).select(a_jpeg(), "x", fake_candidates(), "p")
        req = fake.requests[0]
        assert req["path"] == "/v1beta/models/gemini-2.5-flash:generateContent"
        assert req["headers"]["x-goog-api-key"] == "AIza-local"
        assert req["body"]["generationConfig"]["responseMimeType"] == "application/json"
        assert len(fake.requests) == 1  # no silent retries


@pytest.mark.parametrize("make", [openai_selector, gemini_selector])
@pytest.mark.parametrize(
    "behaviour,cause",
    [
        ("sleep", "timeout"),
        ("500", "http"),
        ("garbage", "unparseable"),
        ("out_of_range", "out_of_range"),
        ("empty", "unparseable"),
    ],
)
def test_vlm_failures_are_reported_with_their_cause(make, behaviour, cause):
    with FakeVlm(behaviour=behaviour, sleep_s=2.0) as fake:
        with pytest.raises(SelectorError) as e:
            make(fake.url).select(a_jpeg(), "x", fake_candidates(), "p")
        assert e.value.cause == cause
        assert len(fake.requests) == 1  # exactly one attempt, no silent retry


@pytest.mark.parametrize("behaviour,idx", [("fenced", 2), ("digit", 4)])
def test_openai_tolerant_parser(behaviour, idx):
    with FakeVlm(behaviour=behaviour, answer_index=idx) as fake:
        assert (
            openai_selector(fake.url, structured_output=False).select(a_jpeg(), "x", fake_candidates(), "p").index
            == idx
        )


@pytest.mark.parametrize("make", [openai_selector, gemini_selector])
def test_connection_refused(make):
    from fake_vlm import free_port

    with pytest.raises(SelectorError) as e:
        make(f"http://127.0.0.1:{free_port()}").select(a_jpeg(), "x", fake_candidates(), "p")
    assert e.value.cause == "connection"


def test_missing_keys_fail_at_start_up(monkeypatch):
    from vlmppi.config import Settings
    from vlmppi.grounding.selectors import make_selector

    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("GEMINI_API_KEY", raising=False)
    for name, env in (("openai", "OPENAI_API_KEY"), ("gemini", "GEMINI_API_KEY")):
        with pytest.raises(SelectorError) as e:
            make_selector(Settings(), name)
        assert e.value.cause == "config" and env in str(e.value)
