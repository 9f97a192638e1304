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
_O = r"(?:all (?:of )?the |the |a |an |all |any |most |some |much |those |these |this |that |every |each |both )?"
_THINGS = r"(?:obstacles?|things?|anything|everything|stuff|objects?|furniture|junk|clutter|it|them)"
_WALL_WORDS = r"walls?|bulkheads?|partitions?"  # what a hug follows
_WALL = r"(?:" + _WALL_WORDS + r")"
LEXICON: list[tuple[str, tuple, tuple | None]] = [
    # words that look like cues and are none: "a quick question"
    (r"\bquick (?:question|one|check|note|word|update|thing)\b", (), None),
    # directness
    (
        r"(?:short(?:est)?|quickest|most direct|direct|straight(?:est)?) (?:route|path|way|line)"
        r"|(?:short(?:est)?|direct|straight) one\b"
        # "the way most short", "el camino mas corto": a comparative spelt out (non-native English, Romance order)
        r"|(?:(?:way|route|path) )?(?:mas|mais|plus|piu|most|more) short(?:est)?\b",
        (("directness", 1.0),),
        None,
    ),
    (
        r"(?:least|minimum|minimal|min|shortest|smallest|quickest) (?:distance|path length|length|travel)",
        (("directness", 1.2),),
        None,
    ),
    (r"minimi[sz]e (?:the )?(?:path|distance|length|route)(?: length)?", (("directness", 1.2),), None),
    (r"\bfewest (?:\w+ )?(?:metres|meters|feet|steps|turns|detours)\b", (("directness", 1.2),), None),
    (
        r"\bdirect(?:ly)?\b|\bstraight(?:forward)?\b|\bshortest\b|\bbee ?line\b|\befficient(?:ly)?\b"
        r"|as the crow flies|point to point|no frills|no nonsense|point (?:the |your )?nose (?:at|to|toward)",
        (("directness", 1.0),),
        None,
    ),
    (
        r"\b(?:fly|go|head|get|move|proceed|travel|come) (?:over )?(?:to|toward|towards|for) (?:the )?"
        r"(?:goal|target|destination|end point|end|finish)\b",
        (("directness", 0.5),),
        None,
    ),
    (r"\b(?:anything|nothing) (?:fancy|special|clever|creative)\b", (("directness", 0.6),), (("directness", 0.6),)),
    (
        r"\bnormal(?:ly)?\b|\bsimple\b|\bsimply\b|nothing fancy|\bobvious\b|\bplain\b|\bdefault\b|\bregular\b"
        r"|\busual(?:ly)?\b|\bstandard\b|\bordinary\b",
        (("directness", 0.6),),
        None,
    ),
    (
        r"\bdetours?\b|\bscenic\b|long way|\broundabout\b|\bwander(?:ing)?\b|out of your way|side routes?",
        (("directness", -1.0),),
        None,
    ),
    # speed
    (r"\bfastest (?:route|path|way|line)\b", (("speed", 1.0), ("directness", 0.3)), None),  # time, not length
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
        r"|\bspeedrun\b|make tracks|like the clappers"
        # "send it" alone is slang for full speed; "send it the direct way" is a route
        r"|\bsend it\b(?! (?:the|a|an|along|via|by|over|through|to|down|up|around|on|your|my|this|that)\b)"
        r"|\bgo,? go\b|record time|like you stole"
        r"|\baggressive(?:ly)?\b|(?:need|needed|want|wanted) (?:it |this |you )?(?:there |here |done )?yesterday"
        r"|(?:fly|go|push|run|drive) (?:it )?hard\b|\bsooner\b|\btick tock\b"
        r"|\bshave (?:some |a few |a couple of )?(?:seconds|time|minutes) off\b"
        r"|(?:could|can) (?:it|you|this thing) (?:possibly |even )?(?:go|fly|be|move) any slower"
        r"|hell for leather|bat out of hell|give it (?:some )?welly|put (?:your|the) foot down|get a wriggle on"
        r"|burn(?:ing)? rubber|\bin (?:a few |mere )?seconds\b|save (?:some )?time"
        r"|(?:in|within) (?:under|less than) (?:\w+ )?(?:seconds?|secs?|minutes?)\b",
        (("speed", 1.0),),
        None,
    ),
    # a preference "X over Y" (the "over" is no height): speed over safety, safety over speed
    (
        r"\b(?:speed|time|pace|fast|quick) (?:over|before|above) (?:safety|caution|care|clearance|margins?)\b",
        (("speed", 1.0), ("clearance", -0.5)),
        None,
    ),
    (
        r"\b(?:safety|caution|care|clearance|margins?) (?:over|before|above) (?:speed|time|pace)\b",
        (("clearance", 1.0), ("speed", -0.5)),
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
        + r"\w+|(?:far|away|clear|further|farther) from|keep clear|clear of|wide berth|\bberth\b",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"\bsafe(?:ly|r|st|ty)?\b|\bcareful(?:ly)?\b|\bcautio(?:n|us|usly)\b|\bclearance\b|\bmargins?\b|\bseparation\b",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"tight(?:er)? margins?|cut (?:it |corners )?close|cut(?:ting)? (?:any |the |some )?corners"
        r"|(?:minimal|low|lower|less|little|reduced|small|smaller|thin|tight) (?:clearance|margins?|separation|buffer"
        r"|caution|care|safety)\b",
        (("clearance", -1.0),),
        None,
    ),
    (  # risk named to be kept low: "low risk", "zero risk", "minimise risk"
        r"\b(?:low|lowest|lower|minimal|minimum|min|zero|no|least|less|reduced?) risk\b|minimi[sz]e (?:the )?risks?",
        (("clearance", 1.0),),
        None,
    ),
    (  # a distance from every wall at once is no hug: "2 m off every wall", "equal spacing from both walls"
        r"(?:off|from|away from|clear of) (?:every|all|both|each)(?: the| of the)? (?:"
        + _WALL_WORDS
        + r"|sides?|obstacles?)|\bequal (?:spacing|distance|gaps?|clearance)\b|\bsame distance\b",
        (("clearance", 1.0),),
        None,
    ),
    (
        r"\bmiddle\b|\bcent(?:er|re)(?:e?d)?\b|\bcent(?:er|re) ?lines?\b|\bcentral(?:ly)?\b|open space|open area"
        r"|free space"
        r"|(?:most|plenty of|lots of) (?:room|space)",
        (("clearance", 1.0),),
        None,
    ),
    (r"\bgentl[ey]\b|\bnervous\b|\bsteady\b", (("clearance", 0.5), ("speed", -0.5)), None),
    (r"\bwins? the race\b", (), None),  # "slow and steady wins the race": no race
    (
        r"\b(?:keep|stay|get) (?:well |right )?off (?:the |all |any |of )?(?:walls?|furniture|obstacles|everything|it"
        r"|them|things|stuff)\b|\bin the clear\b|\beggshells\b",
        (("clearance", 1.0),),
        None,
    ),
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
    # the ceiling or the floor named as what not to hit is no wish for a height: "without hitting the ceiling"
    (
        r"\b(?:hit|bump|crash|scrap|brush|touch|collid)\w* (?:into |against |with )?(?:the |a |any )?(?:\w+ )?"
        r"(?:ceiling|floor|ground|roof)\b(?: \w+)?",
        (),
        None,
    ),
    # a collision word shows concern for collisions, said with "not" or without ("anything you could hit")
    (
        r"\b(?:hit(?:ting)?|bump(?:ing)?|crash(?:ing)?|scrap(?:e|ing)|brush(?:ing)?|touch(?:ing)?(?! ?down)"
        r"|collid(?:e|ing))\b",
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
        + r"(?:top|obstacles?|everything|it|them|furniture|stuff|things|clutter|junk)\b|\bover ?head\b|\boverfly\b"
        r"|\b(?:go|fly|pass|hop|jump|head) over\b(?! to| there| here)",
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
        r"|\bskyward|\broof\b|\baloft\b|\bupstairs\b|\b(?:more|much|further|farther|way|higher) up\b",
        (("height", 1.0),),
        None,
    ),
    (
        r"\blow(?:er)?\b|(?<!on the )\bfloor\b|(?<!on the )\bground\b|\bdescend\b|\bbeneath\b|\bunder(?:neath)?\b"
        r"|(?:go|fly|stay|get) down\b(?! the| that| this| along| to| past| through)",
        (("height", -1.0),),
        None,
    ),
    (r"(?:go|fly|weav(?:e|ing)|going|flying) (?:around|round|between)\b", (("height", -0.5),), None),
    (r"\bat (?:the )?(?:same )?(?:height|level|altitude) (?:of|as)\b", (), None),
    (r"\bat (?:\w+ )?(?:head|eye|chest|waist|knee|table|desk|seat) (?:height|level)\b", (("height", -0.5),), None),
    (
        r"\bup and over\b|\b(?:take|bring|move|get|put) (?:it |her |him |the drone )?up\b(?! to| with| the)"
        r"|\bgain (?:some )?(?:height|altitude)\b",
        (("height", 1.0),),
        None,
    ),
    # side and walls
    (
        r"\b(?:hug(?:ging)?|follow(?:ing)?|along|skim(?:ming)?|shadow(?:ing)?|rid(?:e|ing)|trac(?:e|ing)"
        r"|skirt(?:ing)?|(?:stick|sticking|cling|clinging|glued|keep|stay|hold|pressed|pushed|tight|flush|hard)"
        r" (?:close |up )?(?:to|against|by|on|along))"
        r" " + _O + r"(?:\w+ )?(?:" + _WALL_WORDS + r"|side|obstacles|edge)\b|\bhug(?:ging)?\b"
        r"|\b" + _WALL + r" (?:follow(?:ing|er)?|hug(?:ging)?|crawl(?:ing)?)\b",
        (("wall", 1.0),),
        None,
    ),
    (r"\btuck(?:ed)? (?:in|up|away)\b|\btucked\b", (("wall", 1.0),), None),
    (
        r"(?:close|near|next) (?:to )?" + _O + r"(?:\w+ )?" + _WALL,
        (("wall", 1.0),),
        (("wall", -1.0), ("clearance", 1.0)),
    ),
]
_SIDES = r"(left|port|portside|right|starboard)"  # group 1: the side word
SIDE = re.compile(r"\b" + _SIDES + r"\b")
LEFT_WORDS = frozenset({"left", "port", "portside"})
# a side word that is not a direction: "right now", "all right", "what is left"
NOT_A_SIDE = re.compile(
    r"(?<!the )(?<!your )(?<!my )(?<!its )"
    r"\bright (?:now|away|here|there|then|into|at|down|in front|up|against|next|beside|behind|through|past)\b"
    r"|\bright in (?:the )?(?:middle|cent(?:er|re))\b"
    r"|\ball right\b|\bthat is right\b"
    r"|\b(?:have|has|had|is|are|anything|nothing|something|much|many|still|time|battery|what is) left\b"
)
NEGATOR = re.compile(
    r"\b(?:not|no|never|without|nothing|neither|nor|avoid(?:ing)?|stop|quit|forget(?: about)?|except|instead of"
    r"|(?:stay|keep|get) out of"
    r"|rather than|other than|stay off|keep off|get off|away from)\b"
)
NEGATION_SPAN = 8  # words after a negator it reaches, within its clause
# a negation said after what it negates, at the clause's end: "clearance is not", "height does not matter"
POSTPOSED_NEGATION = re.compile(
    r"\b(?:is|are) not(?: (?:important|needed|necessary|a priority|required|the point))?\s*$"
    r"|\b(?:does|do) not matter\s*$|\bis (?:irrelevant|secondary|unimportant)\s*$|\bcan wait\s*$"
)
# "caution off": a short clause that turns a thing off negates it ("head off" after more words does not)
SWITCHED_OFF = re.compile(r"^ *\w+(?: \w+)? off\s*$")
# clause breaks; "0.5 m" is one number and the "so" of "so careful" an intensifier, no break
CLAUSE = re.compile(
    r"(?:[,;!?:]|\.(?!\d))+|\b(?:but|then|because|since|although|though|while|also)\b"
    r"|\bso\b(?! (?:very |really )?(?:careful|cautious|slow|fast|quick|high|low|close|near|far|safe|timid|nervous"
    r"|much|many|long)\w*)"
)
# what a speaker says to take back what came before: the final wish counts ("go fast... actually no, land")
CORRECTION = re.compile(
    r"\b(?:actually,? no|no,? wait|wait,? no|scratch that|forget (?:it|that)|never ?mind|on second thoughts?"
    r"|change of plans?|or rather|correction)\b"
)
LOCATIVE = re.compile(
    r"\bthere (?:is|are)\b|\b(?:is|are|looks|look|seems|seem) (?:piled|stacked|placed|more|a lot)\b"
    r"|(?<!that )(?<!which )(?<!whatever )(?<!what )(?<!anything )(?<!everything )"
    r"\b(?:is|are) (?:all |mostly |already |both )?on\b"
    r"|^ *(?:the |your |my |our )?(?:left|right|port|starboard)(?: hand)?(?: side| half| part| wall| end| aisle)?"
    r" (?:is|are|has|have|looks|seems|gets|got|was|were)\b"
    r"|\b(?:is|are|looks|look|seems|seem|gets|get) (?:\w+ )?(?:cluttered|blocked|crowded|full|busy|messy|packed"
    r"|narrow|tight|occupied|obstructed|clear|free|empty|open|wider)\b"
)
# a clause that describes the room rather than asking ("kids are playing on the left", "the left lane is for
# forklifts"): a be-verb, no imperative first and no wish in it
DESCRIPTIVE = re.compile(r"\b(?:is|are|was|were|am)\b")
# verbs that ask for a motion (an imperative starts with one; "and" + one starts a new request)
_MOVE_VERBS = (
    r"hug|stay|keep|go|fly|get|take|follow|head|move|stick|use|make|be|hold|climb|rise|ride|skim|zip|rush|race"
    r"|hurry|cruise|pass|come|run|steer|step|shadow|trail|trace|track|cling|brush|tail|skirt|glide|drift|float"
)
IMPERATIVE = re.compile(
    r"^ *(?:please |now )?(?:" + _MOVE_VERBS + r"|turn|veer|favou?r|lean|shift|slide|bank|swing|aim|try|do"
    r"|let|avoid|give|maintain|remain|travel|proceed|navigate|route)\b"
    r"|\b(?:want|need|would like|should|must|have to|has to|please|better)\b"
)
# what a described side means: obstructed (against it), approved or open (for it), else nothing
OBSTRUCTION = re.compile(
    r"\b(?:people|persons?|kids|children|visitors|guests|staff|workers|patients|crowd\w*|forklifts?|traffic|busy"
    r"|cluttered|blocked|crowded|full|messy|packed|narrow|tight|occupied|obstructed|fragile|wet|dangerous|for"
    r"|i am|we are|someone|somebody|standing|sitting|working)\b"
)
# people named without a verb ("crowd by the machines on the right"), not "crowd the left side" (a verb)
PEOPLE = re.compile(
    r"^ *(?!crowd (?:the|your|that|this|it)\b)(?:\w+ ){0,3}(?:people|persons|kids|children|visitors|guests|staff"
    r"|workers|patients|crowds?|someone|somebody)\b"
)
APPROVAL = re.compile(r"\b(?:way to go|better|best|good|fine|preferable|safer|nicer|wider)\b")
# a later clause's wall named by reference to the described one: "the fridge is along the right wall, so follow
# that wall"
REFER_BACK = re.compile(
    r"\b(?:that|this|the same) (?:wall|side)\b|\b(?:follow|hug|stay (?:near|close to|on|by)|stick to|keep to) it\b"
    r"|\b(?:close|near|tight|next) to (?:them|those|these|it)\b|\b(?:follow|hug|skim|shadow) (?:them|those|these)\b"
    r"|\b(?:keep|hold|have) (?:it|them|that|this) (?:close|near|tight)\b"
)
# drifting off a wall is a complaint: the wall is wanted, whatever negates the drift
DRIFT = re.compile(
    r"(?:\b(?:drift|float|stray|wander|slid|slip|veer|mov|get|gett|go|com)\w* (?:away from|off(?: of)?|from)"
    r"|\b(?:leav\w*|let go of|los[et]\w*|abandon\w*)"
    r"|\btoo far (?:away )?from) (?:the |that |your )?" + _SIDES + r"(?: hand)?(?: side)? (?:walls?|side|edge)\b"
)
# a clause about an earlier flight is no wish ("last time you hugged the right; this time the other side")
PAST = re.compile(
    r"^ *(?:(?:just )?(?:like|as|unlike) )?(?:the )?(?:last|previous) (?:time|run|flight|attempt|try|go|pass|round)\b"
    r"|^ *(?:you|it) (?:always|keep|kept)\b"
)
OTHER_SIDE = re.compile(r"\b(?:the )?(?:other|opposite) (?:side|wall|way)\b|\bmirror (?:that|it|this)\b")
SPACE_WORDS = re.compile(r"\b(?:space|open|free|clear|room|empty|wider)\b")
NOT_ROUTE = re.compile(
    r"\b(?:land(?:ing)?|touch ?down|(?:set|put) (?:it |her )?down|hover(?:ing)?|hold (?:your |the )?position"
    r"|hold still|stay (?:here|put|still)|stop"
    r"|wait|return|go back|come back|turn around|spin|rotate|yaw|take off|degrees|park (?:it|here|there)"
    r"|knock it on the head|(?:do not|never) (?:go|move|fly) anywhere|stay where you are|not yet|hold on|hang on"
    r"|(?:do not|not) (?:\w+ ){1,3}yet"
    # mission administration
    r"|print|list (?:all |the )?(?:waypoints|logs|params|parameters|missions?|files)|upload|download|reboot"
    r"|restart|calibrat\w*|settings|save (?:the |a |my |this )?(?:log|logs|map|mission|file|data|recording|waypoints?)"
    r"|go get|go and get|get me"
    # manoeuvres and errands that are no route to the goal
    r"|orbit(?:ing)?|circl(?:e|ing)|loops?|spiral|flip|barrel roll|backwards?|sideways|upside down|zig ?zag|dance"
    r"|bring|fetch|deliver|pick up|grab|carry|drop off|send me|show me|scan(?:ning)?|count(?:ing)?|search(?:ing)?"
    r"|look (?:for|at|around)|find|inspect|check|film|record(?:ing)?(?! time)"  # (the drone's devices: OFF_TOPIC)
    r"|follow(?:ing)? (?:me|us|him|her|(?:the|that|this|my|a|your) (?!(?:\w+ )?(?:walls?|edges?|sides?|left"
    r"|right|lines?|path|route|track|perimeter|boundary|contour|curve|trajectory|one|option)\b)\w+))\b"
)
# praise alone asks for nothing ("nice flying!", "good job")
PRAISE = re.compile(
    r"^ *(?:(?:very|really|so|that was|that is) )?(?:nice|good|great|well done|awesome|cool|perfect|excellent"
    r"|brilliant|lovely|amazing|sweet|smooth)(?: (?:job|work|flying|flight|one|stuff|landing|going|drone))?[ !.]*$"
)
# a clause that asks about something (how high can you fly, is the left propeller ok, how far is the goal)
# rather than asking for a route; "how about", "could you", "is it possible to" are requests, not questions
QUESTION = re.compile(
    r"^ *(?:(?:lol|haha|ok|okay|so|hey|oh|um|uh|wow|and|but|also) )*"
    r"(?:how(?! about)|(?:what|which)(?! about| if| (?:is )?(?:the )?(?:\w+ )?(?:way|route|path))|where|when"
    r"|why(?! not| do not you)"
    r"|who|is(?! it (?:ok|okay|alright|fine|possible)| enough)|are(?! you able)|does|did|was|were|has|have"
    r"|do (?:we|i)|am i|do you(?! think| mind))\b"
)
# a clause about the drone's devices or the camera, not the route ("zoom the camera in on the shelf")
OFF_TOPIC = re.compile(
    r"\b(?:camera|photo(?:graph)?s?|pictures?|pics?|snapshot|selfie|video|propellers?|motors?|music|temperature"
    r"|app|software|website|interface|wifi|signal"
    r"|zoom (?:in|out)|sd card|memory card)\b"
    # the lights as a device ("turn the lights on"); ceiling lights are things in the room, light blue a colour
    r"|(?<!ceiling )(?<!hanging )(?<!overhead )(?<!strip )\blights\b|\b(?:the|your|its) light\b(?! blue)"
    r"|\blight (?:on|off)\b"
    r"|(?<!like your )(?<!like my )(?<!like its )\bbattery\b"  # "like your battery depends on it": an idiom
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
    "lontano": "far", "loin": "far", "entlang": "along", "curto": "short", "caminho": "way",
    # Hindi and Turkish in Latin letters (the Turkish dotless i folded to i)
    "dheere": "slowly", "dhire": "slowly", "jaldi": "fast", "tez": "fast", "upar": "up", "seedha": "straight",
    "baayen": "left", "bayen": "left", "daayen": "right", "dayen": "right", "deewar": "wall", "diwar": "wall",
    "hizli": "fast", "acele": "hurry", "yavas": "slowly", "sag": "right", "sol": "left", "duvar": "wall",
    "duvara": "wall", "yuksek": "high", "dikkatli": "careful", "yakin": "close", "git": "go",
}  # fmt: skip
# cue words of languages in other scripts that operators type amid English (Japanese, Chinese, Korean,
# Russian, Hindi, Arabic), replaced wherever they occur (these scripts glue particles and prefixes on)
OTHER_SCRIPTS = {"左": " left ", "右": " right ", "壁": " wall ", "真ん中": " middle ", "慎重": " careful ",
         "全速力": " full speed ", "天井": " ceiling ", "最短": " shortest ", "高く": " high ",
         "墙": " wall ", "快": " fast ", "慢": " slowly ", "小心": " careful ", "中间": " middle ",
         "直接": " directly ", "왼쪽": " left ", "오른쪽": " right ", "벽": " wall ", "빨리": " fast ",
         "천천히": " slowly ", "조심": " careful ",
         "높이": " high ", "가운데": " middle ", "влево": " left ", "налево": " left ", "слева": " left ",
         "левой": " left ", "левую": " left ", "вправо": " right ", "направо": " right ", "справа": " right ",
         "правой": " right ", "правую": " right ", "стены": " wall ", "стене": " wall ", "стеной": " wall ",
         "стена": " wall ", "быстрее": " faster ", "быстро": " fast ", "медленно": " slowly ", "осторожно": " careful ",
         "выше": " higher ", "высоко": " high ", "потолк": " ceiling ", "посередине": " middle ", "прямо": " straight ",
         "बाएं": " left ", "दाएं": " right ", "दीवार": " wall ", "तेज़": " fast ", "धीरे": " slowly ", "ऊपर": " up ",
         "يسار": " left ", "يمين": " right ", "بسرعة": " fast ", "ببطء": " slowly ", "الجدار": " wall ",
         "بحذر": " carefully ", "الوسط": " middle "}  # fmt: skip
