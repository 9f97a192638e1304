"""Selectors: the tolerant parser, the offline selector (embedding, paraphrases, geometry), and the
openai and gemini clients against local servers speaking their protocols."""

import io

import numpy as np
import pytest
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


@pytest.mark.parametrize(
    "text,key",
    [
        ("don't go left, keep right", "right_hug"),
        ("not the left", "right_hug"),  # a negated side is evidence for the other
        ("don't go near the walls", "safe_center"),  # a negated nearness is clearance
        ("no detours", "shortest"),
        ("don't dawdle", "aggressive"),
        ("don't stay low", "high_fly"),
        ("don't climb", "shortest"),  # only rules one out: the default of the rest
        ("switch to the high fly mode", "high_fly"),  # named outright
        ("aggressive mode please", "aggressive"),
        ("the cyan one", "high_fly"),  # its colour
        ("option 3", "right_hug"),  # its index
        ("keep to the lfet", "left_hug"),  # a typo
        ("could you please, if you don't mind, fly a bit higher, thanks", "high_fly"),  # politeness and filler
        ("drone, expedite to the target, over", "aggressive"),  # radio: "over" at the end is not a height
        ("minimum distance to the goal", "shortest"),  # distance travelled, not distance from obstacles
        ("keep your distance from everything", "safe_center"),
        ("pass the table on its right", "right_hug"),
        ("keep the table on your right", "left_hug"),  # the drone passes left of it
        ("fly over the sofa", "high_fly"),
        ("don't drift away from the left wall", "left_hug"),  # a negated negator cancels
        ("hug the wall that is on your right", "right_hug"),  # a relative clause, not a place remark
        ("starboard side, wall following", "right_hug"),
        ("stay up top", "high_fly"),
        ("steer clear of everything", "safe_center"),
    ],
)
def test_offline_reads(offline, text, key):
    assert MODES[offline.intended_mode(text)[0]].key == key


def test_offline_named_mode_outranks_the_words(offline):
    intent = offline.understand("go fast, but take the green path")
    assert MODES[intent.index].key == "safe_center" and "named outright" in intent.why
    intent = offline.understand("not the red line, go quickly")  # a negated naming rules that mode out
    assert MODES[intent.index].key != "aggressive"


def test_offline_tie_rule_names_both(offline):
    intent = offline.understand("hurry, keep left")
    assert MODES[intent.index].key == "left_hug"  # a route word outranks a manner word
    assert {MODES[i].key for i in intent.tie} >= {"left_hug", "aggressive"} and "by the rule" in intent.why
    intent = offline.understand("quickly and carefully")  # two manner words: the first said
    assert MODES[intent.index].key == "aggressive" and len(intent.tie) == 2


@pytest.mark.parametrize(
    "text",
    [
        "what's the weather like in Lisbon",
        "land now",
        "how much battery is left",
        "xyzzy",
        "how fast can you go?",  # a question about the drone, though it holds a speed word
        "point the camera at the left wall",  # the camera, not the route
        "circle the table once",  # a manoeuvre, no route to the goal
    ],
)
def test_offline_says_none_rather_than_guess(offline, text):
    with pytest.raises(SelectorError) as e:
        offline.intended_mode(text)
    assert e.value.cause == "no_match" and "fits no mode" in str(e.value)


def test_offline_reads_the_mode_catalog_only(offline):
    """Per-mode data comes from the catalog: a catalog with other phrasings and hints changes the reading."""
    from vlmppi.grounding.selectors.offline import OfflineSelector

    def serving(mode, hints):
        return type(f"Swapped{type(mode).__name__}", (type(mode),), {"selector_hints": hints})()

    swapped = list(MODES)
    swapped[2] = serving(MODES[2], (("height", 1.0),))  # left_hug now "serves" height
    swapped[4] = serving(MODES[4], (("side", 1.0),))
    other = OfflineSelector(OfflineSelectorConfig(), encoder=offline.encoder, modes=swapped)
    assert other.intended_mode("climb up high")[0] == 2 and other.intended_mode("keep left")[0] == 4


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


