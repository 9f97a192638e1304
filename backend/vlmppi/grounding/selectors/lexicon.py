"""The offline selector's English: cue patterns per aspect, negators, clause breaks, filler, colour
synonyms, and the words typos are corrected to. Generic: no mode is named here (modes declare which
aspects they serve in ``Mode.selector_hints``). Every entry was written from general usage and tuned on
the learn part of the instruction set (benchmarks/instructions/learn.yaml), never on the held-out part.
"""

from __future__ import annotations

import re


def _words(text: str) -> list[str]:
    return text.split()


ASPECTS = ("side", "height", "speed", "clearance", "directness", "wall")
ROUTE_ASPECTS = frozenset({"side", "height", "wall"})  # where the drone goes, not how (the tie rule)

# (pattern over a clause's words, effects, effects when negated or None = the effects with signs flipped)
# Effects: ((aspect, signed weight), ...). Patterns are matched longest first and do not overlap.
_O = r"(?:the |a |an |all |any |most |some |much |those |these |this |that )?"
_THINGS = r"(?:obstacles?|things?|anything|everything|stuff|objects?|furniture|it|them)"
LEXICON: list[tuple[str, tuple, tuple | None]] = [
    # directness
    (
        r"(?:short(?:est)?|quickest|fastest|most direct|direct|straight(?:est)?) (?:route|path|way|line)",
        (("directness", 1.0),),
        None,
    ),
    (
        r"(?:least|minimum|minimal|min|shortest|smallest) (?:distance|path length|length|travel)",
        (("directness", 1.2),),
        None,
    ),
    (r"minimi[sz]e (?:the )?(?:path|distance|length|route)(?: length)?", (("directness", 1.2),), None),
    (
        r"\bdirect(?:ly)?\b|\bstraight(?:forward)?\b|\bshortest\b|\bbeeline\b|\befficient(?:ly)?\b",
        (("directness", 1.0),),
        None,
    ),
    (
        r"\b(?:fly|go|head|get|move|proceed|travel|come) (?:over )?(?:to|toward|towards|for) (?:the )?"
        r"(?:goal|target|destination|end point|end|finish)\b",
        (("directness", 0.5),),
        None,
    ),
    (r"\bnormal(?:ly)?\b|\bsimple\b|\bsimply\b|nothing fancy|\bobvious\b|\bplain\b", (("directness", 0.6),), None),
    (
        r"\bdetours?\b|\bscenic\b|long way|\broundabout\b|\bwander(?:ing)?\b|out of your way|side routes?",
        (("directness", -1.0),),
        None,
    ),
    # speed
    (
        r"(?:shortest|least|minimum|minimal|min) (?:flight |travel )?time"
        r"|minimi[sz]e (?:the )?(?:flight |travel )?time",
        (("speed", 1.2),),
        None,
    ),
    (
        r"time (?:is|'s) (?:really |very )?short|short on time|running late|in a hurry|time critical|clock is ticking",
        (("speed", 1.2),),
        None,
    ),
    (r"(?:have|got|plenty of|lots of) (?:much |the |enough )?time|take your time", (("speed", -1.0),), None),
    (r"(?:waste|lose|wasting|losing) (?:any |no )?time|time to (?:waste|lose)", (("speed", -1.0),), None),
    (
        r"\bfast(?:er|est)?\b|\bquick(?:ly|er|est)?\b|\bhurry\b|\brush(?:ed)?\b|\bspeed(?:y|ing)?\b|\bvelocity\b",
        (("speed", 1.0),),
        None,
    ),
    (
        r"\brapid(?:ly)?\b|\bswift(?:ly)?\b|\basap\b|\bexpedite\b|\brac(?:e|ing)\b|\bzoom\b|\bzip\b|\bdash\b",
        (("speed", 1.0),),
        None,
    ),
    (
        r"\bsprint\b|\bhaste\b|\bhasten\b|\bthrottle\b|\bpush (?:it|hard)\b|\bstep on it\b|\bfloor it\b|\bbe quick\b",
        (("speed", 1.0),),
        None,
    ),
    (r"\bslow(?:ly|er)?\b|\bleisurely\b|\bdawdl(?:e|ing)\b|\bcrawl\b|\bno rush\b", (("speed", -1.0),), None),
    # clearance
    (
        r"(?:keep|maintain|stay at|with) (?:your |a |some |the |maximum |max |a safe |safe )?distance"
        r"|safe distance|most distance",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"distance (?:from|to) (?!the goal|the target|the destination|the end)"
        + _O
        + r"\w+|(?:far|away|clear) from|keep clear|clear of|wide berth|\bberth\b",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"\bsafe(?:ly|r|st|ty)?\b|\bcareful(?:ly)?\b|\bcautious(?:ly)?\b|\bclearance\b|\bmargins?\b|\bseparation\b",
        (("clearance", 1.0),),
        None,
    ),
    (r"tight margins?|cut (?:it |corners )?close", (("clearance", -1.0),), None),
    (
        r"\bmiddle\b|\bcent(?:er|re)(?:d)?\b|\bcentral(?:ly)?\b|open space|open area|free space"
        r"|(?:most|plenty of|lots of) (?:room|space)",
        (("clearance", 1.0),),
        None,
    ),
    (r"\bgentl[ey]\b|\bnervous\b", (("clearance", 0.5), ("speed", -0.5)), None),
    (
        r"(?:close|near) (?:to )?" + _O + _THINGS + r"|close calls?|\brisks?\b|\bris(?:k|ky)\b",
        (("clearance", -1.0),),
        None,
    ),
    # a collision word shows concern for collisions, said with "not" or without ("anything you could hit")
    (
        r"\b(?:hit(?:ting)?|bump(?:ing)?|crash(?:ing)?|scrap(?:e|ing)|brush(?:ing)?|touch(?:ing)?|collid(?:e|ing))\b",
        (("clearance", 0.7),),
        (("clearance", 0.7),),
    ),
    (
        r"avoid(?:ing)? " + _O + r"(?:obstacles?|collisions?|furniture|objects?|hitting|bumping|crashing|contact)",
        (("clearance", 1.0),),
        None,
    ),
    # height
    (
        r"over "
        + _O
        + r"(?:top|obstacles?|everything|it|them|furniture|stuff|things|clutter)\b|\boverhead\b|\boverfly\b",
        (("height", 1.0),),
        None,
    ),
    (
        r"\bhigh(?:er|est)?\b|\bheight\b|\bclimb(?:ing)?\b|\bascend\b|\brise\b|\baltitude\b|\belevat(?:ion|ed|e)\b",
        (("height", 1.0),),
        None,
    ),
    (
        r"\bceiling\b|\babove\b|\bsoar\b|\blift\b|(?:go|fly|move|get|climb|stay|head) up\b|\bup high\b",
        (("height", 1.0),),
        None,
    ),
    (
        r"\blow(?:er)?\b|\bfloor\b|\bground\b|\bdescend\b|\bbeneath\b|\bunder(?:neath)?\b|(?:go|fly|stay|get) down\b",
        (("height", -1.0),),
        None,
    ),
    (r"(?:go|fly|weav(?:e|ing)|going|flying) (?:around|round|between)\b", (("height", -0.5),), None),
    # side and walls
    (
        r"\b(?:hug(?:ging)?|follow(?:ing)?|along|skim(?:ming)?) " + _O + r"(?:\w+ )?walls?\b|\bhug(?:ging)?\b",
        (("wall", 1.0),),
        None,
    ),
    (r"(?:close|near|next) (?:to )?" + _O + r"(?:\w+ )?walls?", (("wall", 1.0),), (("wall", -1.0), ("clearance", 1.0))),
]
SIDE = re.compile(r"\b(left|port|right|starboard)\b")
# a side word that is not a direction: "right now", "all right", "what is left"
NOT_A_SIDE = re.compile(
    r"\bright (?:now|away|here|there|then|into|at|down|in front)\b|\ball right\b|\bthat is right\b"
    r"|\b(?:have|has|had|is|are|anything|nothing|something|much|many|still|time|battery|what is) left\b"
)
NEGATOR = re.compile(
    r"\b(?:not|no|never|without|nothing|neither|nor|avoid(?:ing)?|stop|forget(?: about)?|except|instead of"
    r"|rather than|other than|stay off|keep off|get off|away from)\b"
)
NEGATION_SPAN = 6  # words after a negator it reaches, within its clause
CLAUSE = re.compile(r"[,;.!?:]+|\b(?:but|so|then|because|since|although|though|while|also)\b")
LOCATIVE = re.compile(
    r"\bthere (?:is|are)\b|\b(?:is|are|looks|look|seems|seem) (?:piled|stacked|placed|more|a lot)\b|\b(?:is|are) on\b"
)
SPACE_WORDS = re.compile(r"\b(?:space|open|free|clear|room|empty|wider)\b")
NOT_ROUTE = re.compile(
    r"\b(?:land(?:ing)?|hover(?:ing)?|hold (?:your |the )?position|hold still|stay (?:here|put|still)|stop"
    r"|wait|return|go back|come back|turn around|spin|rotate|yaw|take off|degrees)\b"
)
FILLER = re.compile(
    r"\b(?:please|plz|pls|kindly|thanks|thank you|could you|would you|can you|will you|would you mind"
    r"|if you do not mind|i think|i would rather|i would like|i need you|i want you to|i want|let us|okay|ok"
    r"|alright|um|uh|basically|honestly|just|like|really|copy|roger|over and out|how copy|why do not you"
    r"|drone|tower to drone)\b|,?\s*\b(?:over|out)\s*$"
)
COLOUR_SYNONYMS = {
    "blue": ("blue", "dark blue", "navy"),
    "green": ("green", "lime"),
    "yellow": ("yellow", "gold", "golden"),
    "magenta": ("magenta", "pink", "purple", "fuchsia", "violet"),
    "cyan": ("cyan", "light blue", "turquoise", "teal", "aqua"),
    "red": ("red", "orange", "scarlet"),
}
CANDIDATE_NOUN = r"(?:one|line|path|route|trajectory|candidate|option|curve|track|mode|choice)"
NUMBER_WORDS = {
    w: i for i, w in enumerate(("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"))
}
INDEX = re.compile(
    r"\b(?:mode|option|number|candidate|path|line|trajectory|choice|route|no|#)\s*#?\s*([0-9]|"
    + "|".join(NUMBER_WORDS)
    + r")\b"
)
CONTRACTIONS = [
    (r"\bwon't\b", "will not"), (r"\bcan't\b", "cannot"), (r"\bcannot\b", "can not"), (r"n't\b", " not"),
    (r"'re\b", " are"), (r"'ll\b", " will"), (r"'d\b", " would"), (r"'ve\b", " have"), (r"\blet's\b", "let us"),
    (r"\b(there|it|that|what|here|time)'s\b", r"\1 is"), (r"'m\b", " am"), (r"'s\b", ""),
]  # fmt: skip


