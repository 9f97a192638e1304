# HELD-OUT instructions: evaluation only. Written before the offline selector was tuned, never used to
# tune it, never edited to make it pass (git log shows this file's history). The selector's reference
# phrasings (the mode catalog) must not equal any line here (tests/test_instruction_set.py).
# Layout: mode -> style -> lines; "none" = fits no mode (the selector must answer "none").
# Styles: terse, polite, radio (operator radio-speak), rambling, typo, negation, object (relative to a
# thing in the room), named (the mode, its colour or index named outright), synonym (other words for
# distance / speed / height / side).
# "outside" (151 lines): written blind on 2026-12-15 by a writer who had read neither the selector nor these
# files, after four rounds of tuning on four other blind sets (learn.yaml "outside*"); added untouched, less
# the 24 common lines either part already had, and never tuned on: its misses stay (README).
# "outside_2": a seventh blind writer's lines (a week of ordinary operators), added untouched after the
# fifth tuning round, less the lines either part already had; never tuned on.
# "outside_3" (202) and "outside_4" (202): two more blind writers (everyone: FPV slang, children, the elderly,
# texting; roboticists' technical words and blunt critiques), written on 2026-12-15 beside the seven learn
# sets "outside_6".."outside_12" and scored only after the sixth round of tuning was done (239/242 and
# 227/237 as written, 97.1 % and 93.3 % before that round); added untouched less the lines either part
# already had (40 and 35, mostly short common ones), never tuned on.
shortest:
  terse:
    - straight to the goal
    - direct route
    - shortest path now
  polite:
    - could you please just take the most direct way there
    - would you mind flying straight to the end point, thanks
    - kindly head for the goal without any detour
  radio:
    - drone, proceed direct to waypoint, over
    - copy, direct to target, minimum distance
    - "tower to drone: route direct, out"
  rambling:
    - okay so basically I just want you to get over to the far end of the room by the quickest line you can find, nothing fancy
    - alright, no need to get creative here, the mission is simply to reach the goal so go the straightforward way
    - so I was thinking, since there's nothing special we need, just fly the plain normal route to where we're going
  typo:
    - go strait to the goal
    - take the shortst route
    - most dirrect path plz
  negation:
    - don't take any detours
    - no wandering around, just go to the goal
    - don't bother with side routes, head straight there
  object:
    - fly straight past the table to the far wall
    - head directly toward the cabinet at the end
    - go the straight way past the chairs to the goal
  named:
    - shortest mode
    - use the blue path
  synonym:
    - take the least distance route to the target
    - minimize the path length
  outside:
  - "just go straight to the goal"
  - "take the direct route"
  - "beeline it to the target"
  - "as the crow flies, please"
  - "shortest path to the destination"
  - "could you please take the most direct way there?"
  - "no detours, just get there in the fewest meters"
  - "we're low on battery, so cover the least distance possible"
  - "shrtest route pls"
  - "roger, proceed direct to waypoint, out"
  - "forget the wall hugging, just take the normal direct route"
  - "ugh, stop flying up there and just take the plain shortest way"
  - "no need for anything fancy, standard route to the goal"
  - "minimum distance, go"
  - "pls go direct to the kitchen door"
  - "take the straightest line you can to the far table"
  - "route me the short way"
  - "I want the path with the least length"
  - "direct to goal, nothing special"
  - "por favor, the most short way to the goal"
  - "go there directly, no need to stay near walls or go high"
  - "take the shortcut across the room to the target"
  - "least mileage route to the goal please"
  - "ok, back to normal, direct path"
  - "the target is right across from you, just fly the straight line"
  outside_2:
  - "Just take the most direct route to the goal."
  - "Go straight to the target, shortest path please."
  - "Head over there the normal way, nothing fancy."
  - "Could you take the shortest way to the exit door?"
  - "min distance route to waypoint B"
  - "shortst path to the goal pls"
  - "Drone, proceed direct to objective, over."
  - "Cut straight across the room to the far corner, no detours."
  - "Since the battery is getting low, take the least distance route to the charging pad."
  - "Don't go the long way around, just take the direct line."
  - "Okay forget the wall thing, just go the shortest way now."
  - "Route to the lab entrance covering the fewest meters possible."
  - "Ve directo al objetivo por el camino más corto."
  - "Nimm einfach den kürzesten Weg zum Ziel, bitte."
  - "Beeline it to the kitchen table."
  - "As the crow flies to the goal, please."
  - "Just the plain default route, no wall hugging, no climbing, nothing special."
  - "Take the direct route past the sofa to the goal, normal pace."
  - "Go the shortest way around the desks to the printer."
  - "Wrong way, you're taking a detour. Just go direct."
  - "Shortest route plz, we're measuring path length today."
  - "Straight line to the door, minimum distance."
  - "Control to drone: shortest path to marker three, acknowledge."
  - "seedha goal pe chalo yaar, sabse chhota raasta"
  - "Alright, so the last run took forever because you looped around the whole lab. This time I just want the plain shortest path to the goal, nothing special, okay?"
  outside_3:
  - "shortest path pls"
  - "take the most direct route, no detours"
  - "straight line to the end point, nothing fancy"
  - "normal route is fine"
  - "go the regular way"
  - "blue mode"
  - "take the blue one"
  - "dont take any detours, just the direct line"
  - "fly direct to the goal like you normally would"
  - "no need to go around the room, cut straight across to the goal"
  - "shortst rout"
  - "just the default path thanks"
  - "point A to point B, simplest line"
  - "go the way with the least distance"
  - "Don't bother with the walls or the ceiling, just take the direct path."
  - "minimum distance to the goal pls"
  - "dear, could you just send it the usual way to the other side of the room"
  - "as the crow flies"
  - "straight over to the goal past the table, no zigzagging"
  - "fly the standard route"
  - "direct pathing, ez"
  - "Hey drone, take the shortest route to the goal."
  - "no wandering, go directly to the goal"
  - "whatever path around the couch is shortest, take that one"
  - "just go. normal. direct."
  - "keep it simple and head straight for the goal"
  - "least meters travelled, that's all i care about"
  - "dirct path to goal"
  - "don't overthink it, just the plain normal route"
  - "go to the goal by the shortest possible path, even if it passes near the bookshelf"
  - "efficient path, no extra distance"
  - "take the straightest path you can to the goal"
  - "I don't need anything special, just get there the direct way"
  outside_4:
  - "Just take the direct path to the goal."
  - "Straight line, start to goal, no detours."
  - "Minimum path length trajectory please."
  - "Plan the geodesic and fly it."
  - "Shortest route. Go."
  - "Last run wandered all over the room; this time just the most direct path."
  - "Don't hug any walls, don't climb, just the normal shortest route."
  - "Use the default planner with no extra cost terms."
  - "Pure distance cost, nothing else weighted."
  - "shortst path pls"
  - "Why did you detour around the couch? Drop the extra waypoints and take the direct line."
  - "Nominal trajectory, no lateral bias, no altitude change, shortest distance."
  - "Fewest meters flown wins."
  - "Just fly the normal route."
  - "Regular path, nothing fancy."
  - "Don't bother keeping to the middle of the room, just go the direct way."
  - "Reset to the baseline behaviour: shortest path to goal."
  - "Minimize path length subject to collision constraints, that's it."
  - "Straight-line-ish path around the chair, whichever side is shorter."
  - "Default mode please"
  - "Point to point, most efficient route in terms of distance."
  - "The previous trajectory was long and loopy; I want the plain direct route at normal speed."
  - "Just get there by the most direct path, no sightseeing."
  - "stright to the goal"
  - "Go the usual way."
  - "Take the beeline to the goal marker."
  - "Cost function equals path length. Run it."
  - "Don't take the scenic route this time."
  - "No detours, no altitude games, no wall following. Direct."
  - "Shortest feasible path to the goal waypoint."
  - "Just head straight for the goal."
  - "Fly the standard direct trajectory like in the baseline test."
  - "I don't care about clearance or speed here, I just want the least distance travelled from start to goal."
