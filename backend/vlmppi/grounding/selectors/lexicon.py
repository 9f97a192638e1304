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
    # words that look like cues and are none: "a quick question"
    (r"\bquick (?:question|one|check|note|word|update|thing)\b", (), None),
    # directness
    (
        r"(?:short(?:est)?|quickest|fastest|most direct|direct|straight(?:est)?) (?:route|path|way|line)",
        (("directness", 1.0),),
        None,
    ),
    (
        r"(?:least|minimum|minimal|min|shortest|smallest|quickest) (?:distance|path length|length|travel)",
        (("directness", 1.2),),
        None,
    ),
    (r"minimi[sz]e (?:the )?(?:path|distance|length|route)(?: length)?", (("directness", 1.2),), None),
    (
        r"\bdirect(?:ly)?\b|\bstraight(?:forward)?\b|\bshortest\b|\bbee ?line\b|\befficient(?:ly)?\b"
        r"|as the crow flies|point to point|no frills|no nonsense",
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
        r"(?:shortest|least|minimum|minimal|min) (?:flight |travel )?time|time optimal|\bacceleration\b"
        r"|push (?:the |your )?(?:\w+ )?limits?"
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
    (  # slang and set phrases for speed
        r"\bpronto\b|\b(?:punch|gun|book) it\b|\bhaul (?:ass|it|tail)\b|\bsnappy\b|\bhustle\b|\bhightail\b"
        r"|\bchop chop\b|double time|on the double|full tilt|flat out|pedal to the metal|step on the gas"
        r"|\bfull send\b|get a move on|\bmove it\b|\burgent(?:ly)?\b|as soon as (?:you can|possible)|\bfull speed\b"
        r"|\bbolt\b|\bblast\b|\bscramble\b|\bwarp speed\b|\bturbo\b|\bmax(?:imum)? (?:speed|velocity)\b"
        r"|\bzoom(?:ies|ing)?\b|\bburn it\b|seconds? counts?|every second|time is (?:everything|of the essence)"
        r"|\bspeedrun\b|make tracks|like the clappers",
        (("speed", 1.0),),
        None,
    ),
    (r"\bslow(?:ly|er)?\b|\bleisurely\b|\bdawdl(?:e|ing)\b|\bcrawl\b|\bno rush\b", (("speed", -1.0),), None),
    # clearance
    (
        r"(?:keep|maintain|stay at|with) (?:your |a |some |the |maximum |max |a safe |safe )?distance"
        r"|safe distance|most distance|max(?:imum|imal|imi[sz]e)? (?:the )?(?:standoff )?distance|standoff",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"distance from (?!the goal|the target|the destination|the end)"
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
        r"\bmiddle\b|\bcent(?:er|re)(?:e?d)?\b|\bcentral(?:ly)?\b|open space|open area|free space"
        r"|(?:most|plenty of|lots of) (?:room|space)",
        (("clearance", 1.0),),
        None,
    ),
    (r"\bgentl[ey]\b|\bnervous\b", (("clearance", 0.5), ("speed", -0.5)), None),
    (
        r"\bgingerly\b|\bdelicately\b|\bprudent(?:ly)?\b|\bwar(?:y|ily)\b|\bconservative(?:ly)?\b"
        r"|\btake it easy\b|\beasy does it\b|\btiptoe\b|\bcushion\b|\bbuffer\b|steer clear|like glass"
        r"|softly softly|no heroics|kid gloves",
        (("clearance", 1.0),),
        None,
    ),
    (  # as close as it dares: along a wall, the margin spent
        r"as close as (?:is |it is )?(?:safe|possible|you can|you dare)|brush(?:ing)? (?:past|along|by)",
        (("wall", 1.0), ("clearance", -0.5)),
        None,
    ),
    (r"\bequidistant\b|\bmidway\b|halfway between|(?:in )?between the walls", (("clearance", 1.0),), None),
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
        r"\bceiling\b|\babove\b|\bsoar\b|\blift\b|(?:go|fly|move|get|climb|stay|head) up\b|\bup high\b"
        r"|\bup top\b|\bup there\b|top (?:layer |part |level |section |half )?of the room"
        r"|(?:at|near|by|along|toward|towards|to) the top\b|\bupper\b"
        r"|\bskyward|\broof\b|\baloft\b",
        (("height", 1.0),),
        None,
    ),
    (
        r"\blow(?:er)?\b|\bfloor\b|\bground\b|\bdescend\b|\bbeneath\b|\bunder(?:neath)?\b"
        r"|(?:go|fly|stay|get) down\b(?! the| that| this| along| to| past| through)",
        (("height", -1.0),),
        None,
    ),
    (r"(?:go|fly|weav(?:e|ing)|going|flying) (?:around|round|between)\b", (("height", -0.5),), None),
    # side and walls
    (
        r"\b(?:hug(?:ging)?|follow(?:ing)?|along|skim(?:ming)?|shadow(?:ing)?|rid(?:e|ing)|trac(?:e|ing)"
        r"|skirt(?:ing)?|(?:stick|sticking|cling|clinging|glued|keep|stay|hold|pressed|pushed|tight|flush|hard)"
        r" (?:close |up )?(?:to|against|by|on|along))"
        r" " + _O + r"(?:\w+ )?walls?\b|\bhug(?:ging)?\b|\bwalls? (?:follow(?:ing|er)?|hug(?:ging)?|crawl(?:ing)?)\b",
        (("wall", 1.0),),
        None,
    ),
    (r"(?:close|near|next) (?:to )?" + _O + r"(?:\w+ )?walls?", (("wall", 1.0),), (("wall", -1.0), ("clearance", 1.0))),
]
_SIDES = r"(left|port|portside|right|starboard)"  # group 1: the side word
SIDE = re.compile(r"\b" + _SIDES + r"\b")
LEFT_WORDS = frozenset({"left", "port", "portside"})
# a side word that is not a direction: "right now", "all right", "what is left"
NOT_A_SIDE = re.compile(
    r"\bright (?:now|away|here|there|then|into|at|down|in front|up|against|next|beside|behind|through|past)\b"
    r"|\ball right\b|\bthat is right\b"
    r"|\b(?:have|has|had|is|are|anything|nothing|something|much|many|still|time|battery|what is) left\b"
)
NEGATOR = re.compile(
    r"\b(?:not|no|never|without|nothing|neither|nor|avoid(?:ing)?|stop|forget(?: about)?|except|instead of"
    r"|rather than|other than|stay off|keep off|get off|away from)\b"
)
NEGATION_SPAN = 8  # words after a negator it reaches, within its clause
# a negation said after what it negates, at the clause's end: "clearance is not", "height does not matter"
POSTPOSED_NEGATION = re.compile(
    r"\b(?:is|are) not(?: (?:important|needed|necessary|a priority|required|the point))?\s*$"
    r"|\b(?:does|do) not matter\s*$|\bis (?:irrelevant|secondary|unimportant)\s*$|\bcan wait\s*$"
)
CLAUSE = re.compile(r"[,;.!?:]+|\b(?:but|so|then|because|since|although|though|while|also)\b")
LOCATIVE = re.compile(
    r"\bthere (?:is|are)\b|\b(?:is|are|looks|look|seems|seem) (?:piled|stacked|placed|more|a lot)\b"
    r"|(?<!that )(?<!which )\b(?:is|are) (?:all |mostly |already |both )?on\b"
    r"|^ *(?:the |your |my |our )?(?:left|right|port|starboard)(?: hand)?(?: side| half| part| wall| end| aisle)?"
    r" (?:is|are|has|have|looks|seems|gets|got|was|were)\b"
    r"|\b(?:is|are|looks|look|seems|seem|gets|get) (?:\w+ )?(?:cluttered|blocked|crowded|full|busy|messy|packed"
    r"|narrow|tight|occupied|obstructed|clear|free|empty|open|wider)\b"
)
# a clause that describes the room rather than asking ("kids are playing on the left", "the left lane is for
# forklifts"): a be-verb, no imperative first and no wish in it
DESCRIPTIVE = re.compile(r"\b(?:is|are|was|were)\b")
# verbs that ask for a motion (an imperative starts with one; "and" + one starts a new request)
_MOVE_VERBS = (
    r"hug|stay|keep|go|fly|get|take|follow|head|move|stick|use|make|be|hold|climb|rise|ride|skim|zip|rush|race"
    r"|hurry|cruise|pass|come|run|steer"
)
IMPERATIVE = re.compile(
    r"^ *(?:please |now )?(?:" + _MOVE_VERBS + r"|turn|veer|favou?r|lean|shift|slide|bank|swing|aim|try|do"
    r"|let|avoid|give|maintain|remain|travel|proceed|navigate|route)\b"
    r"|\b(?:want|need|would like|should|must|have to|has to|please|better)\b"
)
# what a described side means: obstructed (against it), approved or open (for it), else nothing
OBSTRUCTION = re.compile(
    r"\b(?:people|persons?|kids|children|visitors|guests|staff|workers|patients|crowd\w*|forklifts?|traffic|busy"
    r"|cluttered|blocked|crowded|full|messy|packed|narrow|tight|occupied|obstructed|fragile|wet|dangerous|for)\b"
)
APPROVAL = re.compile(r"\b(?:way to go|better|best|good|fine|preferable|safer|nicer|wider)\b")
# a later clause's wall named by reference to the described one: "the fridge is along the right wall, so follow
# that wall"
REFER_BACK = re.compile(
    r"\b(?:that|this|the same) (?:wall|side)\b|\b(?:follow|hug|stay (?:near|close to|on|by)|stick to|keep to) it\b"
)
# drifting off a wall is a complaint: the wall is wanted, whatever negates the drift
DRIFT = re.compile(
    r"(?:\b(?:drift|float|stray|wander|slid|slip|veer|mov|get|gett|go|com)\w* (?:away from|off(?: of)?)"
    r"|\b(?:leav\w*|let go of|los[et]\w*|abandon\w*)"
    r"|\btoo far (?:away )?from) (?:the |that |your )?" + _SIDES + r"(?: hand)?(?: side)? (?:walls?|side|edge)\b"
)
SPACE_WORDS = re.compile(r"\b(?:space|open|free|clear|room|empty|wider)\b")
NOT_ROUTE = re.compile(
    r"\b(?:land(?:ing)?|hover(?:ing)?|hold (?:your |the )?position|hold still|stay (?:here|put|still)|stop"
    r"|wait|return|go back|come back|turn around|spin|rotate|yaw|take off|degrees"
    # manoeuvres and errands that are no route to the goal
    r"|orbit(?:ing)?|circl(?:e|ing)|loops?|spiral|flip|barrel roll|backwards?|sideways|upside down|zig ?zag|dance"
    r"|bring|fetch|deliver|pick up|grab|carry|drop off|send me|show me|scan(?:ning)?|count(?:ing)?|search(?:ing)?"
    r"|look (?:for|at|around)|find|inspect|check|film|record(?:ing)?"  # (the drone's devices: OFF_TOPIC)
    r"|follow(?:ing)? (?:me|us|him|her|them|(?:the|that|this|my|a|your) (?!(?:\w+ )?(?:walls?|edges?|sides?|left"
    r"|right|lines?|path|route|track|perimeter|boundary|contour|curve|trajectory|one|option)\b)\w+))\b"
)
# a clause that asks about something (how high can you fly, is the left propeller ok, how far is the goal)
# rather than asking for a route; "how about", "could you", "is it possible to" are requests, not questions
QUESTION = re.compile(
    r"^ *(?:how(?! about)|(?:what|which)(?! about| if| (?:is )?(?:the )?(?:\w+ )?(?:way|route|path))|where|when"
    r"|why(?! not| do not you)"
    r"|who|is(?! it (?:ok|okay|alright|fine|possible))|are(?! you able)|does|did|was|were|has|have"
    r"|do (?:we|i)|am i|do you(?! think| mind))\b"
)
# a clause about the drone's devices or the camera, not the route ("zoom the camera in on the shelf")
OFF_TOPIC = re.compile(
    r"\b(?:camera|photo(?:graph)?s?|pictures?|video|battery|propellers?|motors?|lights?|music|temperature"
    r"|zoom (?:in|out)|sd card|memory card)\b"
)
# words of other languages operators mix in (French, Spanish, Italian, Portuguese, German; accents folded),
# read as their English cue word
FOREIGN = {
    "gauche": "left", "izquierda": "left", "sinistra": "left", "esquerda": "left", "links": "left",
    "droite": "right", "derecha": "right", "destra": "right", "direita": "right", "rechts": "right",
    "rapide": "fast", "rapido": "fast", "rapida": "fast", "rapidissimo": "fast", "veloce": "fast",
    "schnell": "fast", "vite": "fast", "velocidad": "speed", "velocidade": "speed", "velocita": "speed",
    "vitesse": "speed", "lento": "slowly", "langsam": "slowly", "lentement": "slowly", "cuidado": "careful",
    "vorsicht": "careful", "vorsichtig": "careful", "prudence": "careful", "prudemment": "carefully",
    "prudente": "careful", "calma": "careful", "attenzione": "careful", "haut": "high", "hoch": "high",
    "oben": "high", "alto": "high", "alta": "high", "altura": "altitude", "altezza": "altitude",
    "plafond": "ceiling", "techo": "ceiling", "teto": "ceiling", "soffitto": "ceiling", "decke": "ceiling",
    "court": "short", "corto": "short", "corta": "short", "kurz": "short", "kurzester": "shortest",
    "breve": "short", "chemin": "way", "camino": "way", "ruta": "route", "percorso": "route", "weg": "way",
    "mur": "wall", "pared": "wall", "parede": "wall", "parete": "wall", "muro": "wall", "wand": "wall",
    "milieu": "middle", "medio": "middle", "mitte": "middle", "centro": "center", "lejos": "far",
    "lontano": "far", "loin": "far", "entlang": "along",
}  # fmt: skip
# a few Japanese cue words (operators type them amid English)
KANJI = {"左": " left ", "右": " right ", "壁": " wall ", "真ん中": " middle ", "慎重": " careful ",
         "全速力": " full speed ", "天井": " ceiling ", "最短": " shortest ", "高く": " high "}  # fmt: skip
