"""Selectors: select(image, instruction, candidates, catalog) -> Choice, or raise SelectorError."""

from .base import Candidates, Choice, Selector, SelectorError, parse_choice

__all__ = ["Candidates", "Choice", "Selector", "SelectorError", "parse_choice", "make_selector"]


def make_selector(settings, name: str | None = None) -> Selector:
    """The configured selector; a missing key fails here, at start-up, with one line."""
    name = name or settings.grounding.selector
    if name == "offline":
        from .offline import OfflineSelector

        return OfflineSelector(settings.grounding.offline)
    if name == "openai":
        from .openai_compat import OpenAISelector

        return OpenAISelector(settings.grounding.openai, settings.grounding.timeout_s)
    if name == "gemini":
        from .gemini import GeminiSelector

        return GeminiSelector(settings.grounding.gemini, settings.grounding.timeout_s)
    raise SelectorError("config", f"unknown selector {name!r}; choose offline, openai or gemini")