safe_center:
  terse:
    - safety first
    - max clearance
    - stay central
  polite:
    - please keep a good distance from the furniture
    - could you fly as carefully as possible, thank you
    - would you kindly stay well away from everything
  radio:
    - drone, maintain maximum standoff from obstacles, over
    - request wide berth on all objects, how copy
    - negative contact, keep clear of everything, out
  rambling:
    - there's a lot of stuff in this room and I really don't want to risk bumping into any of it, so keep as much space around you as you can
    - I'm a bit nervous about the obstacles in here, so just fly through the middle of the open area and stay far from all of it
    - the furniture is expensive and I'd hate for us to scratch something, so take the path with the most room on every side
  typo:
    - stay in the cnetre of the room
    - fly safley please
    - keep your distnace from the walls
  negation:
    - don't get near any obstacles
    - never come close to the walls
    - don't take any risks in here
  object:
    - give the sofa and the table plenty of room
    - stay far from the shelves and the desks
    - keep clear of the boxes, don't brush them
  named:
    - safe center mode
    - go with the green one
  synonym:
    - maximise the margin to every obstacle
    - prioritise clearance over speed
  outside:
  - "stay in the middle of the room"
  - "keep max distance from everything"
  - "careful, lots of fragile stuff here, keep well away from all of it"
  - "fly down the center of the hallway"
  - "could you please stay as far from obstacles as you can?"
  - "slow and steady, keep clear of the walls"
  - "no scraping along walls, center yourself"
  - "stay centred between the walls"
  - "maximum clearance, out"
  - "safty first, stay away from stuff"
  - "don't get near the furniture, keep to the middle of the space"
  - "keep your distance from the shelves and the walls on both sides"
  - "you're too close to the wall! back to the middle"
  - "thread the middle of the gap between the tables"
  - "grandma mode, nice and cautious, far from everything"
  - "keep a big bubble of space around you"
  - "there are people around, so stay clear of everyone and everything"
  - "be careful, keep equal distance from both walls"
  - "please fly in centre, far of obstacles"
  - "hold the midline of the corridor"
  - "no risks, keep as much room around you as possible"
  - "don't rush and don't hug anything, just stay in the open space"
  - "tiptoe through, don't touch anything, stay centered"
  outside_2:
  - "Be careful and stay away from everything."
  - "Keep to the middle of the free space."
  - "Maximum clearance from all obstacles, please."
  - "Go slow and steady, stay centered in the corridor."
  - "Fly cautious, centered, over."
  - "stay in the midle away from walls"
  - "Whoa, too close to that shelf. Back off and keep to the center."
  - "There are fragile vases around, so give everything a wide berth."
  - "Don't get near the walls or the furniture."
  - "Play it safe, keep as much distance as you can from everything."
  - "Stay dead center in the hallway."
  - "Mantente en el centro, lejos de todo."
  - "Reste au milieu, loin des murs, sois prudent."
  - "Take the safest route with lots of room on every side."
  - "Keep well clear of the tables and chairs."
  - "Thread down the middle between the desks, nice and careful."
  - "Safety first — centered path, max distance from obstacles."
  - "I'm nervous about this room, please be extra cautious."
  - "Neither wall, just the center of the corridor."
  - "Steer clear of everything and go gently."
  - "Center line please, keep a safe buffer."
  - "Don't hug anything, give every obstacle plenty of space."
  - "beech mein raho, kisi cheez ke paas mat jao"
  - "Take it easy, no close calls, keep your distance."
  - "We just had a crash last time, so for this run please stay in the middle of the open space and keep loads of clearance from every wall and piece of furniture."
  outside_3:
  - "stay away from everything"
  - "keep to the middle of the room"
  - "fly carefully please"
  - "go slow and careful, my grandma's vase is on the shelf"
  - "max clearance from walls and furniture"
  - "dont get close to the walls"
  - "green mode"
  - "use the green one"
  - "gentle flight, no bumping into anything"
  - "keep your distance from the couch and the table"
  - "stay centered between the obstacles"
  - "be cautious, there are kids in the room"
  - "safest path pls"
  - "plz fly safe and stay away from the lamp"
  - "take it nice and easy, lots of space around you"
  - "don't rush, just be careful and keep away from stuff"
  - "middle of the gap, not near either side"
  - "Could you make it fly very gently? I'm afraid it'll hit the china cabinet."
  - "cautious mode"
  - "keep a wide berth around all the chairs"
  - "fly like there's a sleeping baby in here, slow and careful"
  - "carefull, stay in the centre of the free space"
  - "i dont want it scraping anything, keep max distance from obstacles"
  - "slowly pls"
  - "baby steps, stay clear of the plants"
  - "no cutting corners near the desk, give everything room"
  - "safe route, as far from the walls as possible"
  - "stay in the open space in the middle"
  - "take the route that keeps it furthest from the furniture"
  - "easy does it"
  - "not too close to anything ok"
  - "My hands are shaky, so please have it go slowly and carefully and keep it away from everything."
  - "fly down the middle of the hallway, away from both walls"
  - "avoid getting anywhere near the TV, keep it well clear of obstacles"
  outside_4:
  - "Maximize clearance from all obstacles."
  - "Stay in the middle of the free space."
  - "Keep max distance from walls and furniture."
  - "Fly cautiously, there are people in the room."
  - "take the green one please"
  - "Last run clipped the lamp. Give everything a wide berth this time."
  - "Bump up the margin to every obstacle as much as possible."
  - "Slow and careful to the goal."
  - "Centerline of the corridor, equidistant from both walls."
  - "Follow the medial axis, basically the Voronoi path."
  - "Don't cut corners near the shelves; stay as far from them as you can."
  - "Gentle flight, max clearance."
  - "safe mode plz, keep away form the walls"
  - "Prioritize obstacle distance over path length."
  - "Stay well clear of the chairs and the table legs."
  - "The drone got way too close to the whiteboard last time. I want it centered in the open space."
  - "Not close to anything. Keep to the middle."
  - "Careful, there's a glass vase on the table, keep your distance from everything."
  - "Fly like you're carrying something fragile."
  - "Take it easy, slow, lots of margin."
  - "Crank the clearance cost weight; I'd rather it take longer than get anywhere near a wall."
  - "Max-min distance trajectory."
  - "Carefull flight thru the middle"
  - "Avoid proximity to any obstacle, stay in the center of the room."
  - "Nothing fast, nothing tight, just stay in the middle."
  - "Keep a big safety bubble around the drone."
  - "Stay centered between the sofa and the bookcase, equal gap to both."
  - "Do not fly near the walls; keep to the center."
  - "Be gentle, we're testing with a new prop guard."
  - "I want the safest path, not the shortest."
  - "Inflate obstacles as much as possible and plan through the middle."
  - "Cautious mode, keep off the furniture."
  - "Stay away from walls."
  - "Fly slow and steady to the goal, away from everything."