# short non-Latin words that would match inside longer ones: replaced only as whole words
SCRIPT_WORDS = {"над": "over", "мебелью": "furniture", "мебель": "furniture"}  # fmt: skip
# chat words that are no typos of a cue ("lol" is not "low")
SLANG = frozenset(
    {"lol", "lmao", "omg", "btw", "idk", "haha", "hehe", "rofl", "imo", "imho", "thx", "ty", "pls", "plz"}
)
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
CANDIDATE_NOUN = r"(?:one|line|path|route|trajectory|candidate|option|curve|track|mode|choice|way)"
# what may follow a colour said alone ("yellow please", "magenta this time")
AFTER_NAME = r"(?: (?:please|pls|plz|thanks|thank you|thx|now|again|instead|today|this time|then|mode))* *$"
NUMBER_WORDS = {
    w: i for i, w in enumerate(("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"))
}
INDEX = re.compile(
    r"\b(?:mode|option|number|candidate|path|line|trajectory|choice|route|no|#)\s*#?\s*([0-9]|"
    + "|".join(NUMBER_WORDS)
    + r")\b"
)
# set phrases read as what they mean, after the contractions are expanded: a rhetorical question or a
# double negative is a request ("why not follow the left wall", "why go round it when...", "no reason not to")
REWRITES = [
    (r"\bwhy (?:not|do not (?:you|we))\b", "how about"),
    (r"\bno reason not to\b", "feel free to"),
    (r"\b(?:would|could|should) not (?:it|that) be (?:\w+ )?(?:if you |to )?", "please "),
    (r"\bis there (?:any )?(?:chance|way) (?:you could |you can |to |for you to )?", "please "),
    (r"\bwhy (?:would|should|must) (?:we|you|i|it|the drone) |\bwhy (?:do|does) (?:you|it) (?=always|keep)", "do not "),
    (r"(?:^|(?<=[,.;!?] ))(?:is|are|was) not (?=(?:the|that|this|it) )", ""),  # "isn't the left wall the one"
    (r"\bwhy (?=(?:go|fly|take|squeeze|hug|climb|crawl|creep|dawdle|bother|risk|waste|weave|zigzag)\b)", "do not "),
]
CONTRACTIONS = [
    (r"\bwon't\b", "will not"), (r"\bcan't\b", "cannot"), (r"\bcannot\b", "can not"), (r"n't\b", " not"),
    (r"'re\b", " are"), (r"'ll\b", " will"), (r"'d\b", " would"), (r"'ve\b", " have"), (r"\blet's\b", "let us"),
    (r"\b(there|it|that|what|here|time|left|right|port|starboard|middle|center|centre)'s\b", r"\1 is"),
    (r"'m\b", " am"), (r"'s\b", ""),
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
        shadow skirt cling glued upper caution default regular usual standard upstairs junk aggressive aggressively
        centerline centreline spacing equal bulkhead bulkheads tight tighter tightly sooner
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
    ("pass_on", r"\b(?:pass(?:ing)?|go(?:ing)? past|past|around|round|go(?:ing)? by|go(?:ing)? around) " + _THING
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
        walls wall to on in at there here and or of with the a an this that these those time way now
        tight tucked tuck close well hard snug against toward towards into onto by near beside over
        """
    )
)
HOMOPHONES = {
    "rite": "right",
    "wright": "right",
    "lef": "left",
    "strait": "straight",
}  # typed by ear: no edit distance finds them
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
# said without punctuation, a new imperative starts a new request ("don't go around the boxes go over them"):
# a motion verb three or more words after the negator, not in "to go", "let it go", "or hug"
RESTART = re.compile(
    r"(?<!\bto )(?<!\bit )(?<!\byou )(?<!\bme )(?<!\blet )(?<!\bwill )(?<!\bcan )(?<!\bever )(?<!\bor )"
    r"(?<!\bnor )(?<!\band )(?<!\bwould )(?<!\bshould )(?<!\balways )(?<!\bnot )(?<!\bnever )(?<!\bno )(?<!\bdo )"
    r"\b(?:" + _MOVE_VERBS + r")\b"
)
# the plain negators; the others (avoid, away from, stay off, ...) can themselves be negated
PURE_NEGATOR = frozenset({"not", "no", "never", "nothing", "neither", "nor", "without"})

# "keep the desks on your left and stay close to them": the thing kept beside is also hugged
CLOSE_TO_IT = re.compile(
    r"\b(?:close|near|tight|hard|snug|against|along|next|beside|skim\w*|hug\w*|brush\w*|follow\w*|shadow\w*)"
    r"(?: up)?(?: against| to| along| by)? (?:them|it|those|these|that)\b|\b(?:them|it) (?:close|closely|tight)\b"
)
CLOSE_NEXT = re.compile(  # "... really close", "... within arm's reach", "..., nice and close"
    r",? (?:really |very |real |nice and |good and )?(?:close|tight|near|snug)\b| within (?:an )?arms? (?:reach|length)"
)
