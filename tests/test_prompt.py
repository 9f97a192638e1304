"""The prompt, in one place: what the overlay shows, the index <-> colour <-> description mapping, the
instruction history, the flown mode; and the scheduler handing it its history."""

from vlmppi.config import GroundingConfig
from vlmppi.grounding.prompt import HISTORY_SHOWN, selection_prompt
from vlmppi.grounding.scheduler import Decision, GroundingScheduler
from vlmppi.modes import MODES


def test_the_prompt_maps_index_colour_and_description():
    p = selection_prompt("now hug the right wall", [0, 1, 3, 5], history=[(0.0, "fly efficiently")], flown=0)
    for m in MODES:
        line = f"{m.index}: {m.name}, {m.colour_name} line - {m.description}"
        assert line + (" [not available now]" if m.index in (2, 4) else "") in p.splitlines()
    assert 'Current operator instruction: "now hug the right wall"' in p
    assert '- t = 0.0 s: "fly efficiently"' in p and "Flown now: 0 (Shortest)." in p
    assert "(0, 1, 3, 5)" in p and "numbered circle" in p and "legend" in p and "dashed" in p
    assert p.rstrip().endswith('{"index": <integer 0-5>, "reason": "<one short sentence>"}')


def test_the_history_is_the_last_few_and_the_first_query_has_none():
    history = [(float(i), f"instruction {i}") for i in range(9)]
    p = selection_prompt("latest", [0], history=history, flown=None)
    assert '"instruction 8"' in p and f'"instruction {8 - HISTORY_SHOWN}"' not in p
    assert "Earlier" not in selection_prompt("first", [0, 1])
    assert "choose 0 (Shortest)" in selection_prompt("first", [0, 1])  # nothing flown yet: the default


class _Sel:
    name = "offline"
    reads_image = False


def test_the_scheduler_gives_each_instruction_once_in_order():
    g = GroundingScheduler(GroundingConfig(), _Sel(), camera=None)
    for t, text in ((0.0, "a"), (5.0, "a"), (7.0, "b"), (12.0, "b"), (13.0, "c")):
        g.decisions.append(Decision(t_query=t, instruction=text, selector="offline"))
    assert g.instruction_history("c") == [(0.0, "a"), (7.0, "b")]
    assert g.instruction_history("d") == [(0.0, "a"), (7.0, "b"), (13.0, "c")]
    g.close()