left_hug:
  terse:
    - left side
    - go left
    - hug left
  polite:
    - please stay close to the left wall
    - could you fly along the left-hand side, thanks
    - if you don't mind, take the passage on the left
  radio:
    - drone, route via left side, over
    - proceed port side, hold the wall, out
    - left track, hug it, copy
  rambling:
    - so the way I see it the left side of the room looks more open from here, why don't you just follow that wall all the way down
    - um, I think it'd be better if you sort of kept yourself over on the left the whole time, close to the wall there
    - there's stuff in the middle and on the right, so basically stick to the left edge until you get to the end
  typo:
    - keep to the lfet
    - folow the left wal
    - stay on teh left side
  negation:
    - not the right side, the left one
    - don't go right, stay left
    - avoid the right side of the room
  object:
    - pass the boxes on their left
    - keep the table on your right
    - go around the pillar on the left
  named:
    - left hug mode
    - take the yellow line
  synonym:
    - keep to the port side
    - stay along the left-hand edge
  outside:
  - "stay close to the left wall"
  - "keep the wall on your left, nice and tight"
  - "could you please fly along the left-hand wall?"
  - "because the right side is crowded with people, stick to your left wall"
  - "left wall follow"
  - "keep the bookshelf close on your left side"
  - "pass the sofa on your left, brushing close to it"
  - "no not the right, I said hug the LEFT"
  - "skim along the port side wall"
  - "lean left and shadow that wall"
  - "keep tight to whatever's on your left"
  - "hgu the left wal plz"
  - "copy, follow left boundary closely, out"
  - "mantain near the left wall please, thank you"
  - "keep the cabinets snug on your left as you go"
  - "ride the left edge of the hallway"
  - "don't drift to the middle, stay glued to the left side"
  - "left-hand rule, keep that wall close"
  - "keep the desks tight on your left the whole way"
  - "I want you to trace the left wall to the goal"
  - "ugh you're in the middle again, get back against the left wall"
  - "keep close to the things on your left side"
  - "la pared izquierda, stay near it please"
  - "cozy up to the left-hand wall"
  outside_2:
  - "Keep close to the left wall."
  - "Hug the left side all the way to the goal."
  - "Stay tight along the wall on your left."
  - "Please follow the left-hand wall as you go."
  - "Left wall follow, over."
  - "hug teh left wall"
  - "Wrong side! I said left, stick to the left wall."
  - "People keep walking past on the right, so keep close to the obstacles on your left."
  - "Skim along the shelves on your left."
  - "Don't follow the right wall, follow the left one."
  - "Mantente pegado a la pared izquierda."
  - "Longe le mur de gauche, s'il te plaît."
  - "Keep the left wall within arm's reach the whole way."
  - "Ride the left wall to the end of the corridor."
  - "Can you keep tight to the cabinets on your left side?"
  - "Left-hand wall following mode, please."
  - "Stay glued to whatever's on your left."
  - "Hold close to the lefthand obstacles till you reach the goal."
  - "I'm mapping the left wall with the side camera, so fly close alongside it."
  - "Go along the left wall, not down the middle."
  - "lefty wall hug pls"
  - "Keep your port side close to the wall."
  - "Scrape the left side — well, not literally, just stay really close."
  - "Bitte links an der Wand entlang fliegen."
  - "Hey, sorry to change plans, but could you switch over and keep yourself close to the wall on your left for the rest of the way to the goal? Thanks."
  outside_3:
  - "stay on the left side"
  - "yellow mode"
  - "go with the yellow one"
  - "follow the left wall all the way to the goal"
  - "stick close to the stuff on your left"
  - "not the right side, keep to the left"
  - "lft wall pls"
  - "go along the left side by the bookshelf"
  - "keep the wall on your left the whole way"
  - "left side of the room, close to the wall"
  - "ride the left edge"
  - "stay tight to the left, near the sofa"
  - "Please keep it near the left hand wall, dear."
  - "don't drift to the middle, stay close to the left wall"
  - "skirt along the obstacles on the left"
  - "keep to the left like you're driving in the UK, close to the edge"
  - "go down the left side of the room past the window"
  - "shadow the left wall"
  - "left hugging path"
  - "whatever is on ur left, stay close to it"
  - "brush past the furniture on your left side, keep close to it"
  - "i want it flying next to the left wall, not the right one"
  - "keep leftish, near the wall"
  - "follow the wall on the left-hand side toward the goal"
  - "Take the left lane near the bookcases"
  - "left side route, tight to the wall"
  - "hug tha left wall bro"
  - "Drone, keep close to your left side all the way there."
  outside_4:
  - "Keep close to the left side."
  - "Follow the port-side wall to the goal."
  - "Stay tight to obstacles on your left."
  - "Left wall following, ego frame."
  - "Bias the trajectory to the left, close to whatever's on that side."
  - "Keep the left wall within half a meter the whole way."
  - "Last run drifted to the right; I want it hugging the left side."
  - "Go along the left side of the room past the bookshelf."
  - "Don't go down the middle, keep to the left."
  - "Not the right side — the left. Stay close to it."
  - "Skim the left edge of the free space."
  - "Port side, tight."
  - "Keep the obstacles on your left and stay near them."
  - "Trace the wall on your left all the way."
  - "Left-hand rule, follow the wall."
  - "Keep to the left like you're driving in the UK, right up against the kerb."
  - "Stick to the left wall, past the filing cabinets."
  - "Minimize distance to left-side obstacles."
  - "Shift the lateral setpoint toward the left wall and follow it."
  - "Ride the left wall to the goal."
  - "Stay close on the port side, near the desks."
  - "Take the yellow one."
  - "Lean left, close to the wall, for the whole trajectory."
  - "Keep the left boundary close, don't center."
  - "The previous path was centered; I want it offset hard to the left, following the wall."
  - "Follow the left side of the corridor, close to the wall."
  - "Go by the left wall."
  - "Keep the couch on your left and stay close to it."
  - "Wall-follow, left side."
  - "hugg the lefft wall"