def test_offline_geometry_in_a_room_it_has_never_seen(offline):
    """A mission along -y (left is +x) at another height: left, high and fast are measured in its frame."""
    c = fake_candidates()
    turn = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +x -> -y, +y -> +x
    s = c.states.copy()
    s[:, :, 0:3] = s[:, :, 0:3] @ turn.T + np.array([5.0, 2.0, 0.5])
    s[:, :, 3:6] = s[:, :, 3:6] @ turn.T
    rotated = Candidates(s, c.feasible, c.min_gap, np.array([5.0, 2.0, 1.5]), np.array([1.0, 0.0, 0.0]),
                         np.array([0.0, -1.0, 0.0]))  # fmt: skip
    for text, key in (("keep to the left", "left_hug"), ("stay on the right", "right_hug"), ("fly high", "high_fly"),
                      ("as fast as you can", "aggressive"), ("safety first", "safe_center")):  # fmt: skip
        assert offline.select(None, text, rotated, "").key == key, text


def with_objects(c, *objects):
    from vlmppi.grounding.selectors.geometry import SceneObject, singular

    c.objects = tuple(SceneObject(n, frozenset([singular(n)]), np.array(lo), np.array(hi)) for n, lo, hi in objects)
    return c


def test_offline_object_relations_use_the_scene(offline):
    # a crate 1.5-2.5 m ahead across the axis (0.2 m right to 0.6 m left of it), 0.9 m tall: right_hug
    # (0.4-0.67 m right where it passes) goes right of it, high_fly (1.5-1.8 m up) over it
    crate = ("crate", [1.5, -0.2, 0.0], [2.5, 0.6, 0.9])
    c = offline.select(None, "pass the crate on its right", with_objects(fake_candidates(), crate), "")
    assert c.key == "right_hug" and "right of the crate" in c.reason
    c = offline.select(None, "fly over the crate", with_objects(fake_candidates(), crate), "")
    assert c.key == "high_fly" and "over the crate" in c.reason
    # the high_fly candidate is infeasible: the feasible one that clears the crate's top is taken
    feas = (True, True, True, True, False, True)
    c = offline.select(None, "go over the crate", with_objects(fake_candidates(feasible=feas), crate), "")
    assert c.key != "high_fly" and "not feasible" in c.reason
    # a thing the scene does not have: the words decide, and the reason does not pretend otherwise
    c = offline.select(None, "pass the piano on its left", with_objects(fake_candidates(), crate), "")
    assert c.key == "left_hug" and "piano" not in c.reason
    # beyond the horizon (the candidates end at 3 m): going by the words
    far = ("table", [6.0, -0.5, 0.0], [7.0, 0.5, 0.75])
    c = offline.select(None, "fly over the table", with_objects(fake_candidates(), far), "")
    assert c.key == "high_fly" and "does not reach the table" in c.reason


PLUGIN = ROOT / "examples" / "custom_mode.py"


def seven_candidates(low_z=0.6, **kw):
    """fake_candidates plus a seventh (low_fly's row) that flies at ``low_z``."""
    c = fake_candidates(**kw)
    s = np.concatenate([c.states, c.states[:1]], axis=0)
    s[6, :, 2] = low_z
    return Candidates(s, np.append(c.feasible, True), np.append(c.min_gap, 0.3), c.mission_start, c.n_lat, c.n_long)


