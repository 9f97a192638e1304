"""Faithful local stand-ins for the hosted VLMs, on 127.0.0.1: an OpenAI-compatible chat server and a
server speaking the Gemini REST protocol (what google-genai sends and expects). The real client code
talks to them over real HTTP; the tests read back what arrived."""

from __future__ import annotations

import base64
import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeVlm:
    """behaviour: "answer" (the JSON below), "sleep" (slower than any timeout), "500", "garbage",
    "fenced", "digit", "out_of_range", "empty", "think" (a reasoning model: a <think> block with other
    digits and braces first), "example_first" (an example object echoed before the answer), "float_index",
    "no_json_schema" (HTTP 400 to response_format json_schema, as older llama.cpp and Ollama answer)."""

    def __init__(
        self, answer_index: int = 3, behaviour: str = "answer", sleep_s: float = 3.0, answer_fn=None, fail_every=0
    ):
        self.answer_index = answer_index
        self.behaviour = behaviour
        self.sleep_s = sleep_s
        self.answer_fn = answer_fn  # prompt text -> index: a model that reads the prompt (vlm-bench tests)
        self.fail_every = fail_every  # every n-th request answers HTTP 500
        self.requests: list[dict] = []
        self.port = free_port()
        self.server = ThreadingHTTPServer(("127.0.0.1", self.port), self._handler())
        self.server.daemon_threads = True
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.shutdown()
        self.server.server_close()

    def answer_text(self, body: dict | None = None) -> str:
        b = self.behaviour
        if self.answer_fn is not None and body is not None:
            return json.dumps({"index": int(self.answer_fn(prompt_text(body))), "reason": "read the prompt"})
        if b == "garbage":
            return "I think the drone should probably do something sensible here."
        if b == "fenced":
            return f'Sure!\n```json\n{{"index": {self.answer_index}, "reason": "fenced"}}\n```'
        if b == "digit":
            return str(self.answer_index)
        if b == "out_of_range":
            return '{"index": 9, "reason": "nine"}'
        if b == "empty":
            return ""
        if b == "think":
            return (
                "<think>The instruction asks for the wall. Options 1 and 2 {left, right}... maybe 0? "
                f'No. I will answer {{"index": 1}} -- no, {self.answer_index}.</think>\n'
                f'{{"index": {self.answer_index}, "reason": "thought it through"}}'
            )
        if b == "example_first":
            return (
                'The format is {"index": 0, "reason": "example"}. My answer: '
                f'{{"index": {self.answer_index}, "reason": "after the example"}}'
            )
        if b == "float_index":
            return f'{{"index": {self.answer_index}.0, "reason": "a float"}}'

        return json.dumps({"index": self.answer_index, "reason": "the fake picked it"})

    def _handler(self):
        fake = self

        class H(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *a):
                pass

            def _send(self, code, obj):
                body = json.dumps(obj).encode()
                self.send_response(code)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def do_POST(self):
                raw = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                body = json.loads(raw or b"{}")
                fake.requests.append(
                    {"path": self.path, "headers": {k.lower(): v for k, v in self.headers.items()}, "body": body}
                )
                if fake.behaviour == "sleep":
                    time.sleep(fake.sleep_s)
                if fake.behaviour == "500" or (fake.fail_every and len(fake.requests) % fake.fail_every == 0):
                    return self._send(
                        500, {"error": {"code": 500, "message": "model overloaded", "status": "INTERNAL"}}
                    )
                if (
                    fake.behaviour == "no_json_schema"
                    and (body.get("response_format") or {}).get("type") == "json_schema"
                ):
                    return self._send(
                        400,
                        {
                            "error": {
                                "message": "response_format type 'json_schema' is not supported by this server",
                                "type": "invalid_request_error",
                            }
                        },
                    )
                text = fake.answer_text(body)
                if self.path.endswith("/chat/completions"):
                    return self._send(
                        200,
                        {
                            "id": "chatcmpl-fake",
                            "object": "chat.completion",
                            "created": int(time.time()),
                            "model": body.get("model", "fake"),
                            "choices": [
                                {"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}
                            ],
                        },
                    )
                if ":generateContent" in self.path:
                    return self._send(
                        200,
                        {
                            "candidates": [
                                {"content": {"role": "model", "parts": [{"text": text}]}, "finishReason": "STOP"}
                            ]
                        },
                    )
                self._send(404, {"error": {"code": 404, "message": f"no route {self.path}"}})

        return H


def prompt_text(body: dict) -> str:
    """The text part of an OpenAI chat request or a Gemini generateContent request."""
    if "messages" in body:
        content = body["messages"][0]["content"]
        return next(c["text"] for c in content if c["type"] == "text") if isinstance(content, list) else content
    return next(p["text"] for p in body["contents"][0]["parts"] if "text" in p)


def openai_image_and_prompt(req: dict) -> tuple[bytes, str]:
    content = req["body"]["messages"][0]["content"]
    text = next(c["text"] for c in content if c["type"] == "text")
    url = next(c["image_url"]["url"] for c in content if c["type"] == "image_url")
    assert url.startswith("data:image/jpeg;base64,")
    return base64.b64decode(url.split(",", 1)[1]), text


def gemini_image_and_prompt(req: dict) -> tuple[bytes, str]:
    parts = req["body"]["contents"][0]["parts"]
    text = next(p["text"] for p in parts if "text" in p)
    inline = next(p.get("inlineData") or p.get("inline_data") for p in parts if "inlineData" in p or "inline_data" in p)
    data = inline["data"]
    return base64.urlsafe_b64decode(data + "=" * (-len(data) % 4)), text