right_hug:
  terse:
    - right side
    - go right
    - right wall
  polite:
    - please follow the right wall
    - could you kindly keep to the right, thanks
    - would you take the right passage please
  radio:
    - drone, route via right side, over
    - starboard side, follow the wall, out
    - copy, right track, hug the wall
  rambling:
    - the right side seems to have more space from what I can see, so just stay along that wall the whole way, okay
    - I'd rather you kept over to the right for this one, like close to the wall there on your right, all the way
    - so there's a sofa on the left and I don't trust it, basically stay on the right edge until the end
  typo:
    - keep to the rihgt
    - follow the rigth wall
    - hug the right wal
  negation:
    - not the left, take the right
    - don't go left
    - stay off the left side
  object:
    - pass the sofa on its right
    - keep the boxes on your left
    - go around the printer on the right side
  named:
    - right hug mode
    - the magenta one please
  synonym:
    - starboard, close to the wall
    - stay along the right-hand edge
  outside:
  - "stay close to the right wall"
  - "keep the wall on your right, tight"
  - "would you mind flying along the right-hand wall?"
  - "since there's a ladder on the left, keep close to the right side wall"
  - "right wall follow"
  - "keep the fridge close on your right side"
  - "pass the piano on your right, staying close to it"
  - "wrong side! hug the RIGHT wall, not the left"
  - "skim along the starboard wall"
  - "shoulder the right wall all the way"
  - "keep tight to whatever is on your right"
  - "rihgt side wall, stay close pls"
  - "copy, track right boundary closely, out"
  - "please to keep near right wall, thanks"
  - "keep the counter snug on your right as you go"
  - "ride the right edge of the corridor"
  - "no centering, stay glued to the right side"
  - "right-hand rule, keep that wall within arm's reach"
  - "keep the chairs tight on your right the whole way"
  - "hold close to the obstacles on your right"
  - "trace the right wall to the goal"
  - "you keep wandering off, get back against the right wall"
  - "rechts an der Wand bleiben, close to the right wall please"
  - "cozy up to the right-hand wall"
  outside_2:
  - "Keep close to the right wall."
  - "Hug the right side on the way there."
  - "Stay next to the wall on your right."
  - "Please follow the right-hand wall to the goal."
  - "Right wall follow, copy?"
  - "hug the rihgt wall"
  - "No no, not the left — stay on the right wall."
  - "There's a spill on the left, so keep tight to the obstacles on your right."
  - "Run along the bookcases on your right."
  - "Don't stay in the middle, hug the right-hand side."
  - "Quédate pegado a la pared derecha."
  - "Rechts an der Wand entlang, bitte."
  - "Follow the row of lockers on your right, nice and close."
  - "Ride the right wall until you hit the goal."
  - "Could you keep near the wall to your right, please?"
  - "Stick to whatever's on your right side."
  - "Trace the right edge of the room, close to the wall."
  - "Keep your starboard side close to the wall."
  - "I want the side sensor to log the right wall, so stay close alongside it."
  - "right wall hugging mode"
  - "Lean on the right wall — close as you can without touching."
  - "Hold tight to the right side obstacles until the goal."
  - "Keep the right wall at your shoulder the whole way."
  - "beech mein nahi, right wall ke saath saath chalo"
  - "Longe le mur de droite jusqu'au bout."
  outside_3:
  - "keep to the right side of the room"
  - "magenta mode"
  - "the pink one, the magenta"
  - "right wall follow pls"
  - "don't go left, stick to the right wall"
  - "keep the wall on your right hand side"
  - "rite side, close to the wall"
  - "go along the right by the fridge"
  - "stay close to the stuff on your right"
  - "ride the right wall to the goal"
  - "right side, tight"
  - "hug rihgt"
  - "Please have it fly close to the wall on the right."
  - "follow the right edge of the room past the piano"
  - "keep near the right boundary"
  - "stay next to the right wall, not out in the middle"
  - "hugging the right side pls"
  - "right lane, close to the cabinets"
  - "keep right like you're driving in the US, right up against the edge"
  - "skim the obstacles on your right side"
  - "keep close to the right, near the desk"
  - "stick to the right-hand wall the whole way"
  - "r wall hug"
  - "drift over to the right and stay close to the wall there"
  - "I want it to keep the chairs close on its right as it goes"
  - "right side route please, not the left"
  - "keep right the whole way to the goal, near the wall"
  - "go down the right hand side of the room by the radiator"
  - "stay tight on the right"
  - "Drone, follow the right wall to the goal."
  - "brush along the right side of the room"
  outside_4:
  - "Starboard wall, follow it."
  - "Stay close to the right side of the room."
  - "Keep obstacles on your right and fly near them."
  - "Right-hand wall following to the goal."
  - "Last run went left; flip it and hug the right."
  - "Offset the trajectory to the right, tight to the wall."
  - "Not the left wall this time, the right one."
  - "Stay near the windows on your right the whole way."
  - "Keep the right wall within arm's reach."
  - "Bias the lateral setpoint to starboard and track the wall."
  - "Cling to the right side."
  - "Right side, close."
  - "Keep right, like driving in the US, but right at the edge."
  - "Follow the right-hand edge of the free space."
  - "Skirt along the right wall past the printer."
  - "Minimize distance to right-side obstacles in the ego frame."
  - "Take the magenta one."
  - "Don't stay in the center, keep tight to the right."
  - "Trace the boundary on your right all the way to the goal."
  - "Go along the right side of the room by the shelves."
  - "Right wall hugging pls"
  - "Drift right and stay glued to the wall."
  - "Starboard side, tight to the cabinets."
  - "Keep the table on your right and stay close to it."
  - "Follow the right-hand rule."
  - "The path should track the right wall, not the middle."
  - "Stay right, near the wall, the whole way."
  - "Hug rigth"
  - "Clearance on the starboard side should be minimal, keep that wall close."