def test_offline_reads_a_plugin_mode_from_its_own_file(offline):
    """examples/custom_mode.py (low_fly) gives phrases but no hints: the selector reads them from its
    description and phrases (height -1), and then understands unseen words for it, its name, its colour
    (orange, which the paper's six would read as red), its index, and checks the geometry (the lowest)."""
    from vlmppi.grounding.selectors.offline import OfflineSelector, mode_hints
    from vlmppi.modes import MODES, registered

    with registered(PLUGIN):
        low = MODES.by_key["low_fly"]
        assert low.selector_hints is None and mode_hints(low) == {"height": -1.0}
        sel = OfflineSelector(OfflineSelectorConfig(), encoder=offline.encoder)
        for text in ("skim just above the floor", "get down low under the clutter", "take the low fly route",
                     "the orange line", "option 6", "descend and stay near the ground"):  # fmt: skip
            assert MODES[sel.intended_mode(text)[0]].key == "low_fly", text
        for text, key in (("the red line", "aggressive"), ("fly high over everything", "high_fly"),
                          ("keep to the left", "left_hug")):  # fmt: skip
            assert MODES[sel.intended_mode(text)[0]].key == key, text
        c = sel.select(None, "stay low", seven_candidates(), "")
        assert c.key == "low_fly" and c.index == 6
        # its own candidate does not fly low now (1.0 m, like the others, while shortest is at 0.5 m): the
        # feasible one that does it most
        cand = seven_candidates(low_z=1.0)
        cand.states[0, :, 2] = 0.5
        c = sel.select(None, "stay low", cand, "")
        assert c.key == "shortest" and "low_fly falls short on height" in c.reason
    assert "low_fly" not in MODES.by_key


def test_a_plugin_with_only_a_prompt_line_is_read_from_it(offline, tmp_path):
    """No phrases, no hints: the description is the phrase and says which aspect it serves."""
    from vlmppi.grounding.selectors.offline import OfflineSelector, mode_hints
    from vlmppi.modes import MODES, registered

    src = PLUGIN.read_text().replace('    phrases = ("fly low near the floor", "stay low", "keep close to the ground", '
                                     '"go down and fly low")\n', "")  # fmt: skip
    assert "phrases =" not in src
    path = tmp_path / "bare_low.py"
    path.write_text(src)
    with registered(path):
        low = MODES.by_key["low_fly"]
        assert low.phrases == () and mode_hints(low) == {"height": -1.0}
        sel = OfflineSelector(OfflineSelectorConfig(), encoder=offline.encoder)
        assert MODES[sel.intended_mode("hug the floor, stay beneath the obstacles")[0]].key == "low_fly"


def test_a_hint_on_an_unknown_aspect_is_refused(offline):
    from vlmppi.grounding.selectors.offline import OfflineSelector
    from vlmppi.modes import ModeError

    odd = type("Odd", (type(MODES[0]),), {"selector_hints": (("colourfulness", 1.0),)})()
    with pytest.raises(ModeError, match="colourfulness"):
        OfflineSelector(OfflineSelectorConfig(), encoder=offline.encoder, modes=[*MODES, odd])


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


@pytest.mark.parametrize(
    "behaviour,idx", [("fenced", 2), ("digit", 4), ("think", 2), ("example_first", 4), ("float_index", 1)]
)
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


def test_openai_falls_back_once_when_the_server_refuses_structured_output():
    """A server that answers 400 to response_format json_schema (older llama.cpp, Ollama): the client says so
    once, asks again without it, and asks without it from then on; other 4xx are reported as they are."""
    with FakeVlm(behaviour="no_json_schema", answer_index=2) as fake:
        sel = openai_selector(fake.url)
        c = sel.select(a_jpeg(), "x", fake_candidates(), "p")
        assert (
            c.index == 2 and "refused" in c.extra["structured_output"] and "json_schema" in c.extra["structured_output"]
        )
        assert [("response_format" in r["body"]) for r in fake.requests] == [True, False]
        c = sel.select(a_jpeg(), "x", fake_candidates(), "p")
        assert c.index == 2 and len(fake.requests) == 3 and "response_format" not in fake.requests[2]["body"]
    with FakeVlm(behaviour="500") as fake:  # a 5xx is no refusal of the format: one attempt, its cause
        with pytest.raises(SelectorError) as e:
            openai_selector(fake.url).select(a_jpeg(), "x", fake_candidates(), "p")
        assert e.value.cause == "http" and len(fake.requests) == 1
