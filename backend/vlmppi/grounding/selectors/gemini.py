"""Gemini through the google-genai SDK: image part + prompt, a JSON-schema response, an explicit
timeout, no retries (the SDK retries only when told to; we never tell it)."""

from __future__ import annotations

import os
import time

from ...config import GeminiSelectorConfig
from .base import Candidates, Choice, SelectorError, parse_choice

GEMINI_SCHEMA = {
    "type": "OBJECT",
    "properties": {"index": {"type": "INTEGER"}, "reason": {"type": "STRING"}},
    "required": ["index", "reason"],
}


class GeminiSelector:
    name = "gemini"
    reads_image = True

    def __init__(self, cfg: GeminiSelectorConfig, timeout_s: float):
        from google import genai
        from google.genai import types

        key = cfg.api_key or os.environ.get("GEMINI_API_KEY")
        if not key:
            raise SelectorError(
                "config", "the gemini selector needs a key: set GEMINI_API_KEY (or VLMPPI_GROUNDING__GEMINI__API_KEY)"
            )
        self.cfg = cfg
        self.types = types
        opts = {"timeout": int(timeout_s * 1000)}  # the SDK takes milliseconds
        if cfg.base_url:
            opts.update(base_url=cfg.base_url, api_version="v1beta")
        self.client = genai.Client(api_key=key, vertexai=False, http_options=types.HttpOptions(**opts))

    def select(self, image_jpeg: bytes | None, instruction: str, candidates: Candidates, prompt: str) -> Choice:
        import httpx2
        from google.genai import errors

        t = self.types
        contents = ([t.Part.from_bytes(data=image_jpeg, mime_type="image/jpeg")] if image_jpeg else []) + [prompt]
        config = t.GenerateContentConfig(response_mime_type="application/json", response_schema=GEMINI_SCHEMA)
        t0 = time.monotonic()
        try:
            r = self.client.models.generate_content(model=self.cfg.model, contents=contents, config=config)
        except httpx2.TimeoutException as e:
            raise SelectorError("timeout", f"no answer within the timeout ({type(e).__name__})") from None
        except httpx2.TransportError as e:
            raise SelectorError("connection", f"cannot reach the Gemini endpoint: {e}") from None
        except errors.APIError as e:
            raise SelectorError("http", f"HTTP {e.code}: {str(e)[:200]}") from None
        latency = time.monotonic() - t0
        text = getattr(r, "text", None)
        idx, reason = parse_choice(text, candidates.available)
        return Choice(index=idx, reason=reason, latency_s=latency, raw=str(text)[:500])