high_fly:
  terse:
    - fly high
    - climb
    - go up
  polite:
    - could you please fly up near the ceiling
    - please gain some altitude, thanks
    - would you mind going over everything rather than around
  radio:
    - drone, climb and maintain high altitude, over
    - request altitude, pass overhead, out
    - copy, go high, cross over the obstacles
  rambling:
    - instead of weaving around all the furniture I think it's easier if you just go up a bit and pass over the top of it all
    - the floor is cluttered with stuff so how about you rise up toward the ceiling and fly over everything to the end
    - there are chairs and boxes everywhere down there, so get some height and cruise above them
  typo:
    - fly hihger
    - go over the obstalces
    - clim up high
  negation:
    - don't fly low
    - don't go around things, go over them
    - no weaving between the furniture, just go above it
  object:
    - fly over the table
    - hop over the moving boxes
    - pass above the desks
  named:
    - high fly mode
    - take the cyan path
  synonym:
    - increase your elevation
    - stay near the top of the room
  outside:
  - "go up near the ceiling"
  - "go over the obstacles, not around them"
  - "since the floor is full of boxes, stay up high near the ceiling"
  - "climb and cruise just below the ceiling"
  - "take the high road, literally"
  - "hop over the table instead of going around it"
  - "skim the ceiling to the goal"
  - "fly hihg over everything"
  - "gain altitude and overfly the furniture, out"
  - "would you please stay up top, close to the ceiling?"
  - "no no, not around the bed, go OVER it"
  - "keep high, the kids are playing down there"
  - "top of the room please, above the shelves"
  - "clear the cubicles from above"
  - "stay up in the rafters"
  - "don't weave through the chairs, just go up and over"
  - "fly at ceiling height"
  - "altitude up, go above the clutter"
  - "please fly more up, near to the roof"
  - "soar over the crates to the target"
  - "keep your head near the ceiling the whole way"
  - "overhead route, above the furniture"
  - "why are you so low? get up by the ceiling"
  outside_2:
  - "Fly high, near the ceiling."
  - "Go over the obstacles instead of around them."
  - "Climb up and stay close to the ceiling."
  - "Take the high route over the furniture."
  - "Altitude up, ceiling level, over."
  - "Please go up top and cruise over the boxes."
  - "The floor is cluttered with chairs, so stay up near the ceiling."
  - "Don't weave between the tables, just go over them."
  - "Hop over the couch rather than going around it."
  - "Stay up high the whole way to the goal."
  - "Vuela alto, cerca del techo."
  - "Vole en hauteur, près du plafond."
  - "Skim the ceiling to get there."
  - "Get above the shelving and stay up there."
  - "Wrong, you're too low. Go back up near the ceiling and fly over stuff."
  - "Keep max altitude indoors, just under the ceiling."
  - "Rise above the clutter and head to the goal."
  - "There are kids playing on the floor, so please fly up high over them."
  - "High fly mode please."
  - "Go over the top of the cubicles."
  - "Stay in the upper part of the room near the ceiling lights."
  - "Clear the tall cabinets by flying over them."
  - "upar upar se jao, ceiling ke paas"
  - "Cruise along just below the ceiling, over all the obstacles."
  outside_3:
  - "go over the furniture"
  - "climb up near the ceiling"
  - "cyan mode"
  - "take the cyan one"
  - "altitude up, clear everything"
  - "don't fly low, go up high over the couch"
  - "fly over the table not around it"
  - "hi fly"
  - "go up top"
  - "skim the ceiling"
  - "get some altitude and pass over the obstacles"
  - "Could it fly up high, above all the chairs?"
  - "high route pls"
  - "over the top of everything"
  - "stay up near the ceiling the whole way"
  - "gain height, then go to the goal"
  - "fly above the bookshelf"
  - "way up high so the dog can't reach it"
  - "hop over the sofa"
  - "not underneath anything, go over it all"
  - "clmb and go over the boxes"
  - "high as you can without hitting the ceiling"
  - "stay above the clutter on the floor"
  - "keep it elevated the whole flight"
  - "up and over"
  - "go high above the furniture, dont weave between it"
  - "fly up by the ceiling and over to the goal"
  - "top altitude route, over the desks"
  - "rise above the obstacles"
  - "I want it up in the air near the roof, not down by the table"
  - "go overhead to the goal"
  - "bird mode, up high"
  outside_4:
  - "Climb to near the ceiling and go over everything."
  - "Pass over the furniture."
  - "Increase the altitude setpoint to max and transit."
  - "Go over the table, not around it."
  - "Fly above the obstacles."
  - "Stay near the ceiling the whole way."
  - "Max AGL, then head to the goal."
  - "Last run went around the couch; just go over it."
  - "Don't weave between chairs, climb over them."
  - "hi altitude pls"
  - "Gain height and cruise above the clutter."
  - "Fly at ceiling height minus half a meter."
  - "Use the vertical dimension — go over the boxes."
  - "Altitude up, over the desks."
  - "Up high, over everything."
  - "Clear the shelves from above."
  - "Top of the room, above the furniture line."
  - "Raise the cruise altitude so you overfly the obstacles."
  - "Skip the ground clutter, fly over it."
  - "Go high over the sofa to the goal."
  - "Climb first, then fly to the goal near the ceiling."
  - "Not around the obstacles — above them."
  - "Hop over the table."
  - "Overfly the workbench."
  - "Z up. Way up. Then go."
  - "Fly up near the ceilng"
  - "Prefer altitude over lateral avoidance."
  - "Stay above two meters the whole time."
  - "The lateral detours last run were silly; there's plenty of headroom, so just gain altitude and pass over the chairs."
