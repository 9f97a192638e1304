"""How the offline selector reads an instruction: the generic machinery, no mode in it.

An instruction becomes a ``Reading``: evidence per *aspect* (side + left / - right, height + high,
speed + fast, clearance + far from obstacles, directness + straight, wall + close along a wall), the
modes it names outright (name, colour or index), the objects it places the route against ("over the
table", "past the sofa on its right") and whether it is a command that is not about the route at all
(land, hover, turn ninety degrees). Which mode serves which aspect is the modes' own data
(``Mode.selector_hints``); this module only knows English.

Steps: lower case and contractions expanded; typos corrected against the words below (a word is left
alone when the embedding model's vocabulary holds it as a common word); the text split into clauses;
in each clause the cues are matched longest first, and a cue after a negator in the same clause
(not, no, never, avoid, stay off, instead of, ...) counts with its meaning negated: "don't go left" is
evidence for the right, "don't go near the walls" for clearance; a negated "avoid" or "away from" cancels,
"no X no Y" negates each, and a negation ends at "just", "instead" or "and" + a new verb. A clause that
only says where things are ("there's a sofa on the left", "kids are playing on the left") counts the place
half: against it when it names an obstruction, for it when it speaks of space, and a later "that wall"
(or "stay close to them") means it. A question about the drone ("how fast can you go?") or a clause about
its camera or battery asks for no route. What a speaker takes back ("go fast... actually no, just land",
"scratch that") counts for nothing: the final wish decides. An emoji ends a clause; "0.5 m" is one number.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

from .lexicon import (
    AFTER_NAME,
    APPROVAL,
    ASPECTS,
    CANDIDATE_NOUN,
    CLAUSE,
    CLOSE_NEXT,
    CLOSE_TO_IT,
    COLOUR_SYNONYMS,
    CONTRACTIONS,
    CORRECTION,
    CUE_WORDS,
    DESCRIPTIVE,
    DRIFT,
    FILLER,
    FOREIGN,
    HOMOPHONES,
    IMPERATIVE,
    INDEX,
    LEFT_WORDS,
    LEXICON,
    LOCATIVE,
    NEGATION_SPAN,
    NEGATION_STOP,
    NEGATOR,
    NOT_A_SIDE,
    NOT_ROUTE,
    NUMBER_WORDS,
    OBSTRUCTION,
    OFF_TOPIC,
    OTHER_SCRIPTS,
    OTHER_SIDE,
    PAST,
    PEOPLE,
    POSTPOSED_NEGATION,
    PRAISE,
    PURE_NEGATOR,
    QUESTION,
    REFER_BACK,
    RESTART,
    REWRITES,
    SCRIPT_WORDS,
    SHORTHAND,
    SIDE,
    SIDE_BY_EAR,
    SLANG,
    SPACE_WORDS,
    SWITCHED_OFF,
)


@dataclass
class Cue:
    aspect: str
    weight: float  # signed: + = the aspect's positive pole
    position: int  # character offset in the normalised text (earlier = said first)
    text: str


@dataclass
class Relation:
    """The route placed against a named thing: kind over | side_of (sign + = the drone LEFT of it) |
    away_from."""

    kind: str
    obj: str
    sign: float
    position: int


@dataclass
class Reading:
    text: str  # normalised, typos corrected
    clean: str  # without politeness and filler: what the embedding reads
    cues: list[Cue] = field(default_factory=list)
    named: dict[int, float] = field(default_factory=dict)  # mode index -> +1 per naming, -1 per negated naming
    named_at: dict[int, int] = field(default_factory=dict)
    relations: list[Relation] = field(default_factory=list)
    not_route: bool = False
    corrections: list[tuple[str, str]] = field(default_factory=list)

    def evidence(self) -> dict[str, float]:
        out = dict.fromkeys(ASPECTS, 0.0)
        for c in self.cues:
            out[c.aspect] += c.weight
        return out

    def first_said(self, aspect: str) -> int:
        return min((c.position for c in self.cues if c.aspect == aspect and c.weight > 0), default=10**9)


def normalise(text: str) -> str:
    t = text.lower().replace("\u2019", "'").replace("\u2018", "'").replace("\u0131", "i")  # Turkish dotless i
    for word, english in OTHER_SCRIPTS.items():
        t = t.replace(word, english)
    for word, english in SCRIPT_WORDS.items():
        t = re.sub(r"(?<!\w)" + word + r"(?!\w)", f" {english} ", t)
    # an emoji or another pictograph ends what was said before it ("why always left 🙄 right side today")
    t = "".join(" . " if unicodedata.category(ch) == "So" else ch for ch in t)
    t = "".join(ch for ch in unicodedata.normalize("NFKD", t) if not unicodedata.combining(ch))  # más -> mas
    for pattern, repl in CONTRACTIONS + REWRITES:
        t = re.sub(pattern, repl, t)
    t = re.sub(r"(?<=[a-z])-(?=[a-z])", " ", t)  # left-hand, high-fly
    t = re.sub(r"\b(left|right)(side|hand|wall)\b", r"\1 \2", t)  # rightside, lefthand
    t = re.sub(r"[^a-z0-9#,;.!?:' ]+", " ", t)
    t = re.sub(r"\bno cap\b", " ", t)  # slang for "honestly", no negation
    t = re.sub(r"[a-z]+", lambda m: SHORTHAND.get(m.group(0), FOREIGN.get(m.group(0), m.group(0))), t)
    for pattern, side in SIDE_BY_EAR:
        t = pattern.sub(side, t)
    return " ".join(t.split())


@lru_cache(maxsize=1)
def _vocabulary() -> dict[str, int]:
    """The encoder's WordPiece vocabulary's whole words, with their rank (ordered by frequency)."""
    from tokenizers import Tokenizer

    from ..embedding import model_dir

    vocab = Tokenizer.from_file(str(model_dir() / "tokenizer.json")).get_vocab()
    return {w: i for w, i in vocab.items() if w.isalpha()}


@lru_cache(maxsize=1)
def _common_words() -> frozenset[str]:
    """Whole words among the first 12000 entries of the vocabulary: a word there is English, not a typo,
    and is never corrected."""
    return frozenset(w for w, i in _vocabulary().items() if i < 12000)


def _is_inflection(w: str) -> bool:
    """An inflection of a word in the vocabulary ("racking": rack, "shelving": shelve)."""
    vocab = _vocabulary()
    for suffix in ("ing", "ed", "es", "s"):
        stem = w[: -len(suffix)]
        if w.endswith(suffix) and len(stem) >= 3:
            doubled = stem[:-1] if len(stem) > 3 and stem[-1] == stem[-2] else stem
            if {stem, stem + "e", doubled} & vocab.keys():
                return True
    return False


def damerau(a: str, b: str) -> int:
    """Optimal string alignment distance (insert, delete, substitute, swap two neighbours)."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[len(a)][len(b)]