CUE_WORDS = frozenset(
    _words(
        """
        left right port starboard hand side wall walls edge hug hugging follow along high higher highest height
        climb climbing ascend rise altitude elevation elevated ceiling above over overhead overfly soar lift up low
        lower floor ground descend beneath under underneath fast faster fastest quick quickly quicker hurry rush
        speed speedy velocity rapid rapidly swift swiftly asap expedite race racing zoom dash sprint haste hasten
        throttle slow slowly slower leisurely dawdle crawl safe safely safer safest safety careful carefully
        cautious cautiously clearance margin margins separation distance clear berth middle center centre centered
        centred central gentle gently nervous obstacle obstacles furniture close near risk risky hit hitting bump
        bumping crash crashing scrape brush touch collide avoid direct directly straight straightforward shortest
        short beeline efficient efficiently normal simple detour detours scenic roundabout wander path route mode
        line please yellow magenta cyan green blue red pink purple orange around between quickest quicker fastest
        straightest safest highest lowest nearest closest farthest furthest shorter hurried slowest efficiency
        """
    )
)


# the route placed against a thing: "over the table", "left of the desk", "pass the sofa on its right",
# "keep the boxes on your left", "away from the shelves". Group 1 is the thing (its last word is the head).
_THING = r"(?:the |a |an |those |these |that |this |their |its )?((?:[a-z]+ )?[a-z]+?)"
RELATIONS: list[tuple[str, str]] = [
    ("over", r"\b(?:over|above|across the top of|on top of) " + _THING + r"(?= |$)"),
    ("left_of", r"\b(?:to the )?left of " + _THING + r"(?= |$)"),
    ("right_of", r"\b(?:to the )?right of " + _THING + r"(?= |$)"),
    ("pass_on", r"\b(?:pass(?:ing)?|go(?:ing)? past|past|around|round|by|go(?:ing)? around) " + _THING
     + r" (?:on|to|by) (?:the |its |their |his |her )(left|right)(?: side| hand side)?\b"),
    ("keep_on", r"\b(?:keep|leave|have|with) " + _THING
     + r" ((?:close |near |right )?)on (?:your|the|my) (left|right)\b"),
    ("away_from", r"\b(?:away|far|clear|well away|distance) (?:from|of) " + _THING + r"(?= |$)"),
    ("away_from", r"\bgive " + _THING
     + r" (?:plenty of |lots of |a lot of |a wide |wide |some |enough )?(?:room|space|berth)\b"),
]  # fmt: skip
NOT_A_THING = frozenset(
    _words(
        """
        everything anything something it them top obstacle obstacles stuff things thing furniture clutter way room
        space side left right end goal target middle centre center floor ground ceiling most all some any much
        walls wall to on in at there here and or of with the a an
        """
    )
)
HOMOPHONES = {"rite": "right", "wright": "right", "lef": "left"}  # typed by ear: no edit distance finds them