aggressive:
  terse:
    - faster
    - full throttle
    - max speed
  polite:
    - could you please hurry, we're short on time
    - please fly as quickly as you can, thank you
    - would you mind speeding up a lot
  radio:
    - drone, expedite to target, over
    - time critical, go fast, out
    - copy, best speed to the goal
  rambling:
    - we're really running late here so forget about being gentle and just get over there as fast as you possibly can
    - look I know the room is tight but time matters more right now, so push it and fly quick
    - honestly the clock is ticking, so whatever you do, just be quick about it and zip to the end
  typo:
    - go fsat
    - hurry up plese
    - fly quikly
  negation:
    - don't be slow
    - no dawdling
    - don't waste any time
  object:
    - race past the chairs to the end
    - zip past the desks quickly
    - dash past the sofa
  named:
    - aggressive mode
    - the red line
  synonym:
    - go at top velocity
    - minimize the flight time
  outside:
  - "full speed to the goal"
  - "we're out of time, fly max speed, I don't care about risk"
  - "pedal to the metal"
  - "step on it, risk is fine"
  - "minimum time, go go go"
  - "could you please get there as quickly as you can?"
  - "fastr pls, hurry"
  - "expedite, max velocity to target, out"
  - "stop dawdling and gun it"
  - "we're late for the demo, rush to the goal at top speed"
  - "hell for leather to the goal"
  - "don't be so careful, just send it"
  - "put the hammer down"
  - "I want the fastest time, cut it close if you have to"
  - "pronto, fastest you can"
  - "rapido rapido, go fast to goal"
  - "make haste, forget caution"
  - "tear through the room, speed is everything"
  - "like a bat out of hell, go"
  - "ludicrous speed, now"
  - "faster please, this is way too slow"
  outside_2:
  - "As fast as possible, please."
  - "Get there in the least time, I accept the risk."
  - "Hurry, max speed, don't worry about clearance."
  - "fastst route, go go go"
  - "We're on the clock, fly aggressively and get there ASAP."
  - "Speed over safety this time."
  - "Minimum time route, risk accepted, over."
  - "Stop being so careful, just rush to the goal."
  - "Ve lo más rápido posible, no importa el riesgo."
  - "So schnell wie möglich zum Ziel!"
  - "Push it to the limit and get there quick."
  - "Race to the target, cut corners if you have to."
  - "Go like a bat out of hell."
  - "Put the pedal to the metal."
  - "Too slow! Speed it up and take whatever line is quickest."
  - "Aggressive mode, now."
  - "Don't play it safe, just be fast."
  - "The demo is in two minutes, so fly fast and take some risks."
  - "Zip across to the goal as quick as you can, tight gaps are fine."
  - "jaldi jaldi, full speed chalo"
  - "I need you there yesterday, go flat out."
  - "Let her rip, fastest possible time."
  outside_3:
  - "full send"
  - "red mode"
  - "take the red one"
  - "don't be careful, just go fast"
  - "rush to the goal"
  - "speed run it"
  - "fastr!!"
  - "I'm in a hurry, get there quick"
  - "tight margins are fine, just be fast"
  - "zoom zoom"
  - "go go go, as fast as you can"
  - "race mode"
  - "no time, hurry!"
  - "Could you make it go really fast, please?"
  - "fastest flight possible, cut it close to the table if you have to"
  - "rip it"
  - "gotta go fast"
  - "speed over safety"
  - "sprint to the goal"
  - "top speed, don't slow down for the chairs"
  - "send it hard, like a race quad"
  - "not slow, fast"
  - "blast through to the goal"
  - "as quick as possible, I don't care if it gets close to stuff"
  - "hury up plz"
  outside_4:
  - "Max velocity, go."
  - "Fastest possible trajectory, tight margins are fine."
  - "Rush it."
  - "Minimum time, crank the velocity limits."
  - "Last run was way too slow. Floor it."
  - "We're short on battery, get there as fast as you can."
  - "Don't dawdle, go go go."
  - "Cut corners if it saves time."
  - "Time-optimal trajectory, shrink the clearance."
  - "fastst mode"
  - "Speed is all I care about."
  - "Aggressive flight, max accel."
  - "Not slow this time, fast as possible."
  - "Race to the goal, skim past the chairs if you need to."
  - "Bump max velocity and acceleration to the limit and go."
  - "Quick! Get to the goal now."
  - "Push it, lower the safety margin."
  - "Haul it to the goal."
  - "As quick as you can."
  - "Fly fast, it's fine to get close to the table."
  - "Zoom."
  - "Speed run. Minimize time, not distance."
  - "Hurry up, we only have the room for five more minutes."
  - "No need to be careful, just be fast."
  - "Top speed, tight clearances ok."
  - "Go fast, like realy fast"
