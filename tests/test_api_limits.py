"""The OpenAPI document states the server's real limits: every limit in /openapi.json is probed on a live
`vlmppi serve` (a value at the limit passes validation, one just past it is a 422 that names the field), and
schemathesis (a third-party fuzzer, the schema as its only knowledge) finds no 5xx and no response that
breaks the schema in a bounded run."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys

import httpx
import pytest

from conftest import ROOT
from console_server import ConsoleServer


@pytest.fixture(scope="module")
def server():
    with ConsoleServer("--time-scale", "1", "--latency", "1.0") as s:
        yield s


def _resolve(doc: dict, node: dict) -> dict:
    while "$ref" in node:
        node = doc["components"]["schemas"][node["$ref"].rsplit("/", 1)[-1]]
    return node


def _non_null(node: dict) -> list[dict]:
    return [o for o in node.get("anyOf", [node]) if o.get("type") != "null"]


def _just_past(x: float, up: bool) -> float:
    return math.nextafter(x, math.inf if up else -math.inf) if x else (1e-9 if up else -1e-9)


def probes(prop: dict) -> list[tuple[str, object, bool]]:
    """(what, value, valid) at and just past each limit of one property's schema."""
    out = []
    for opt in _non_null(prop):
        kind = opt.get("type")
        if "enum" in opt:
            out += [(f"enum {v!r}", v, True) for v in opt["enum"]]
            out.append(("not in the enum", "no-such-" + str(opt["enum"][0]), False))
        if "const" in opt:
            out += [(f"const {opt['const']!r}", opt["const"], True), ("not the const", not opt["const"], False)]
        if kind in ("number", "integer"):
            step = (lambda x, up: x + (1 if up else -1)) if kind == "integer" else _just_past
            if "minimum" in opt:
                out += [("minimum", opt["minimum"], True), ("below minimum", step(opt["minimum"], False), False)]
            if "maximum" in opt:
                out += [("maximum", opt["maximum"], True), ("above maximum", step(opt["maximum"], True), False)]
            if "exclusiveMinimum" in opt:
                lo = opt["exclusiveMinimum"]
                out += [("just above exclusiveMinimum", step(lo, True), True), ("exclusiveMinimum", lo, False)]
            if "exclusiveMaximum" in opt:
                hi = opt["exclusiveMaximum"]
                out += [("just below exclusiveMaximum", step(hi, False), True), ("exclusiveMaximum", hi, False)]
        if kind == "string" and "maxLength" in opt:
            n = opt["maxLength"]
            out += [("maxLength", "a" * n, True), ("past maxLength", "a" * (n + 1), False)]
        if kind == "array" and "prefixItems" in opt:
            for i, item in enumerate(opt["prefixItems"]):
                base = [_valid_number(x) for x in opt["prefixItems"]]
                for what, v, ok in probes(item):
                    value = list(base)
                    value[i] = v
                    out.append((f"[{i}] {what}", value, ok))
            n = len(opt["prefixItems"])
            out.append(("one item too many", [_valid_number(x) for x in opt["prefixItems"]] + [0.0], False))
            if n > 1:
                out.append(("one item too few", [_valid_number(x) for x in opt["prefixItems"]][:-1], False))
    return out


def _valid_number(node: dict) -> float:
    for key in ("minimum", "maximum"):
        if key in node:
            return node[key]
    if "exclusiveMinimum" in node:
        return node["exclusiveMinimum"] + 1e-3
    return 0.0


def base_body(body: dict) -> dict:
    """The required fields with valid values: the frame each probe changes one value in."""
    out = {}
    for name in body.get("required", []):
        opts = body["properties"][name].get("anyOf", [body["properties"][name]])
        if any(o.get("type") == "null" for o in opts):
            out[name] = None
            continue
        o = opts[0]
        out[name] = o["enum"][0] if "enum" in o else o.get("const", "keep to the left")
    return out


def body_operations(doc: dict):
    """(method, path, properties of the JSON body) of every operation that takes one."""
    for path, item in doc["paths"].items():
        for method, op in item.items():
            body = op.get("requestBody", {}).get("content", {}).get("application/json", {}).get("schema")
            if body is None:
                continue
            body = _resolve(doc, _non_null(body)[0])
            yield method, path, body


def nested(doc: dict, prop: dict) -> dict | None:
    """An object-valued property's own properties (a mode's params)."""
    for opt in _non_null(prop):
        opt = _resolve(doc, opt)
        if opt.get("type") == "object" and opt.get("properties"):
            return opt
    return None


