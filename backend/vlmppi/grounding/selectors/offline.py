"""The offline selector: no key, no network, no image.

It reads the instruction (``reading.py``: cues per aspect with negation, typos corrected, modes named
outright, objects the route is placed against), compares it with each mode's reference phrasings by
sentence embedding, and then checks the candidates' geometry: among what is feasible now it takes the
candidate that actually does what the words ask. Every per-mode fact it uses comes from the mode
catalog (``Mode.phrases``, ``Mode.selector_hints``, name, colour, description, index); the rest is
generic, so a plug-in mode is read like the paper's six: without phrases its description stands in,
without hints they are read from its description and phrases (``mode_hints``).

The decision, in order (README "Offline selector"):
1. a mode named outright (its name, its colour with "line/path/one", "mode 3") is taken; a negated
   naming ("not the red one") rules that mode out;
2. otherwise the modes the cues support (evidence . hints > 0) compete, with the embedding as a small
   tie-breaker; when two fit about equally (within ``TIE_MARGIN``) the rule is: a route word (side,
   height, wall) outranks a manner word (speed, clearance, directness), then the word said first,
   then the lower index; for two hugs asked for "the wall" with no side, the one whose candidate keeps
   closer to its wall. The reason names both;
3. an instruction that only rules modes out ("don't climb") leaves the default, Shortest, unless that
   is ruled out too (then the best embedding match among the rest);
4. with no cue at all the embedding decides, unless the text is a command that is not about the route
   (land, hover, turn around), its best match is weak (< ``min_similarity``) or it is nearer to the
   phrasings of requests that are not routes: then "none", no guess.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...config import OfflineSelectorConfig
from ...modes import MODES
from . import geometry
from .base import Candidates, Choice, SelectorError
from .lexicon import ASPECTS, ROUTE_ASPECTS
from .reading import Reading, read

CUE_MIN = 0.3  # hint . evidence above this: the words ask for that mode
EXCLUDE = 0.3  # below minus this: the words rule it out
W_SEM = 0.5  # weight of the embedding similarity next to the cues
TIE_MARGIN = 0.25
NONE_MARGIN = 0.02
# requests that are not a route: an instruction nearer to these than to every mode's phrasings fits none
NONE_PHRASES = (
    "land the drone now",
    "hover and hold your position here",
    "stop and wait",
    "go back to the starting point",
    "turn in place to face another direction",
    "take a photo or record a video",
    "check the battery level",
    "what time is it",
    "tell me something",
    "hello, how are you",
    "good job, well done",
    "I do not like this at all",
    "play some music",
    "open the door",
    "where is my phone",
    "random words with no meaning",
)


def mode_phrases(mode) -> tuple[str, ...]:
    """The phrasings the embedding compares with: the mode's own, or its prompt line."""
    return tuple(mode.phrases) or (mode.description,)


def mode_hints(mode) -> dict[str, float]:
    """The aspects a mode serves: its ``selector_hints``, or, when it gives none, what its description and
    phrases ask for, read as an instruction would be (each aspect's evidence over the largest, so the
    strongest is weight 1). A hint on an aspect the reading does not know is a ModeError."""
    from ...modes import ModeError

    if mode.selector_hints is not None:
        hints = dict(mode.selector_hints)
        unknown = sorted(set(hints) - set(ASPECTS))
        if unknown:
            raise ModeError(f"mode {mode.key}: selector_hints {unknown} are not among {', '.join(ASPECTS)}")
        return hints
    ev = dict.fromkeys(ASPECTS, 0.0)
    for text in (mode.description, *mode.phrases):
        for a, v in read(text, ()).evidence().items():
            ev[a] += v
    top = max(abs(v) for v in ev.values())
    return {a: round(v / top, 2) for a, v in ev.items() if top > 0 and abs(v) >= 0.25 * top}


@dataclass
class Intent:
    """What the words ask: a mode index or None (fits none), how that was read, and the modes that tied."""

    index: int | None
    why: str
    reading: Reading
    tie: list[int] = field(default_factory=list)
    score: float = 0.0