none:
  off_topic:
    - what's the weather like outside
    - take a picture of the room
    - how much battery do we have left
    - tell me a joke
    - is anyone in the kitchen
    - record a video
    - play some music
    - follow that person
    - count the chairs
    - how far is the goal
    - switch off the camera
    - hello
    - what mode are you in
  not_a_route:
    - land right here
    - hold your position
    - go back to where you started
    - turn around and face me
    - spin in a circle
  gibberish:
    - asdf jkl
    - banana pancake
  outside:
  - "come back to me"
  - "go grab the keys from the kitchen"
  - "tilt the camera down"
  - "banana purple sideways"
  - "hold position, out"
  - "abort mission"
  - "can you play some music"
  - "pause for a sec"
  - "scan the room and make a map"
  - "follow me"
  - "ok wait wait, freeze"
  outside_2:
  - "Hover here for a second."
  - "Take a picture of the whiteboard."
  - "Hello drone, how are you?"
  - "Turn on the LED lights."
  - "Where are you right now?"
  - "Pick up the package from the mail room."
  - "Can you check if the window in the office is open?"
  - "How long have we been flying?"
  - "Zoom the camera in."
  - "Aterriza, por favor."
  - "Spin around in a circle."
  - "Pause mission."
  - "Switch to night vision."
  - "Drone, hold position, over."
  - "Bring me the keys from the kitchen table."
  - "Hey, before we do anything else, can you just hold still for a minute while I recalibrate the controller and fiddle with the app settings?"
  outside_3:
  - "spin around"
  - "go home"
  - "bring me the remote"
  - "asdfgh"
  - "hold position"
  - "turn around"
  - "thanks drone"
  - "can you take a selfie of us"
  - "don't move yet, just hover"
  - "is it charging?"
  - "lol"
  - "grab my keys from the kitchen"
  - "how do I turn this thing on, dear?"
  - "pause"
  - "blink your LEDs"
  - "good morning"
  - "what's the weather like"
  - "emergency stop now"
  - "zoom in the camera"
  outside_4:
  - "Hover in place."
  - "Spin 360."
  - "Return home."
  - "Go get my keys from the desk."
  - "Hi there."
  - "What's your current altitude?"
  - "How did the last run go?"
  - "Abort and land now."
  - "Yaw 90 degrees clockwise."
  - "Loiter here for a minute."
  - "Can you bring me the screwdriver from the bench?"
  - "Print the current waypoint list."
  - "What's the clearance margin set to right now?"
  - "Switch off the headlight."
  - "Emergency stop!"
  - "RTL."
  - "Log the IMU data to a file."
  - "Is the lidar working?"
  - "lol that was close"
  - "Disarm the motors."
  - "Take off and hold at one meter."
