"""Messages declared once (vlmppi/messages.py): the page reads only fields the schema has, the telemetry's
fields are declared in one place, the record's channels carry the models' full schemas."""

import json
import re
from pathlib import Path

import pytest

from conftest import ROOT
from vlmppi import messages

SCHEMA = json.loads((ROOT / "shared" / "api.schema.json").read_text())
APP_JS = "\n".join(f.read_text() for f in sorted((ROOT / "frontend").glob("*.js")))  # app.js and panels.js
# the page's names for the messages (its header comment says the same)
PAGE_NAMES = {
    "s": ["Telemetry"],
    "last": ["Telemetry"],
    "sel": ["SelectorStatus"],
    "m": ["ModeInfo"],
    "mode": ["ModeInfo"],
    "c": ["Candidate"],
    "d": ["Decision"],
    "rp": ["ReplayState"],
    "cfg": ["ConsoleConfig"],
    "data": ["Ack", "ErrorOut"],
    "v": ["VehicleStatusOut"],
    "cam": ["CameraOut"],
    "sf": ["SafetyOut"],
    "lastEv": ["SafetyEventOut"],
    "ev": ["ConsoleEvent"],
    "sm": ["MissionSummary"],
    "mt": ["ModeTime"],
}


def _object_of(node: dict) -> dict | None:
    """The object schema a property holds (through $ref and `X | None`), or None for anything else."""
    if "$ref" in node:
        return SCHEMA["$defs"][node["$ref"].rsplit("/", 1)[-1]]
    for option in node.get("anyOf", []):
        found = _object_of(option)
        if found is not None:
            return found
    return node if node.get("type") == "object" and "properties" in node else None


def reads(name: str) -> list[list[str]]:
    """Every chain of property reads on variable ``name`` in app.js: s.selector.last_decision.reason ->
    ["selector", "last_decision", "reason"]."""
    pattern = re.compile(r"(?<![\w.$])" + re.escape(name) + r"((?:\.[A-Za-z_]\w*)+)")
    return [m.group(1).split(".")[1:] for m in pattern.finditer(APP_JS)]


def missing_fields(chain: list[str], model: str) -> str | None:
    node = SCHEMA["$defs"][model]
    for i, field in enumerate(chain):
        props = node.get("properties", {})
        if field not in props:
            return ".".join(chain[: i + 1])
        nxt = _object_of(props[field])
        if nxt is None:  # a string, number or list: what follows is a JavaScript method (toFixed, find, split)
            return None
        node = nxt
    return None


@pytest.mark.parametrize("name", sorted(PAGE_NAMES))
def test_the_page_reads_only_fields_the_schema_has(name):
    chains = reads(name)
    assert chains, f"app.js no longer uses {name!r}: update PAGE_NAMES"
    bad = []
    for chain in chains:
        misses = [missing_fields(chain, model) for model in PAGE_NAMES[name]]
        if all(miss is not None for miss in misses):  # no message of that name has it
            bad.append(f"{name}.{misses[0]}")
    assert not bad, f"app.js reads fields that {PAGE_NAMES[name]} lack: {sorted(set(bad))}"


def test_the_check_catches_a_missing_field():
    assert missing_fields(["selector", "last_decision", "reason"], "Telemetry") is None
    assert missing_fields(["selector", "last_decision", "colour"], "Telemetry") == "selector.last_decision.colour"
    assert missing_fields(["battery_pct"], "Telemetry") == "battery_pct"
    assert missing_fields(["replay", "playing"], "Telemetry") is None
    assert missing_fields(["scene", "split"], "Telemetry") is None  # a string's method


def test_each_telemetry_field_is_declared_once():
    """A field of the flight's telemetry is declared in messages.py and nowhere else in the backend: no
    second dict, tuple of names or model spells the shape out again."""
    # words used for other things too (FlightResult.planner_ms is the list of every step's; vehicle, safety and
    # camera are also config sections and the loop's parts)
    generic = {"t", "mode", "yaw", "selector", "instruction", "position", "velocity", "planner_ms"}
    generic |= {"vehicle", "safety", "camera", "stalled"}  # stalled: also the plan's flags and a campaign column
    generic |= {"real_time_factor"}  # also a column of the Betaflight SITL rig's report (sim/betaflight_sitl.py)
    names = [n for n in messages.FlightTelemetry.model_fields if n not in generic]
    backend = ROOT / "backend" / "vlmppi"
    offenders = []
    for path in backend.rglob("*.py"):
        if path.name == "messages.py":
            continue
        text = path.read_text()
        for n in names:
            declared = re.search(rf"^\s+{n}\s*:", text, re.M)
            literal = re.search(rf"[\"']{n}[\"']", text)
            if declared or literal:
                offenders.append(f"{path.relative_to(backend)}: {n}")
    assert not offenders, offenders


@pytest.mark.parametrize("model", [m for m in messages.MESSAGES.values()])
def test_standalone_schemas_are_full_and_self_contained(model):
    schema = messages.standalone_schema(model)
    text = json.dumps(schema)
    assert "$ref" not in text and "$defs" not in text
    assert set(schema["properties"]) == set(model.model_fields)
    for name in model.model_fields:
        assert schema["properties"][name], name


def test_nested_schemas_are_inlined():
    tel = messages.standalone_schema(messages.Telemetry)
    sel = _object_of(tel["properties"]["selector"]) or tel["properties"]["selector"]
    assert set(sel["properties"]) >= {"name", "status", "last_decision"}
    decision = next(o for o in sel["properties"]["last_decision"]["anyOf"] if o.get("type") == "object")
    assert "reason" in decision["properties"]


def test_api_schema_holds_every_message():
    assert set(SCHEMA["$defs"]) >= set(messages.MESSAGES)
    assert Path(ROOT / "shared" / "api.schema.json").read_text() == messages.api_schema_text()