FILLER = re.compile(
    r"\b(?:please|plz|pls|kindly|thanks|thank you|could you|would you|can you|will you|would you mind"
    r"|if you do not mind|i think|i would rather|i would like|i need you|i want you to|i want|let us|okay|ok"
    r"|alright|um|uh|basically|honestly|just|like|really|copy|roger|over and out|how copy|why do not you"
    r"|drone|tower to drone|no cap|fr|ngl|tbh|lowkey|lol|bro|dude|mate)\b|,?\s*\b(?:over|out)\s*$"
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
    # typed without the apostrophe
    (r"\b(do|does|did|is|are|was|were|should|would|could|have|has)nt\b", r"\1 not"), (r"\bcant\b", "can not"),
    (r"\bwont\b", "will not"),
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
        portside pronto gingerly equidistant aloft hustle snappy urgent urgently midway delicately prudently warily
        shadow skirt cling glued upper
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
    ("keep_on", r"\b(?:keep|leave|have|with) " + _THING.replace("((?:[a-z]+ )?", "((?:[a-z]+ )??")
     + r" ((?:close |near |right |tight |tightly |snug |hard |closely )?)on (?:your|the|my) (left|right)\b"),
    ("away_from", r"\b(?:away|far|clear|well away|distance) (?:from|of) " + _THING + r"(?= |$)"),
    ("away_from", r"\bgive " + _THING
     + r" (?:plenty of |lots of |a lot of |a wide |wide |some |enough )?(?:room|space|berth)\b"),
]  # fmt: skip
NOT_A_THING = frozenset(
    _words(
        """
        everything anything something it them top obstacle obstacles stuff things thing furniture clutter way room place
        space side left right end goal target middle centre center floor ground ceiling most all some any much
        walls wall to on in at there here and or of with the a an
        """
    )
)
HOMOPHONES = {"rite": "right", "wright": "right", "lef": "left"}  # typed by ear: no edit distance finds them
# a common word said for a side by ear (dictation) or shorthand, read so only before a wall or side word
SIDE_BY_EAR = [
    (re.compile(r"\b(?:write|rt|rgt|rght|r)(?= (?:walls?|side|hand)\b)"), "right"),
    (re.compile(r"\b(?:lift|lft|lt|l)(?= (?:walls?|side|hand)\b)"), "left"),
]
# texting shorthand: the words with their vowels dropped
SHORTHAND = {"lft": "left", "rght": "right", "rgt": "right", "fst": "fast", "slw": "slow", "hgh": "high",
             "cntr": "center", "ctr": "center", "shrtst": "shortest", "wll": "wall", "strt": "straight"}  # fmt: skip
# negation ends at these: "no detours, just the shortest way"
NEGATION_STOP = re.compile(
    r"\b(?:just|only|instead|simply|rather)\b|\band (?:then )?(?=(?:" + _MOVE_VERBS + r"|floor)\b)"
)
# the plain negators; the others (avoid, away from, stay off, ...) can themselves be negated
PURE_NEGATOR = frozenset({"not", "no", "never", "nothing", "neither", "nor", "without"})

# "keep the desks on your left and stay close to them": the thing kept beside is also hugged
CLOSE_TO_IT = re.compile(
    r"\b(?:close|near|tight|hard|snug|against|along|next|beside|skim\w*|hug\w*|brush\w*)"
    r"(?: up)?(?: against| to| along| by)? (?:them|it|those|these|that)\b"
)
CLOSE_NEXT = re.compile(  # "... really close", "... within arm's reach"
    r" (?:really |very |real |nice and |good and )?(?:close|tight|near|snug)\b| within (?:an )?arms? (?:reach|length)"
)