class OfflineSelector:
    name = "offline"
    reads_image = False

    def __init__(self, cfg: OfflineSelectorConfig, encoder=None, modes=MODES):
        from ..embedding import default_encoder

        self.cfg = cfg
        self.modes = tuple(modes)
        self.encoder = encoder or default_encoder()
        self.hints = [mode_hints(m) for m in self.modes]
        phrases = [(i, p) for i, m in enumerate(self.modes) for p in mode_phrases(m)]
        self._owner = np.array([i for i, _ in phrases])
        self._protos = self.encoder.encode([p for _, p in phrases]).numpy()
        self._none = self.encoder.encode(list(NONE_PHRASES)).numpy()

    # --- the words -----------------------------------------------------------------------------------

    def understand(self, instruction: str, objects=()) -> Intent:
        r = read(instruction, self.modes, geometry.object_words(objects))
        e = self.encoder.encode([r.clean]).numpy()[0]
        sims = self._protos @ e
        sem = np.array(
            [sims[self._owner == i].max() if (self._owner == i).any() else -1.0 for i in range(len(self.modes))]
        )
        none_sim = float((self._none @ e).max())
        ev = r.evidence()
        cue = np.array([sum(ev[a] * w for a, w in h.items()) for h in self.hints])
        fixed = "".join(f" (read {a!r} as {b!r})" for a, b in r.corrections)

        named = {i: v for i, v in r.named.items() if v > 0}
        if named:
            top = max(named.values())
            tied = sorted((i for i, v in named.items() if v == top), key=lambda i: r.named_at[i])
            i = tied[0]
            return Intent(i, f"{self.modes[i].key} named outright{fixed}", r, tied if len(tied) > 1 else [], 3.0)

        excluded = {i for i, v in r.named.items() if v < 0} | {i for i in range(len(self.modes)) if cue[i] < -EXCLUDE}
        score = cue + W_SEM * sem
        asked = [i for i in range(len(self.modes)) if cue[i] > CUE_MIN and i not in excluded]
        if asked:
            best = max(asked, key=lambda i: score[i])
            tied = [i for i in asked if score[i] >= score[best] - TIE_MARGIN]
            if len(tied) > 1:
                best = self._tie_rule(tied, ev, r)
                names = " and ".join(self.modes[i].key for i in tied)
                why = f"{names} fit; {self.modes[best].key} by the rule (route before manner, then first said)"
            else:
                why = f"the words ask for {self._aspects_of(best, ev)}"
            return Intent(best, why + fixed, r, tied if len(tied) > 1 else [], float(score[best]))

        if excluded:
            rest = [i for i in range(len(self.modes)) if i not in excluded]
            if not rest:
                return Intent(None, "it rules every mode out", r)
            if r.not_route or none_sim >= sem.max() - NONE_MARGIN:
                return Intent(None, "not about the route", r)
            best = 0 if 0 in rest else max(rest, key=lambda i: sem[i])
            out = ", ".join(self.modes[i].key for i in sorted(excluded))
            return Intent(best, f"it only rules out {out}; the default of the rest{fixed}", r, [], float(sem[best]))

        best = int(np.argmax(sem))
        if r.not_route:
            return Intent(None, "a command that is not about the route", r)
        if sem[best] < self.cfg.min_similarity or none_sim >= sem[best] - NONE_MARGIN:
            return Intent(None, f"no route words (best: {self.modes[best].key}, similarity {sem[best]:.2f})", r)
        return Intent(
            best, f"it reads like {self.modes[best].key} (similarity {sem[best]:.2f}){fixed}", r, [], float(sem[best])
        )

    def _aspects_of(self, i: int, ev: dict) -> str:
        parts = [a for a, w in self.hints[i].items() if ev[a] * w > 0]
        return f"{'/'.join(parts) or 'it'}: {self.modes[i].key}"

    def _primary(self, i: int, ev: dict | None = None) -> tuple[str, float]:
        """The aspect mode i serves most for these words (or at all), with the sign of its hint."""
        h = self.hints[i]
        if not h:
            return "directness", 1.0
        if ev:
            supported = {a: w for a, w in h.items() if ev.get(a, 0.0) * w > 0}
            if supported:
                a = max(supported, key=lambda a: abs(ev[a] * supported[a]))
                return a, float(np.sign(h[a]))
        a = max(h, key=lambda a: abs(h[a]))
        return a, float(np.sign(h[a]))

    def _tie_rule(self, tied: list[int], ev: dict, r: Reading) -> int:
        route = [i for i in tied if self._primary(i, ev)[0] in ROUTE_ASPECTS]
        pool = route or tied
        return min(pool, key=lambda i: (r.first_said(self._primary(i, ev)[0]), i))

    def intended_mode(self, instruction: str) -> tuple[int, float]:
        """The mode the words ask for (no geometry), or SelectorError("no_match")."""
        intent = self.understand(instruction)
        if intent.index is None:
            raise SelectorError("no_match", f'"{instruction[:80]}" fits no mode: {intent.why}')
        return intent.index, intent.score

    # --- the geometry --------------------------------------------------------------------------------

    def select(self, image_jpeg: bytes | None, instruction: str, candidates: Candidates, prompt: str) -> Choice:
        t0 = time.monotonic()
        intent = self.understand(instruction, candidates.objects)
        if intent.index is None:
            raise SelectorError("no_match", f'"{instruction[:80]}" fits no mode: {intent.why}')
        available = candidates.available
        if not available:
            raise SelectorError("infeasible", "no candidate is feasible now")
        idx, why = self._choose(intent, candidates, available)
        return Choice(
            index=idx,
            reason=f"{why} (offline selector: text and geometry, no image read)",
            latency_s=time.monotonic() - t0,
            extra={
                "intended": self.modes[intent.index].key,
                "read_as": intent.why,
                "tie": [self.modes[i].key for i in intent.tie],
            },
        )

    def _choose(self, intent: Intent, c: Candidates, available: list[int]) -> tuple[int, str]:
        want, m = intent.index, self.modes
        ev = intent.reading.evidence()
        feats = geometry.aspect_features(c)
        if len(intent.tie) > 1 and len({self._primary(i, ev)[0] for i in intent.tie}) == 1:
            a, _ = self._primary(intent.tie[0], ev)  # equal words: the candidate that does it more
            pool = [i for i in intent.tie if i in available] or [want]
            want = max(pool, key=lambda i: feats[a][i] * self._primary(i, ev)[1])
        for rel in intent.reading.relations:
            objs = geometry.match_objects(rel.obj, c.objects)
            if not objs:
                continue
            f = geometry.relation_feature(rel.kind, rel.sign, objs, c)
            what = {"over": "over", "side_of": "left of" if rel.sign > 0 else "right of", "away_from": "away from"}
            phrase = f"{what[rel.kind]} the {rel.obj}"
            kept = [k for k in available if f[k] > 0]
            if want in kept:
                return want, f"{intent.why}; the {m[want].colour_name} {m[want].key} path goes {phrase}"
            if kept and want in available and f[want] <= 0:  # its path does not; another's does
                k = max(kept, key=lambda k: f[k])
                return k, (
                    f"{intent.why}; the {m[want].key} path does not go {phrase}, the {m[k].colour_name} {m[k].key} "
                    f"path does"
                )
            if want in available and np.isnan(f[want]):
                why = f"{intent.why}; its path does not reach the {rel.obj} within the horizon, going by the words"
                return want, why
            break  # no candidate keeps it within the horizon: the words decide below
        a, sign = self._primary(want, ev)
        f = feats[a] * sign
        best = max(available, key=lambda k: f[k])
        if want in available and (want in intent.reading.named or not geometry.falls_short(a, f[want], f[best])):
            return want, f"{intent.why}; the {m[want].colour_name} {m[want].key} path does it"
        status = "is not feasible now" if want not in available else f"falls short on {a} now"
        return best, (
            f"{intent.why}; {m[want].key} {status}, the {m[best].colour_name} {m[best].key} path is the feasible "
            f"one that does it most"
        )