def correct_typos(text: str, extra_words: frozenset[str] = frozenset()) -> tuple[str, list[tuple[str, str]]]:
    """Each word that is neither a cue word nor common English, replaced by the one cue (or scene) word
    within 1 edit (2 for words of 7 letters or more), when exactly one is that close."""
    vocab = CUE_WORDS | extra_words
    common = _common_words()
    out, fixes = [], []
    words = text.split(" ")
    for k in range(len(words) - 1):  # a word dictation split in two: "shore test" path is "shortest"
        a, b = words[k], words[k + 1]
        joined = a + b.rstrip(",;.!?:")
        if (
            a.isalpha()
            and len(a) >= 3
            and len(b) >= 3
            and a not in vocab
            and b.rstrip(",;.!?:") not in vocab
            and len(joined) >= 7
        ):
            near = [
                v for v in vocab if v[0] == joined[0] and abs(len(v) - len(joined)) <= 1 and damerau(joined, v) <= 1
            ]
            if len(near) == 1:
                fixes.append((f"{a} {b}", near[0]))
                words[k], words[k + 1] = "", b.replace(b.rstrip(",;.!?:"), near[0])
    for w in (w for w in words if w):
        core = w.strip(",;.!?:")
        if core in HOMOPHONES:
            fixes.append((core, HOMOPHONES[core]))
            out.append(w.replace(core, HOMOPHONES[core]))
            continue
        if len(core) < 3 or not core.isalpha() or core in vocab or core in common or core in SLANG:
            out.append(w)
            continue
        limit = 2 if len(core) >= 7 else 1
        real = core in _vocabulary()  # a rarer real word ("por") may be a typo, but never of a side
        if not real and _is_inflection(core):
            out.append(w)  # an inflection of a real word ("racking"): not a typo
            continue
        scored = sorted(
            (damerau(core, v), v)
            for v in vocab
            if abs(len(v) - len(core)) <= limit and not (real and SIDE.fullmatch(v))
        )
        best = [v for dist, v in scored if dist <= limit and dist == scored[0][0]] if scored else []
        if len(best) > 1 and all(v.startswith(min(best, key=len)) for v in best):
            best = [min(best, key=len)]  # "carefull": careful or carefully, one word either way
        if len(best) == 1:
            fixes.append((core, best[0]))
            w = w.replace(core, best[0])
        out.append(w)
    return " ".join(out), fixes


