"""The registry of modes: the paper's six at indices 0-5 in its order, plug-ins appended after them.

``MODES``, ``KEYS`` and ``BY_KEY`` are live: a plug-in registered later shows in all three (and so in
the planner, the prompt, the overlay, the API, the page, the records and the evaluation).
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from .base import Mode


class ModeError(ValueError):
    """A mode or a plug-in that cannot be used: unknown key, a bad plug-in file, a key taken twice."""


class ModeRegistry(Sequence):
    def __init__(self):
        self._modes: list[Mode] = []
        self.by_key: dict[str, Mode] = {}

    def __getitem__(self, i):
        return self._modes[i]

    def __len__(self) -> int:
        return len(self._modes)

    def __iter__(self) -> Iterator[Mode]:
        return iter(list(self._modes))

    def __repr__(self) -> str:
        return f"ModeRegistry({', '.join(m.key for m in self._modes)})"

    def add(self, mode: Mode) -> Mode:
        for attr in ("key", "name", "colour", "colour_name", "description"):
            if not isinstance(getattr(mode, attr, None), str) or not getattr(mode, attr):
                raise ModeError(f"mode {type(mode).__name__} needs a non-empty string {attr!r}")
        key = mode.key
        if not key.isidentifier() or key != key.lower() or key == "plugins":
            raise ModeError(f"mode key {key!r} must be a lower-case identifier (and not 'plugins')")
        if key in self.by_key:
            raise ModeError(f"a mode with key {key!r} is registered already")
        colour = mode.colour.lower()
        if len(colour) != 7 or colour[0] != "#" or any(c not in "0123456789abcdef" for c in colour[1:]):
            raise ModeError(f"mode {key}: colour must be '#rrggbb', got {mode.colour!r}")
        mode.index = len(self._modes)
        self._modes.append(mode)
        self.by_key[key] = mode
        return mode

    def _truncate(self, n: int) -> None:
        for m in self._modes[n:]:
            del self.by_key[m.key]
        del self._modes[n:]


class _Keys(Sequence):
    """The registered keys in index order, live; compares equal to a tuple of the same keys."""

    def __init__(self, registry: ModeRegistry):
        self._r = registry

    def __getitem__(self, i):
        return self._r[i].key if isinstance(i, int) else tuple(m.key for m in self._r[i])

    def __len__(self) -> int:
        return len(self._r)

    def __eq__(self, other) -> bool:
        return isinstance(other, Sequence) and tuple(self) == tuple(other)

    def __hash__(self):
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))


MODES = ModeRegistry()
KEYS = _Keys(MODES)
BY_KEY = MODES.by_key


def register(cls: type[Mode]) -> type[Mode]:
    """Class decorator: register one instance of a Mode subclass (what a plug-in file does)."""
    MODES.add(cls())
    return cls


def resolve_mode(value: str | int) -> Mode:
    """A mode from its key or its index (as int or digit string); ValueError names the choices."""
    if isinstance(value, int) or (isinstance(value, str) and value.strip().lstrip("-").isdigit()):
        i = int(value)
        if 0 <= i < len(MODES):
            return MODES[i]
        raise ModeError(f"mode index {i} out of range 0..{len(MODES) - 1}")
    key = str(value).strip().lower().replace("-", "_").replace(" ", "_")
    if key in BY_KEY:
        return BY_KEY[key]
    raise ModeError(f"unknown mode {value!r}; choose one of {', '.join(KEYS)} or an index 0-{len(MODES) - 1}")


_loaded: dict[Path, list[Mode]] = {}


def load_plugin(path: str | Path) -> list[Mode]:
    """Import a plug-in file (it registers its modes with ``@register``); loading a file again is a no-op.
    Returns the modes it registered. A file that is missing, fails to import or registers nothing is a
    ModeError with one line that says why."""
    p = Path(path).expanduser().resolve()
    if p in _loaded:
        return _loaded[p]
    if not p.is_file():
        raise ModeError(f"mode plug-in not found: {path}")
    name = f"vlmppi_plugin_{p.stem}_{hashlib.sha1(str(p).encode()).hexdigest()[:8]}"
    spec = importlib.util.spec_from_file_location(name, p)
    if spec is None or spec.loader is None:
        raise ModeError(f"mode plug-in {path} is not a Python file")
    module = importlib.util.module_from_spec(spec)
    before = len(MODES)
    sys.modules[name] = module  # dataclasses and pickling look a module up by name
    try:
        spec.loader.exec_module(module)
    except ModeError as e:
        MODES._truncate(before)
        del sys.modules[name]
        raise ModeError(f"mode plug-in {path}: {e}") from None
    except Exception as e:
        MODES._truncate(before)
        del sys.modules[name]
        raise ModeError(f"mode plug-in {path} failed to load: {type(e).__name__}: {e}") from None
    new = list(MODES)[before:]
    if not new:
        raise ModeError(f"mode plug-in {path} registered no mode (decorate its Mode subclass with @register)")
    _loaded[p] = new
    return new


@contextmanager
def registered(*plugins: str | Path):
    """The given plug-in files loaded inside the block only (tests and scripts that must leave the
    registry as they found it)."""
    before = len(MODES)
    loaded = dict(_loaded)
    try:
        for p in plugins:
            load_plugin(p)
        yield list(MODES)[before:]
    finally:
        MODES._truncate(before)
        _loaded.clear()
        _loaded.update(loaded)
