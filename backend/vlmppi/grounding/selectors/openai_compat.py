"""Any OpenAI-compatible chat server (OpenAI, vLLM, Ollama, llama.cpp): the overlay as a JPEG data URL,
structured output for the index where the server supports it, the tolerant parser otherwise."""

from __future__ import annotations

import base64
import logging
import os
import time

from ...config import OpenAISelectorConfig
from ..prompt import answer_schema
from .base import Candidates, Choice, SelectorError, parse_choice

log = logging.getLogger(__name__)


class OpenAISelector:
    name = "openai"
    reads_image = True

    def __init__(self, cfg: OpenAISelectorConfig, timeout_s: float):
        import openai

        key = cfg.api_key or os.environ.get("OPENAI_API_KEY")
        if not key:
            raise SelectorError(
                "config",
                "the openai selector needs a key: set OPENAI_API_KEY "
                "(or VLMPPI_GROUNDING__OPENAI__API_KEY; any value for a local server)",
            )
        self.cfg = cfg
        self._openai = openai
        # no silent retries: a failure is reported and the scheduler decides
        self.client = openai.OpenAI(base_url=cfg.base_url, api_key=key, timeout=timeout_s, max_retries=0)
        self.jpeg_quality = cfg.jpeg_quality
        self.structured = cfg.structured_output  # off once the server refuses it (older llama.cpp, Ollama)
        self.structured_refused = ""

    def select(self, image_jpeg: bytes | None, instruction: str, candidates: Candidates, prompt: str) -> Choice:
        content = [{"type": "text", "text": prompt}]
        if image_jpeg:
            url = "data:image/jpeg;base64," + base64.b64encode(image_jpeg).decode("ascii")
            content.append({"type": "image_url", "image_url": {"url": url}})
        messages = [{"role": "user", "content": content}]
        t0 = time.monotonic()
        if self.structured:
            try:
                r = self._ask(messages, structured=True)
            except SelectorError as e:
                if not self._refuses_structured_output(e):
                    raise
                # a server without structured output answers 400 to response_format: say so once, and ask
                # (this time and from now on) with the prompt's own JSON instruction and the tolerant parser
                self.structured = False
                self.structured_refused = str(e)[:200]
                log.warning("%s refuses structured output (%s): asking without it", self.cfg.base_url, e)
                r = self._ask(messages, structured=False)
        else:
            r = self._ask(messages, structured=False)
        latency = time.monotonic() - t0
        choices = getattr(r, "choices", None)
        if not choices or choices[0].message is None:
            raise SelectorError("unparseable", "the server's answer has no choices")
        text = choices[0].message.content
        idx, reason = parse_choice(text, candidates.available)
        extra = {"structured_output": "refused: " + self.structured_refused} if self.structured_refused else {}
        return Choice(index=idx, reason=reason, latency_s=latency, raw=str(text)[:500], extra=extra)

    def _ask(self, messages: list, structured: bool):
        oa = self._openai
        kwargs = {}
        if structured:
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "mode_choice", "strict": True, "schema": answer_schema()},
            }
        try:
            return self.client.chat.completions.create(model=self.cfg.model, messages=messages, **kwargs)
        except oa.APITimeoutError as e:
            raise SelectorError("timeout", f"no answer within the timeout ({e})") from None
        except oa.APIConnectionError as e:
            raise SelectorError("connection", f"cannot reach {self.cfg.base_url}: {e.__cause__ or e}") from None
        except oa.APIStatusError as e:
            raise SelectorError("http", f"HTTP {e.status_code}: {str(e)[:200]}", status=e.status_code) from None

    @staticmethod
    def _refuses_structured_output(e: SelectorError) -> bool:
        """A 400/422 that names the response format or its schema (not a bad key, a missing model, a 5xx)."""
        text = str(e).lower()
        return e.status in (400, 422) and any(
            w in text for w in ("response_format", "json_schema", "structured", "grammar", "schema")
        )