def _flip(effects: tuple) -> tuple:
    return tuple((a, -w) for a, w in effects)


PLACE_WORDS = re.compile(r"\b(?:left|right|port|starboard|middle|centre|center|central|floor|ground|ceiling)\b")
HEADING = re.compile(r"\bdegrees?\b|\bturn around\b|\bspin\b|\brotate\b|\byaw\b")


def _clauses(t: str) -> list[tuple[int, str]]:
    out, start = [], 0
    for m in CLAUSE.finditer(t):
        out.append((start, t[start : m.start()]))
        start = m.end()
    out.append((start, t[start:]))
    return [(s, c) for s, c in out if c.strip()]


def _negation_spans(clause: str) -> list[tuple[int, int, int]]:
    """(negator start, negator end, end of its reach) in the clause's characters. A negator reaches
    ``NEGATION_SPAN`` words, up to the next plain negator ("no walls, no detours": each its own) or a word
    that ends it ("just", "instead"); an "avoid" or "away from" inside its reach is itself negated."""
    found = list(NEGATOR.finditer(clause))
    stops = [m.start() for m in NEGATION_STOP.finditer(clause)]
    spans = []
    for k, m in enumerate(found):
        rest = clause[m.end() :].split(" ")
        reach = m.end() + len(" ".join(rest[: NEGATION_SPAN + 1]))
        # "no walls no detours": the next "no" starts its own list item; "do not want you to not be near":
        # a "not" after a "not" is nested in it and cancels it
        nested = m.group(0) in ("not", "never")
        nxt = [
            n.start()
            for n in found[k + 1 :]
            if n.group(0) in PURE_NEGATOR
            and not (nested and n.group(0) == "not" and not LIST_ITEM.search(clause[: n.start()]))
        ]
        # "not the left the right wall": a negated noun phrase ends where the next one starts
        if m.group(0) in ("not", "no") and re.match(r" (?:the|a|an) ", clause[m.end() :]):
            nxt += [d.start() for d in NEXT_PHRASE.finditer(clause, m.end() + 3)]
        nxt += [v.start() for v in RESTART.finditer(clause, m.end()) if len(clause[m.end() : v.start()].split()) >= 2]
        reach = min([reach, *(x for x in nxt + stops if x > m.end())])
        spans.append((m.start(), m.end(), reach))
    post = POSTPOSED_NEGATION.search(clause)
    if post:  # "clearance is not": negates what the clause said before it
        spans.append((-1, 0, post.start()))
    elif SWITCHED_OFF.match(clause):  # "caution off"
        spans.append((-1, 0, clause.rindex(" off")))
    return spans