def test_every_schema_limit_is_the_servers(server):
    doc = httpx.get(server.url + "/openapi.json", timeout=10).json()
    checked = []
    bad = []

    def send(method, path, body, label, valid):
        r = httpx.request(method.upper(), server.url + path, json=body, timeout=15)
        field = label.split(" ")[0]
        detail = r.json().get("detail", "") if r.headers.get("content-type", "").startswith("application/json") else ""
        refused_for_it = r.status_code == 422 and field.split(".")[-1] in detail
        checked.append(label)
        if valid and refused_for_it and "should be" in detail:
            bad.append(f"{label}: valid by the schema, refused: {detail}")
        if not valid and r.status_code != 422:
            bad.append(f"{label}: invalid by the schema, answered {r.status_code}: {r.text[:200]}")
        if r.status_code >= 500:
            bad.append(f"{label}: {r.status_code}")

    for method, path, body in body_operations(doc):
        base = base_body(body)
        for name, prop in body.get("properties", {}).items():
            inner = nested(doc, prop)
            if inner is not None:  # a mode's params: each parameter's limits, one at a time
                for pname, pprop in inner["properties"].items():
                    for what, value, ok in probes(pprop):
                        probe = {**base, name: {pname: value}}
                        send(method, path, probe, f"{name}.{pname} {what} {method} {path}", ok)
                continue
            for what, value, ok in probes(prop):
                send(method, path, {**base, name: value}, f"{name} {what} {method} {path}", ok)
        for name in body.get("required", []):  # a required field left out
            send(method, path, {k: v for k, v in base.items() if k != name}, f"{name} missing {method} {path}", False)
    # a query's limits: the event list
    for what, value, ok in probes({"type": "integer", "minimum": 1, "maximum": 500}):
        r = httpx.get(server.url + "/api/events", params={"limit": value}, timeout=10)
        assert (r.status_code == 200) == ok, (what, r.status_code)
    spec_limit = next(p for p in doc["paths"]["/api/events"]["get"]["parameters"] if p["name"] == "limit")["schema"]
    assert (spec_limit.get("minimum"), spec_limit.get("maximum")) == (1, 500)
    assert not bad, "\n".join(bad)
    # the limits that only the running console knows are in the document (server/openapi.py)
    assert any("instruction" in c or c.startswith("text maxLength") for c in checked)
    assert any(c.startswith("params.bias [1] maximum patch /api/modes/high_fly") for c in checked)
    assert any(c.startswith("params.delta_ref_m") for c in checked)
    assert any(c.startswith("mode enum 'left_hug'") for c in checked)
    assert any(c.startswith("confirm const True") for c in checked)
    assert len(checked) > 150, len(checked)
    assert httpx.post(server.url + "/api/mission/reset", timeout=15).status_code == 200


def test_nan_and_wrong_types_are_422(server):
    """The issue's inputs, by hand: NaN in a list, false as a mode, "false" as a boolean."""
    raw = b'{"params": {"bias": [0, NaN, 0, 0]}}'
    r = httpx.patch(server.url + "/api/modes/high_fly", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "params.bias.1" in r.json()["detail"] and "finite" in r.json()["detail"]
    raw = b'{"params": {"v_max_mps": Infinity}}'
    r = httpx.patch(server.url + "/api/modes/high_fly", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "finite" in r.json()["detail"]
    for body, needle in (
        ({"mode": False}, "mode"),
        ({"mode": True}, "mode"),
        ({"mode": "2"}, "unknown mode"),
        ({"mode": "Left Hug"}, "unknown mode"),
    ):
        r = httpx.post(server.url + "/api/mode", json=body, timeout=10)
        assert r.status_code == 422 and needle in r.json()["detail"], (body, r.text)
    for body in ({"enabled": "false"}, {"enabled": 0}, {"params": {"nominal_margin": 1}}, {"params": {"w_z": "8"}}):
        r = httpx.patch(server.url + "/api/modes/high_fly", json=body, timeout=10)
        assert r.status_code == 422, (body, r.text)
    modes = {m["key"]: m for m in httpx.get(server.url + "/api/modes").json()}
    assert modes["high_fly"]["enabled"] and modes["high_fly"]["params"]["bias"] == [0.0, 0.0, 1.0, 0.0]
    assert server.state()["mode_source"] != "lock"  # nothing above locked a mode
    r = httpx.post(server.url + "/api/command", json={"text": "x" * 501}, timeout=10)
    assert r.status_code == 422 and "limit is 500" in r.json()["detail"]
    doc = httpx.get(server.url + "/openapi.json").json()
    assert doc["components"]["schemas"]["CommandRequest"]["properties"]["text"]["maxLength"] == 500


SCHEMATHESIS = shutil.which("schemathesis", path=os.path.dirname(sys.executable))


@pytest.mark.skipif(SCHEMATHESIS is None, reason="schemathesis is not installed (pip install -e '.[test]')")
def test_schemathesis_finds_nothing(server, tmp_path):
    """schemathesis' coverage and fuzzing phases, every check, 45 s (~2 300 cases here, every operation in
    both phases; 90 s gave ~3 300 and found nothing more): no 5xx, no status code or body the schema
    does not state, no valid request refused (tests/schemathesis.toml says why a start may be), no invalid one
    taken. The MJPEG stream never ends, so it is left out; the loop is still healthy afterwards."""
    r = subprocess.run(
        [
            SCHEMATHESIS,
            "--config-file",
            str(ROOT / "tests" / "schemathesis.toml"),
            "run",
            server.url + "/openapi.json",
            "--exclude-path",
            "/stream/fpv",
            "--phases",
            "coverage,fuzzing",
            "--max-examples",
            "25",
            "--max-time",
            "45",
            "--request-timeout",
            "15",
            "--seed",
            "14",
            "--workers",
            "1",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=400,
        env=dict(os.environ, NO_COLOR="1"),
    )
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-6000:]
    assert "Test cases:" in out, out[-2000:]
    h = httpx.get(server.url + "/api/health", timeout=10)
    assert h.status_code == 200, h.text
    faults = [e for e in httpx.get(server.url + "/api/events", params={"limit": 500}).json() if e["kind"] == "fault"]
    assert not faults, faults
