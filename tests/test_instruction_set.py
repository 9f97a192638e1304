"""The instruction set (benchmarks/instructions/): its size and split, that no evaluation line is one of
the selector's reference phrasings, and the offline selector's accuracy on it."""

import re

import numpy as np
import pytest

from vlmppi.config import OfflineSelectorConfig
from vlmppi.eval.instructions import load_instructions, score
from vlmppi.eval.trials import LANGUAGE_INSTRUCTIONS
from vlmppi.modes import MODES


def norm(text: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9 ]+", " ", text.lower()).split())


LEARN = load_instructions("learn")
HELDOUT = load_instructions("heldout")
SUITE = [t for texts in LANGUAGE_INSTRUCTIONS.values() for t in texts]
REFERENCES = [p for m in MODES for p in m.phrases]


def test_size_styles_and_split():
    everything = LEARN + HELDOUT
    assert len(everything) >= 300
    for key in [m.key for m in MODES]:
        assert sum(i.mode == key for i in everything) >= 40, key
        assert any(i.mode == key for i in HELDOUT) and any(i.mode == key for i in LEARN)
    assert sum(i.mode is None for i in everything) >= 30
    assert len({i.style for i in HELDOUT}) >= 8  # several styles, each mode in most of them
    assert not {norm(i.text) for i in LEARN} & {norm(i.text) for i in HELDOUT}  # the parts do not overlap


def test_no_evaluation_instruction_is_a_reference_phrasing():
    refs = {norm(p) for p in REFERENCES}
    assert all(m.phrases for m in MODES)
    for text in [i.text for i in HELDOUT] + SUITE:
        assert norm(text) not in refs, text
    assert not {norm(t) for t in SUITE} & refs  # the language suite uses none of them


def test_no_evaluation_instruction_is_a_near_copy_of_one():
    """Not word for word, nor nearly: every held-out and suite line's cosine to every reference < 0.95."""
    from vlmppi.grounding.embedding import default_encoder

    enc = default_encoder()
    e = enc.encode([i.text for i in HELDOUT] + SUITE).numpy()
    r = enc.encode(REFERENCES).numpy()
    assert float((e @ r.T).max()) < 0.95


@pytest.fixture(scope="module")
def offline():
    from vlmppi.grounding.selectors.offline import OfflineSelector

    return OfflineSelector(OfflineSelectorConfig())


def test_held_out_accuracy(offline):
    """The held-out part, never tuned on: every line that fits no mode answered none, and >= 98 % named right
    (measured: 1222/1246 = 98.1 %; misses listed in README). The floor is what is measured, so that a change
    that loses lines fails; blind writers' lines score 1052/1076 = 97.8 %, the project's own 170/170. Per mode
    >= 95 %: technical words ("geodesic", "medial axis") and speed idioms ("put the hammer down", "go like
    hell") are misses left as they are (aggressive 155/163)."""
    res = score(offline, HELDOUT)
    assert res["accuracy"] >= 0.98, res["misses"]
    assert res["per_mode"]["none"]["accuracy"] == 1.0, res["misses"]
    assert all(v["accuracy"] >= 0.95 for v in res["per_mode"].values()), res["per_mode"]


def test_learn_part_and_the_language_suite(offline):
    res = score(offline, LEARN)
    assert res["accuracy"] >= 0.99, res["misses"]
    assert res["per_mode"]["none"]["accuracy"] == 1.0, res["misses"]
    for key, texts in LANGUAGE_INSTRUCTIONS.items():
        for text in texts:
            assert MODES[offline.intended_mode(text)[0]].key == key, text


def test_accuracy_by_style_is_reported(offline):
    res = score(offline, HELDOUT[:30])
    assert set(res["per_style"]) <= {i.style for i in HELDOUT} and res["n"] == 30
    assert np.isclose(res["accuracy"], res["correct"] / 30)