LIST_ITEM = re.compile(r"\b(?:and|or)(?: do| did| will| should)?\s*$")  # "not X and do not Y": two items
NEXT_PHRASE = re.compile(
    r"(?<!\bof )(?<!\bto )(?<!\bon )(?<!\bin )(?<!\bat )(?<!\bor )(?<!\band )(?<!\bby )\b(?:the|a|an) "
)


def _negated(spans, start: int, end: int) -> bool:
    """Within the reach of an odd number of negators (other than one inside the match itself): a negated
    negator cancels, "don't drift away from the right wall" asks for the right wall."""
    return sum(ne <= start < reach and not (ns >= start and ne <= end) for ns, ne, reach in spans) % 2 == 1


def read(text: str, modes, object_words: frozenset[str] = frozenset()) -> Reading:
    """The Reading of ``text`` given the mode catalog (names and colours) and the scene's object words."""
    name_words = frozenset(w for m in modes for w in m.name.lower().split())
    t, fixes = correct_typos(normalise(text), object_words | name_words)
    clean = " ".join(FILLER.sub(" ", t).replace(",", " ").split()) or t
    # "go fast... actually no, just land": what was taken back counts for nothing
    taken_back = max((m.end() for m in CORRECTION.finditer(t)), default=0)
    r = Reading(
        text=t, clean=clean, corrections=fixes, not_route=bool(NOT_ROUTE.search(t, taken_back) or PRAISE.match(t))
    )
    described = past_side = 0.0
    for offset, clause in _clauses(t):
        if offset + len(clause) <= taken_back:
            continue
        if QUESTION.search(clause) or OFF_TOPIC.search(clause):
            r.not_route = True  # a question, or the camera or battery: nothing in it asks for a route
            continue
        if PAST.search(clause):  # "last time you hugged the right": what it did, no wish; "the other side" later
            past_side = sum(1.0 if m.group(1) in LEFT_WORDS else -1.0 for m in SIDE.finditer(clause)) or past_side
            continue
        c = _Clause(r, clause, offset)
        other = None if SIDE.search(clause) else OTHER_SIDE.search(clause)
        before = (past_side or sum(q.weight for q in r.cues if q.aspect == "side")) if other else 0.0
        if other and before:  # "the other side is messy" describes it: counted like a described place (half, against)
            w = (-1.0 if before > 0 else 1.0) * (1.0 if c.place_sign is None else c.place_sign)
            c.add("side", w, other.start(), other.group(0), as_said=True)
        _read_names(r, modes, c)
        _read_relations(r, c)
        for m in DRIFT.finditer(clause):  # "stop drifting off the right wall": the right wall is wanted
            if c.claim(m.start(), m.end()):
                c.add("side", 1.0 if m.group(1) in LEFT_WORDS else -1.0, m.start(), m.group(0), as_said=True)
                c.add("wall", 1.0, m.start(), m.group(0), as_said=True)
        side_taken = list(c.taken)  # a side word inside a wall phrase ("hug the right wall") still counts
        matches = []
        for pattern, effects, neg_effects in LEXICON:
            for m in re.finditer(pattern, clause):
                matches.append((m.end() - m.start(), m.start(), m.end(), effects, neg_effects))
        for _, s, e, effects, neg_effects in sorted(matches, key=lambda x: (-x[0], x[1])):
            if not c.claim(s, e):
                continue
            neg = c.negated(s, e)
            for aspect, w in (neg_effects or _flip(effects)) if neg else effects:
                c.add(aspect, w, s, clause[s:e])
        for m in SIDE.finditer(clause):
            if side_taken[m.start()] or any(n.start() <= m.start() < n.end() for n in NOT_A_SIDE.finditer(clause)):
                continue
            sign = 1.0 if m.group(1) in LEFT_WORDS else -1.0
            c.add("side", -sign if c.negated(m.start(), m.end()) else sign, m.start(), m.group(1))
            if c.place_sign is not None:
                described = sign  # the side a clause described, for "that wall" in a later one
        ref = REFER_BACK.search(clause) if c.place_sign is None and described else None
        if ref and not SIDE.search(clause):
            c.add("side", described, ref.start(), "that wall")
    if taken_back:
        r.cues = [q for q in r.cues if q.position >= taken_back]
        r.relations = [q for q in r.relations if q.position >= taken_back]
        for i in [i for i, at in r.named_at.items() if at < taken_back]:
            del r.named[i], r.named_at[i]
    return r


