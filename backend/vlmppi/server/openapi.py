"""The OpenAPI document with the limits of the console that runs: what the models cannot know when they are
declared (messages.py) is filled in here from the running service, so that /openapi.json states exactly what
the server accepts (tests/test_api_limits.py probes every limit and runs schemathesis on it).

- a mode lock takes a registered key (an enum, plug-ins included) or an index 0..n-1;
- an instruction is at most ``grounding.instruction_max_chars`` long and not only whitespace;
- a start's scene is a bundled one;
- each mode has its own PATCH path, ``/api/modes/<key>``, whose body holds that mode's parameters with their
  ranges and descriptions: a body's schema cannot depend on a path parameter's value, so the route
  ``/api/modes/{key}`` is listed once per registered key (another key answers 404);
- take-off and the emergency stop need ``confirm: true``.
"""

from __future__ import annotations

import copy

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from ..messages import standalone_schema
from ..modes import KEYS, MODES
from ..world.scene import list_scenes


def install_live_openapi(app: FastAPI, service) -> None:
    def openapi() -> dict:
        if app.openapi_schema is None:
            doc = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
            app.openapi_schema = live_limits(doc, service)
        return app.openapi_schema

    app.openapi = openapi


def _option(node: dict, kind: str) -> dict | None:
    for option in node.get("anyOf", [node]):
        if option.get("type") == kind:
            return option
    return None


def live_limits(doc: dict, service) -> dict:
    schemas = doc.get("components", {}).get("schemas", {})
    n = len(MODES)
    mode = schemas.get("ModeRequest", {}).get("properties", {}).get("mode")
    if mode is not None:
        text, index = _option(mode, "string"), _option(mode, "integer")
        if text is not None:
            text.pop("maxLength", None)
            text["enum"] = list(KEYS)
        if index is not None:
            index["maximum"] = n - 1
    cmd = schemas.get("CommandRequest", {}).get("properties", {}).get("text")
    if cmd is not None:
        cmd["maxLength"] = int(service.settings.grounding.instruction_max_chars)
        cmd["pattern"] = r"\S"  # not empty, not only whitespace
    scene = schemas.get("StartRequest", {}).get("properties", {}).get("scene")
    text = None if scene is None else _option(scene, "string")
    if text is not None:
        names = list_scenes(service.settings.world.scenes_dir)
        if names:
            text.pop("maxLength", None)
            text["enum"] = names
    for name in ("TakeoffRequest", "EmergencyStopRequest"):  # refused (422) unless confirm is true
        model = schemas.get(name)
        if model is not None and "confirm" in model.get("properties", {}):
            confirm = model["properties"]["confirm"]
            confirm.pop("default", None)
            confirm["const"] = True
            model["required"] = sorted({*model.get("required", []), "confirm"})
    _per_mode_paths(doc, service)
    return doc


def _per_mode_paths(doc: dict, service) -> None:
    paths = doc.get("paths", {})
    templated = paths.get("/api/modes/{key}", {}).get("patch")
    if templated is None:
        return
    for m in MODES:
        op = copy.deepcopy(templated)
        op["operationId"] = f"patch_mode_{m.key}"
        op["summary"] = f"Tune {m.name} or take it off the menu"
        op["parameters"] = [p for p in op.get("parameters", []) if p.get("name") != "key"]
        if not op["parameters"]:
            op.pop("parameters")
        params = standalone_schema(type(service.settings.modes.params(m.key)))
        params.pop("required", None)  # a patch names only what it changes
        params.pop("title", None)
        params["additionalProperties"] = False
        op["requestBody"] = {
            "required": True,
            "content": {
                "application/json": {
                    "schema": {
                        "type": "object",
                        "additionalProperties": False,
                        "title": f"ModePatch ({m.key})",
                        "properties": {
                            "enabled": {"anyOf": [{"type": "boolean"}, {"type": "null"}], "default": None},
                            "params": {
                                "anyOf": [params, {"type": "null"}],
                                "default": None,
                                "description": f"{m.name}'s guide parameters, validated against these ranges",
                            },
                        },
                    }
                }
            },
        }
        paths[f"/api/modes/{m.key}"] = {"patch": op}
    del paths["/api/modes/{key}"]  # what it would say of a body is said exactly, per mode, above
