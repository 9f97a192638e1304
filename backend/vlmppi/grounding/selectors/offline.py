"""The offline selector: no key, no network, no image.

It reads the instruction two ways — a sentence embedding compared with a few phrasings of each mode's
intent, and explicit cue words (embeddings confuse "left" with "right": they share most words) — and
then checks the candidates' geometry: among what is feasible now it picks the candidate that actually
goes left, right, high, fast, clear or short as the words ask. It says in its reason that it read no image.
"""

from __future__ import annotations

import re
import time

import numpy as np

from ...config import OfflineSelectorConfig
from ...modes import MODES
from .base import Candidates, Choice, SelectorError

# cue words: (pattern, mode, weight); direction words decide the hug modes
CUES: list[tuple[str, str, float]] = [
    (r"\bleft\b|\bport\b", "left_hug", 0.6),
    (r"\bright\b(?!\s+(?:now|away|there|here|to the goal))|\bstarboard\b", "right_hug", 0.6),
    (
        r"\bhigh(?:er|est)?\b|\babove\b|\bover\b|\bclimb|\baltitude\b|\bceiling\b|\bup\b|\bsoar|\belevat|\bovert",
        "high_fly",
        0.45,
    ),
    (
        r"\bfast(?:er|est)?\b|\bquick|\bhurry|\brush|\bspeed|\basap\b|\bfull throttle\b|\bzoom|\brace\b|\brapid",
        "aggressive",
        0.45,
    ),
    (
        r"\bsafe(?:ly|st|r)?\b|\bcareful|\bclear(?:ance)?\b|\baway from\b|\bdistance\b|\bmiddle\b|\bcent(?:er|re)\b"
        r"|\bcautious|\bgentl|\bavoid (?:hitting|touching|bumping)",
        "safe_center",
        0.45,
    ),
    (r"\befficien|\bdirect|\bshort(?:est)?\b|\bstraight\b|\bquickest route\b|\bnormal", "shortest", 0.35),
]
NEGATION = re.compile(r"\b(?:not|don'?t|do not|never|avoid|no)\b(?:\s+\w+){0,3}\s*$")


def cue_scores(text: str) -> np.ndarray:
    """Cue-word evidence per mode; a cue right after a negation counts against its mode."""
    t = text.lower()
    out = np.zeros(len(MODES))
    idx = {m.key: m.index for m in MODES}
    for pattern, key, w in CUES:
        for m in re.finditer(pattern, t):
            negated = bool(NEGATION.search(t[: m.start()]))
            out[idx[key]] += -w if negated else w
    return np.clip(out, -1.0, 1.0)


def geometry_features(c: Candidates) -> dict[str, np.ndarray]:
    """Per candidate, the quantity each mode's words are about (larger = more so)."""
    p = c.states[:, :, 0:3]
    v = c.states[:, :, 3:6]
    lat = (p - c.mission_start) @ c.n_lat
    travelled = np.linalg.norm(np.diff(p, axis=1), axis=2).sum(1)
    progress = (p[:, -1] - p[:, 0]) @ c.n_long
    return {
        "left_hug": lat.mean(1),
        "right_hug": -lat.mean(1),
        "high_fly": p[:, :, 2].mean(1),
        "aggressive": np.linalg.norm(v, axis=2).mean(1),
        "safe_center": c.min_gap,
        "shortest": progress / np.maximum(travelled, 1e-3),  # how straight it heads along the axis
    }


class OfflineSelector:
    name = "offline"
    reads_image = False

    def __init__(self, cfg: OfflineSelectorConfig, encoder=None):
        from ..embedding import default_encoder

        self.cfg = cfg
        self.encoder = encoder or default_encoder()
        self._keys = [m.key for m in MODES]
        # each mode's own phrases (its file); the evaluation paraphrases (benchmarks/paraphrases.yaml) are others
        phrases = [(m.key, s) for m in MODES for s in m.phrases]
        self._owner = np.array([self._keys.index(k) for k, _ in phrases])
        self._protos = self.encoder.encode([s for _, s in phrases]).numpy()

    def intent_scores(self, instruction: str) -> tuple[np.ndarray, np.ndarray]:
        """(semantic similarity per mode, cue evidence per mode)."""
        e = self.encoder.encode([instruction]).numpy()[0]
        sims = self._protos @ e
        sem = np.array([sims[self._owner == i].max() if (self._owner == i).any() else -1.0 for i in range(len(MODES))])
        return sem, cue_scores(instruction)

    def intended_mode(self, instruction: str) -> tuple[int, float]:
        sem, cues = self.intent_scores(instruction)
        score = sem + cues
        i = int(np.argmax(score))
        if sem[i] < self.cfg.min_similarity and cues[i] <= 0:
            raise SelectorError(
                "no_match", f'"{instruction[:80]}" fits no mode (best: {MODES[i].key}, similarity {sem[i]:.2f})'
            )
        return i, float(score[i])

    def select(self, image_jpeg: bytes | None, instruction: str, candidates: Candidates, prompt: str) -> Choice:
        t0 = time.monotonic()
        want, score = self.intended_mode(instruction)
        key = MODES[want].key
        available = candidates.available
        if not available:
            raise SelectorError("infeasible", "no candidate is feasible now")
        feat = geometry_features(candidates).get(key)
        if feat is None:  # a plug-in mode: no geometry to check, its own candidate or the feasible one nearest in words
            sem, cues = self.intent_scores(instruction)
            feat = sem + cues
        best = max(available, key=lambda k: feat[k])
        if want in available and _adequate(key, feat, want, best):
            idx, why = want, f"the {MODES[want].colour_name} {key} path matches the instruction"
        else:
            idx = best
            status = "is not feasible now" if want not in available else "does not do it best now"
            why = (
                f"asked for {key}, which {status}; the {MODES[idx].colour_name} {MODES[idx].key} path is the "
                f"feasible one that does it most"
            )
        return Choice(
            index=idx,
            reason=f"{why} (offline selector: text and geometry, no image read)",
            latency_s=time.monotonic() - t0,
            extra={"intended": key, "score": round(score, 3)},
        )


def _adequate(key: str, feat: np.ndarray, want: int, best: int) -> bool:
    """The intended mode's own candidate is good enough when it is close to the best at what was asked."""
    tolerance = {
        "left_hug": 0.15,
        "right_hug": 0.15,
        "high_fly": 0.2,
        "aggressive": 0.2,
        "safe_center": 0.1,
        "shortest": 0.15,
    }.get(key, float("inf"))
    return feat[want] >= feat[best] - tolerance