class _Clause:
    """One clause being read: its negators' reach, the characters already matched, and how its cues count."""

    def __init__(self, r: Reading, clause: str, offset: int):
        self.r, self.text, self.offset = r, clause, offset
        self.spans = _negation_spans(clause)
        self.taken = [False] * (len(clause) + 1)
        # a clause that says where things are: its place words count half, and against the place unless
        # it speaks of space ("there's a sofa on the left" is no wish to go left)
        self.place_sign = None
        if LOCATIVE.search(clause):
            self.place_sign = 0.5 if SPACE_WORDS.search(clause) else -0.5
        elif DESCRIPTIVE.search(clause) and not IMPERATIVE.search(clause):  # "kids are playing on the left"
            approve = SPACE_WORDS.search(clause) or APPROVAL.search(clause)
            self.place_sign = 0.5 if approve else -0.5 if OBSTRUCTION.search(clause) else 0.0
        elif PEOPLE.search(clause) and not IMPERATIVE.search(clause):  # "crowd by the machines on the right"
            self.place_sign = -0.5
        self.heading = bool(HEADING.search(clause))  # "turn left ninety degrees": a heading, not a side

    @cached_property
    def with_next(self) -> str:
        """The clause and the one after it: "keep the cases on your left, close to them"."""
        r, end = self.r, self.offset + len(self.text)
        sep = CLAUSE.match(r.text, end)
        nxt = CLAUSE.search(r.text, sep.end()) if sep else None
        return r.text[self.offset : nxt.start() if nxt else len(r.text)]

    def add(self, aspect: str, weight: float, start: int, matched: str, as_said: bool = False) -> None:
        if self.place_sign is not None and not as_said and PLACE_WORDS.search(matched):
            weight *= self.place_sign
        if self.heading and aspect == "side":
            return
        self.r.cues.append(Cue(aspect, weight, self.offset + start, matched))

    def claim(self, start: int, end: int) -> bool:
        if any(self.taken[start:end]):
            return False
        self.taken[start:end] = [True] * (end - start)
        return True

    def negated(self, start: int, end: int) -> bool:
        return _negated(self.spans, start, end)


def _read_names(r: Reading, modes, c: _Clause) -> None:
    """Modes named outright: by name ("high fly mode"), colour ("the cyan line") or index ("option 3")."""
    clause, offset = c.text, c.offset
    found = []
    own_colours = {m.colour_name for m in modes}
    for index, m in enumerate(modes):
        words = m.name.lower().replace("centre", "center").split()
        pattern = r"\b" + r" ?".join(words).replace("center", "cent(?:er|re)") + r"\b"
        if len(words) == 1:  # a one-word name is an ordinary word too ("shortest flight time"): it names the
            # mode only before a noun for an option, or alone
            pattern = (
                r"(?:^ *(?:the |use |take |go |fly |be )?)"
                + pattern
                + r"(?= "
                + CANDIDATE_NOUN
                + r"\b|"
                + AFTER_NAME
                + ")|"
            )
            pattern += r"\b" + words[0] + r"(?= " + CANDIDATE_NOUN + r"\b)"
        found += [(x.start(), x.end(), index) for x in re.finditer(pattern, clause)]
        # a synonym that is another mode's own colour word names that mode only (a plug-in's "orange")
        synonyms = {m.colour_name, *(w for w in COLOUR_SYNONYMS.get(m.colour_name, ()) if w not in own_colours)}
        for syn in sorted(synonyms, key=len, reverse=True):
            # the colour names a line before a noun for one, or alone at the end after a choosing word
            colour = (
                r"\b" + syn + r"\b(?= " + CANDIDATE_NOUN + r"\b)|(?:^ *|\b(?:the|take|use|pick|choose|fly|go|follow) )"
            )
            colour += syn + r"(?=" + AFTER_NAME + ")"
            found += [(x.start(), x.end(), index) for x in re.finditer(colour, clause)]
    for x in INDEX.finditer(clause):
        i = NUMBER_WORDS.get(x.group(1), None)
        i = int(x.group(1)) if i is None else i
        if i < len(modes):
            found.append((x.start(), x.end(), i))
    if re.fullmatch(r" *[0-9] *", clause):
        found.append((0, len(clause), int(clause.strip())))
    for s, e, i in sorted(found, key=lambda f: (f[0], -(f[1] - f[0]))):
        if not c.claim(s, e):
            continue
        sign = -1.0 if c.negated(s, e) else 2.0 if WISH.search(clause) else 1.0  # "I'd rather the cyan one"
        r.named[i] = r.named.get(i, 0.0) + sign
        r.named_at.setdefault(i, offset + s)


WISH = re.compile(r"\b(?:rather|prefer|want|would like|take|choose|pick|go with|use|let us)\b")


def _read_relations(r: Reading, c: _Clause) -> None:
    """Routes placed against things; each adds its aspect (over: height, a side: side, away: clearance)."""
    from .lexicon import NOT_A_THING, RELATIONS

    clause, offset, add = c.text, c.offset, c.add
    for kind, pattern in RELATIONS:
        for m in re.finditer(pattern, clause):
            thing = m.group(1).strip()
            words = thing.split(" ")
            if len(words) == 2 and words[-1] in NOT_A_THING and words[0] not in NOT_A_THING:
                thing, words = words[0], words[:1]  # "over the bookcases to the room": the bookcases
            if words[0] in NOT_A_THING or words[-1] in NOT_A_THING or {words[0], words[-1]} & CUE_WORDS:
                continue
            if not c.claim(m.start(), m.end()):
                continue
            neg = c.negated(m.start(), m.end())
            sgn = -1.0 if neg else 1.0
            text = clause[m.start() : m.end()]
            if kind == "over":
                add("height", sgn, m.start(), "over")
                r.relations.append(Relation("over", thing, sgn, offset + m.start()))
            elif kind in ("left_of", "right_of"):
                side = 1.0 if kind == "left_of" else -1.0
                add("side", sgn * side, m.start(), kind)
                r.relations.append(Relation("side_of", thing, sgn * side, offset + m.start()))
            elif kind == "pass_on":  # pass X on its right: the drone on X's right
                side = 1.0 if m.group(2) == "left" else -1.0
                add("side", sgn * side, m.start(), kind)
                r.relations.append(Relation("side_of", thing, sgn * side, offset + m.start()))
            elif kind == "keep_on":  # keep X on your left: the drone passes right of X; "close" on your
                named = 1.0 if m.group(3) == "left" else -1.0  # left: it hugs that side, X beside it
                close = bool(
                    m.group(2).strip()
                    or CLOSE_TO_IT.search(c.with_next, m.end())
                    or CLOSE_NEXT.match(c.with_next, m.end())
                )
                add("side", sgn * (named if close else -named), m.start(), text)
                if close:
                    add("wall", 0.5 * sgn, m.start(), text)
                r.relations.append(Relation("side_of", thing, -named * sgn, offset + m.start()))
            elif kind == "away_from":
                add("clearance", sgn, m.start(), text)
                r.relations.append(Relation("away_from", thing, sgn, offset + m.start()))
