# LEARN instructions: the offline selector's reference phrasings and lexicon may be tuned on these
# (the held-out part, heldout.yaml, never). Same layout and styles as heldout.yaml; the "paraphrase"
# lines are the project's earlier paraphrase set (benchmarks/paraphrases.yaml), which the earlier
# selector was tuned on, so they belong here.
# "tie" lines ask for two modes; their label is what the documented tie rule gives (route words before
# manner words, then the word said first).
# "outside" lines (210, less six the held-out part already had) were written blind by a writer who had read neither the selector nor these files,
# scored (189/210 = 90 % on 2026-12-15), then tuned on: so they belong here now, not in the held-out part.
# "outside_2" lines (175), blind too, by another writer after the first round of tuning: 164/175 = 93.7 %
# before the second round was tuned on them.
# "outside_3" lines (175), a third blind writer's (double negatives, context first, other languages mixed
# in): 158/175 = 90.3 % before the third round was tuned on them.
# "outside_4" lines (175), a fourth writer's, everyday operators' wording: 167/175 = 95.4 % before the fourth
# round was tuned on them.
shortest:
  terse:
  - go direct
  - shortest route
  - straight there
  polite:
  - please take the shortest path to the goal
  - could you go straight to the target, thanks
  - would you fly the most efficient route please
  radio:
  - drone, direct to goal, over
  - proceed straight to target, out
  - copy, shortest route, execute
  rambling:
  - I don't need anything special, just fly over to the goal the normal way without going out of your way
  - let's keep it simple and take the most obvious line straight down to the end of the room
  - okay, so just go from here to there by the shortest way you can, that's all I need
  typo:
  - shotest path
  - go streight to the target
  - diret route plz
  negation:
  - no detours
  - don't go out of your way
  - don't take the long way round
  object:
  - fly straight past the chairs to the end
  - head straight for the far wall
  - go directly toward the cabinet
  named:
  - shortest
  - the blue line please
  synonym:
  - minimum path length
  - least distance to the goal
  paraphrase:
  - fly to the goal
  - take the quickest route to the target
  - head straight for the goal
  - go directly to the destination
  - just fly there the normal way
  - shortest way, please
  - get to the end point efficiently
  - no detours, straight to the goal
  - fly efficiently
  - beeline to the target
  - follow the most efficient path
  - take the direct line to the goal
  tie:
  - straight there, and fast
  - direct route, no need to rush
  outside:
  - "take the shortest route to the goal"
  - "direct path please"
  - "straight there, no detours"
  - "go the most direct way"
  - "shortest path"
  - "just fly straight to the target, nothing fancy"
  - "could you take the quickest-distance route to the destination?"
  - "minimum distance route"
  - "fly in a straight line to the goal"
  - "as the crow flies to the target"
  - "cut straight across the room to the goal"
  - "no need to hug any walls, just take the direct line"
  - "pls take shortst way"
  - "DIRECT ROUTE TO WAYPOINT"
  - "Drone, proceed direct to goal, out."
  - "I don't care about anything special, just get to the goal using the shortest path"
  - "regular route, the shortest one"
  - "go to the goal by the shortest possible path, don't make any detour around things you don't need to"
  - "please you go the short way to goal"
  - "normal mode, shortest distance"
  - "least distance, please"
  - "minimize path length"
  - "take the most efficient path in terms of distance"
  - "no detours, no wall following, no climbing, just the direct line"
  - "Can we just do the standard direct path this time?"
  - "straight line to the objective"
  - "fly the shortest distance to the goal point"
  - "go direct, skip the scenic route"
  - "quit wandering around and take the direct path to the target"
  - "dirct path to the goal thx"
  outside_2:
  - "Just take the direct route to the door, nothing fancy."
  - "Dock four to drone, straight line to the pallet rack, over."
  - "go straight to the couch pls"
  - "Please minimise path length to the goal waypoint."
  - "Compute the minimum-distance trajectory to the target and execute it."
  - "Drone, you go the short way to kitchen, yes?"
  - "I want the most direct path to the fridge, no detours."
  - "Don't climb up and don't follow any wall, just the direct line to the sofa."
  - "no wall hugging no detours just the shortest way thx"
  - "Fly the geodesic to the goal, no additional constraints."
  - "Take the shortest path to the desk by the window."
  - "The printer is right over there. Just go directly to it, shortest way you can."
  - "Would you go by the shortest route to the armchair, please, dear?"
  - "take the shorted rout to the lab bench"
  - "Kindly do the needful and go directly to the conference table, shortest way only."
  - "Bitte fly the direct way to the shelf, not around the room."
  - "Por favor, go to the door by the more short way."
  - "You go shortest road to the boxes, okay."
  - "No scenic route, no wall following, just the least distance to the exit."
  - "Forget the special route from before, just the plain direct way now."
  - "Make a beeline for the crates, minimum distance."
  - "Optimise for distance only, no preference on altitude or wall side."
  - "Stop following the wall and go back to the normal direct route."
  - "the chairs are in the way but just find the shortest way around them to the whiteboard"
  - "mister drone go the shortest way to my toy box"
  outside_3:
  - "Just take the most direct route to the charging dock, nothing fancy."
  - "Straight line to the nurses' station please, shortest path."
  - "Minimum distance to the loading bay."
  - "Route: direct. Destination: the far end of the gallery."
  - "Whatever path is shortest to the back door, take that one."
  - "Honestly I don't care how it looks, just get over to the kitchen by the shortest way."
  - "Could you head to the exit along the shortest possible path?"
  - "Make a beeline for greenhouse row 4."
  - "No detours, no sightseeing, just the direct path to the goal."
  - "shortest rout pls to teh garage door"
  - "Please to go the most short way to the reception."
  - "Plot the least-distance path to waypoint bravo and fly it normally."
  - "Just the plain direct route to the office door, like you normally would."
  - "so I need you to go to the printer room and there's no trick to it just take the shortest way there and that's it thanks"
  - "Normal mode, shortest path to the car."
  - "Fewest metres possible to the east exit, ok?"
  - "Don't go the long way around, just the direct line to the lobby."
  - "I'd like you to not take any route that isn't the shortest one."
  - "To the piano, direct path, nothing special needed."
  - "Shortest path to the kids' bedroom, please, that's all I need."
  - "Le plus court chemin, to the bathroom door, please."
  - "Go to kitchen by shortest road, without extra turns."
  - "Which way is shortest to the gym doors? Take that one."
  - "Minimise the distance travelled to the storage room, standard flight otherwise."
  - "Direct-to the supply closet, shortest track, no special profile."
  outside_4:
  - "take the shortest route to the kitchen"
  - "go straight to the loading dock"
  - "direct path to the exit please"
  - "just head to the reception desk the normal way"
  - "could you fly the shortest way to room 204?"
  - "minimum distance to the charging pad"
  - "don't bother climbing, just go straight there"
  - "no need to follow the wall, take the direct line to the stairs"
  - "shortest path, nothing fancy"
  - "straight line to the back office"
  - "pls go direct to the server room door"
  - "battery is fine and nobody is around, so just take the most direct route to the gym"
  - "route direct, target loading bay 3, over"
  - "take whichever route is shortest in metres to the library stacks"
  - "shortst way to the boiler room thx"
  - "head directly to the front desk, normal speed"
  - "please go by the most direct route to the lobby elevators"
  - "cut across to the other end of the corridor the direct way"
  - "drone, shortest route to the break room"
  - "plain direct route to the tack room please"
  - "go to rack row C by the shortest path"
  - "i want least distance route to meeting room, please do"
  - "forget the wall-hugging, just take the straight path to the printer"
  - "direkt way to the cafeteria, shortest one please"
  - "take the minimum-distance path to the basement stairs, no detours"
safe_center:
  terse:
  - stay centred
  - careful
  - play safe
  polite:
  - please fly carefully and keep away from things
  - could you stay in the middle of the free space, thanks
  - would you give every obstacle a wide berth please
  radio:
  - drone, maintain clearance from all obstacles, over
  - keep maximum separation, out
  - copy, safe route, centre of room
  rambling:
  - I'd really like to avoid any close calls, so just keep yourself as far away from all the furniture as possible
  - we've got plenty of time, so there's no rush, just take the route that keeps the most distance from everything
  - honestly the main thing is not to hit anything, so stay in the open space in the middle
  typo:
  - fly carefuly
  - keep cleer of the obstacles
  - stay in the midle
  negation:
  - don't go near the walls
  - don't brush against anything
  - no close calls please
  object:
  - stay far from the sofa and the boxes
  - keep well away from the table
  - give the pillar lots of room
  named:
  - safe center
  - the green path
  synonym:
  - maximum clearance from obstacles
  - keep a big safety margin
  paraphrase:
  - stay as far from the furniture as possible
  - play it safe
  - keep well clear of all obstacles
  - fly carefully through the middle of the room
  - maximise your distance to anything you could hit
  - stay centred, don't get near anything
  - give everything a wide berth
  - safety first, keep your distance
  - avoid getting close to the walls or objects
  - fly cautiously with lots of clearance
  - keep to the center of the open space
  - be gentle and stay away from stuff
  tie:
  - safely and quickly
  - keep well clear of the table, no hurry
  outside:
  - "be careful"
  - "fly slow and safe"
  - "stay in the middle of the room away from everything"
  - "keep maximum clearance from all obstacles"
  - "give the furniture a wide berth"
  - "gingerly make your way to the goal"
  - "cautious mode please"
  - "don't rush, stay away from the walls"
  - "keep to the center of the free space"
  - "there's a kid in the room, go slowly and keep far from everything"
  - "carefull pls, dont hit anything"
  - "SAFE MODE, CENTER PATH"
  - "Drone, proceed with caution, maximum standoff from obstacles."
  - "stay clear of the sofa and the table, leave lots of margin"
  - "take it easy and keep your distance from everything"
  - "middle of the corridor, away from both walls"
  - "Please fly very carefully; the shelves have glass things on them."
  - "go safe, not near walls, not near furniture"
  - "slow and steady, maximum distance from obstacles"
  - "avoid getting close to anything"
  - "please you fly in center, far from the things"
  - "play it safe this time"
  - "I'd rather you take your time and keep a healthy gap between you and the furniture"
  - "no risks, keep it centered"
  - "stay equidistant from the walls"
  - "fly cautiously, the plants are fragile"
  - "don't get close to the chairs or the desk, keep well away"
  - "keep to the safest path through the middle of the open space"
  - "easy does it, keep clear of everything"
  outside_2:
  - "Please be careful and stay away from everything."
  - "Keep to the middle of the room, as far from the walls as possible."
  - "Maximise standoff distance from all obstacles."
  - "Slow and steady, keep well clear of the racks, over."
  - "be careful dont bump into nothing"
  - "Drone, you go slowly, middle of room, not touch anything."
  - "Kindly maintain maximum clearance from the furniture."
  - "Vorsichtig please, stay in the center, far from walls."
  - "Con cuidado, please, stay in the middle, far from the plants."
  - "careful pls stay in the middle"
  - "There's a baby sleeping and glass everywhere. Be very careful and keep your distance from things."
  - "Don't get near the walls or the shelves, fly down the centre."
  - "Could you please be gentle and stay well away from my china cabinet and everything else?"
  - "fly in the middle like a careful little bee"
  - "Follow the medial axis of the free space, maximise clearance."
  - "I don't want you hugging any walls, stay centered and cautious."
  - "Stay in the center of the aisle, well clear of the pallets on both sides."
  - "be cautious period keep maximum distance from obstacles period"
  - "Take it easy, give the chairs and desks a wide berth."
  - "We had a crash last week. Play it safe this time, centre of the room."
  - "Keep equal distance from both walls and go carefully."
  - "safety first pls keep away from evrything"
  - "Cautious mode: biggest clearance possible from all furniture."
  - "Stay away from the expensive lab equipment, keep centred and careful."
  - "Not close anything, you go middle, safe safe."
  outside_3:
  - "Stay in the middle of the free space, away from everything."
  - "Be cautious and keep maximum clearance from the shelves."
  - "Fly down the centre of the corridor, keep away from both walls."
  - "Careful, the display cases are fragile, keep a wide berth from all of them."
  - "Could you stay well clear of everything, please?"
  - "Safety first: centre of the room, big margins."
  - "Don't go near anything, not the walls, not the racks."
  - "Like a leaf on still water, drift through the middle, touching nothing."
  - "lowkey just stay in the middle and don't get close to anything ok"
  - "Please, you fly in the centre, far from everything, carefully."
  - "stay in teh midle away from evrything"
  - "Maintain maximum separation from all obstacles, centreline of the hallway."
  - "The baby's asleep and the cat is wandering around, so be gentle and keep far from everything."
  - "There are patients everywhere, keep max distance from people and beds."
  - "I wouldn't mind at all if you didn't get close to anything, stay centred."
  - "Equidistant from the walls please, maximum clearance."
  - "Thread the middle between the pillars, far from each of them."
  - "The greenhouse glass is fragile, keep to the middle of the aisle with wide margins."
  - "Keep a safe distance from the piano and the sofa, middle of the room."
  - "Don't hug anything, don't rush, just stay centred and careful."
  - "The exhibits are priceless, so please be extra careful and keep away from all of them."
  - "Play it safe: widest gap, middle of the space."
  - "Stay dead centre between the racks, as far from both as possible."
  - "Could you keep as much room as possible around yourself the whole way?"
  - "it's a school gym full of kids running around and honestly I just want you to stay as far from everything and everyone as you can, dead centre of the space, super careful"
  outside_4:
  - "stay in the middle of the corridor"
  - "fly carefully and keep away from everything"
  - "maximum clearance from walls and obstacles please"
  - "there are kids around, so keep well away from everything and stay centred"
  - "stay centered between the shelves"
  - "be cautious, keep your distance from the walls"
  - "middle of the room, max clearance, over"
  - "please go slowly and keep as far from the furniture as possible"
  - "dont get close to anything, stay centerd"
  - "the glass cabinets are fragile, so give everything a wide berth"
  - "keep equal distance from both walls"
  - "play it safe, stay in the open space away from obstacles"
  - "you're too close to the racks, move to the centre of the aisle and keep away"
  - "stay away from walls please, middle way is best"
  - "don't hug anything, keep to the middle of the free space"
  - "safety first, maximum distance from all obstacles"
  - "give the sofas and tables plenty of room, stay in the middle"
  - "careful route, centre of the hallway"
  - "cautious mode, keep clear on all sides"
  - "ugh, you nearly hit the lamp, stay away from stuff and keep to the middle"
  - "fly down the centre of the aisle, well clear of the machines on both sides"
  - "keep the most space possible around you on the way to the lab"
  - "not too close to anything please, nice and centred"
  - "steer clear of the walls and everything else, centre line"
  - "could you stay right in the middle between the bookcases and keep well away from them?"
left_hug:
  terse:
  - hug the left
  - left wall
  - stay left
  polite:
  - please keep to the left side
  - could you follow the left wall, thanks
  - would you take the left route please
  radio:
  - drone, left side, over
  - port side, hug the wall, out
  - copy, left passage
  rambling:
  - I think the left side is the way to go here, so just stay near that wall all the way to the end
  - let's try going along the left this time, close to the wall, and see how it looks
  - stuff is piled up on the right, so basically keep over to the left the whole time
  typo:
  - keep lef
  - hug the left wal
  - stay on the lefft
  negation:
  - not right, left
  - don't take the right side
  - stay off the right
  object:
  - pass the boxes on the left
  - keep the sofa close on your left
  - go left of the table
  named:
  - left hug
  - yellow line
  synonym:
  - port side
  - left-hand side of the room
  paraphrase:
  - hug the left wall
  - stay on your left
  - keep left
  - go around on the left side
  - follow the wall on the left
  - take the left passage
  - pass everything on the left
  - fly close to the left side of the room
  - stick to the left
  - veer left and stay there
  - left side please
  - go by the left
  tie:
  - fast along the left wall
  - carefully, on the left side
  outside:
  - "hug the left wall"
  - "follow the left wall"
  - "keep close to the wall on your left"
  - "stay tight to the left side"
  - "portside wall follow"
  - "shadow the left wall all the way"
  - "keep the wall on your left and stay close to it"
  - "left wall following please"
  - "stick to the left"
  - "LEFT HUG"
  - "fly along the left hand wall"
  - "follow the walll on you left side"
  - "Drone, track the left wall to the goal."
  - "keep the obstacles close on your left as you go"
  - "pass the table keeping it close on your left"
  - "skirt the sofa with it just off your left side, nice and close"
  - "please follow wall at left side, close"
  - "stay near the left boundary of the room"
  - "keep your left side close to the shelves"
  - "go along the left wall, don't stray from it"
  - "avoid the right wall, hug the left one instead"
  - "ride the left wall"
  - "Could you keep yourself pressed up against the wall on your left the whole time?"
  - "keep left, close to the wall"
  - "trace the port side wall"
  - "left-side wall hugging mode"
  - "stay glued to the left"
  - "keep the kitchen counter close on your left as you pass it"
  - "i want the drone to hug the wall that is on its left"
  outside_2:
  - "Keep close to the left wall all the way to the exit."
  - "pls go lft wall thx"
  - "Follow the left wall to the storage room."
  - "Bias the trajectory toward the port side and hold minimal standoff from the left boundary."
  - "Dock two to drone, hug the wall on your left, over."
  - "The right side is full of boxes. Stay tight along the left wall."
  - "I don't want you anywhere near the right-hand wall, keep to the left one and stay close."
  - "Keep the shelves close on your left as you go."
  - "Drone, you stay near the left wall, is better."
  - "Bitte keep always the wall on the left side, close to it."
  - "Kindly follow the left-hand wall only, do not leave it."
  - "stay by the left wall like a little mouse"
  - "Left-wall following mode, please. Minimal lateral offset to the left side."
  - "Could you keep near the wall on your left side, please, dear?"
  - "Hug the left."
  - "follow the left wall comma stay close to it period"
  - "Keep your left side brushing along the wall past the sofa."
  - "Pegado a la pared izquierda, please, stay close to the left wall."
  - "Follow the left wall, along it you go, don't leave."
  - "Left-hand rule: wall on your left, keep it close."
  - "Track the left boundary of the room at close range."
  - "Go down the left side of the warehouse, right up against the racking."
  - "Keep the pallets tight on your left the whole way."
  - "The windows are on the right, so run along the left wall instead."
  - "I told you twice: LEFT wall. Stay glued to it."
  outside_3:
  - "Keep close to the left wall all the way down the corridor."
  - "Hug the left side."
  - "Stay tight to the shelving on your left."
  - "Could you stick to the left wall?"
  - "Hold the left boundary, minimal lateral separation on the port side."
  - "The right side has people standing, so keep yourself pressed to the left wall."
  - "Follow the left-hand wall like you're solving a maze."
  - "Ride along the racks on your left, shoulder to shoulder with them."
  - "Keep the piano and the sofa on your left and skim close by them."
  - "Left wall. Stay on it. Don't drift off it."
  - "yo just slide along the left wall fr"
  - "Please, you go near to the wall of left side, always."
  - "Trace the left edge of the room, hugging the benches as you go."
  - "hug the lefft wal pls, stay close to it"
  - "Be a shadow on the left-hand wall, clinging to it all the way."
  - "I don't want you to not be near the left wall, so stay on it."
  - "Keep your left side brushing past the display cases, as close as is safe."
  - "Wall-follow, left-hand rule."
  - "Could you keep the desks on your left and stay hard up against them?"
  - "Fly with the pillars close on your left side the whole way."
  - "Keep snug to the plant benches on your left as you go down the greenhouse row."
  - "Patients are lined up on the right of the corridor, go along the left wall."
  - "Left side, as close as you can get without touching."
  - "keep to the left wall, the LEFT, not the middle"
  - "Please, left wall side, close, keep going."
  outside_4:
  - "hug the left wall all the way to the exit"
  - "stay tight to the shelving on your left side"
  - "there's a crowd on the right, so keep to the left wall"
  - "please follow the left-hand wall to the stairwell"
  - "left wall, stay close, over"
  - "keep the bookcases close on your left"
  - "go past the sofa keeping it close on your left side"
  - "stay near the obstacles on your left as you go to the lab"
  - "huggg the left wall pls"
  - "keep the server racks close on your left"
  - "could you keep the left wall within arm's reach on the way to reception?"
  - "ride the left side of the corridor, right up against the lockers"
  - "you are getting too far from the left wall, get back near it"
  - "follow along the machines on your left, stay close to them"
  - "wall on left, keep tight, proceed to gate 4"
  - "the right side has wet paint, so skim along the left wall"
  - "please keep yourself close to left side wall, like almost touching"
  - "stick to the left-hand obstacles the whole way"
  - "go down the aisle hugging the stalls on your left"
  - "ugh, you drifted off the left wall again, hug it"
  - "don't drift to the middle, stay against the left wall"
  - "keep the windows close on your left side as you fly to the conference room"
  - "left-hand wall follow to the elevator bank"
right_hug:
  terse:
  - hug the right
  - the right side
  - stay right
  polite:
  - please keep to the right side
  - could you follow the right wall, thanks
  - would you take the right route please
  radio:
  - drone, right side, over
  - starboard side, hug the wall, out
  - copy, right passage
  rambling:
  - I think the right side is the way to go here, so just stay near that wall all the way to the end
  - let's try going along the right this time, close to the wall, and see how it looks
  - stuff is piled up on the left, so basically keep over to the right the whole time
  typo:
  - keep rigt
  - hug the rite wall
  - stay on the riht
  negation:
  - not left, right
  - don't take the left side
  - avoid the left
  object:
  - pass the boxes on the right
  - keep the TV stand close on your right
  - go right of the table
  named:
  - right hug
  - magenta line
  synonym:
  - starboard side
  - right-hand side of the room
  paraphrase:
  - hug the right wall
  - stay on your right
  - keep right
  - go around on the right side
  - follow the wall on the right
  - take the right passage
  - pass everything on the right
  - fly close to the right side of the room
  - stick to the right
  - veer right and stay there
  - right side please
  - go by the right
  tie:
  - hurry, but keep right
  - stay on the right and be careful
  outside:
  - "hug the right wall"
  - "follow the right wall"
  - "keep close to the wall on your right"
  - "starboard wall follow"
  - "stay tight on the right side"
  - "shadow the right wall"
  - "keep the wall to your right and stay near it"
  - "right wall following please"
  - "stick to the right"
  - "RIGHT HUG"
  - "hug right"
  - "fly along the right-hand wall"
  - "folow the wal on the rigth"
  - "Drone, track the right wall to the goal."
  - "keep obstacles close on your right as you fly"
  - "pass the desk keeping it close on your right"
  - "go around the boxes with them just off your right side, nice and close"
  - "please follow wall at right side, near"
  - "stay near the right boundary of the room"
  - "keep your right side close to the shelves"
  - "don't drift away from the right wall"
  - "stay away from the left wall and hug the right one"
  - "ride the right wall"
  - "I'd like you to keep tight against the wall on your right the entire way"
  - "keep right, close to the wall"
  - "trace the starboard side wall"
  - "right side wall hugging mode"
  - "stay glued to the right"
  - "keep the plants close on your right as you go by"
  - "follow the right edge, tight"
  outside_2:
  - "Keep close to the right wall on the way to the kitchen."
  - "The left side is cluttered with chairs. Hug the right wall."
  - "Stay away from the left wall completely, keep tight to the right one."
  - "Bias the trajectory toward the starboard side, minimal offset from the right boundary."
  - "rite wall pls stay close"
  - "Forklift bay to drone, follow the right wall, copy?"
  - "Keep the bookshelves right next to you on your right side."
  - "stay next to the right wall like a train on its tracks"
  - "Drone, please you go with right wall, near near."
  - "Kindly hug the right-hand wall till the pantry."
  - "Immer an der rechten Wand, please, keep close on the right."
  - "Right-wall following. Hold a small lateral offset to the starboard wall."
  - "Could you stay by the wall on your right side, please, young drone?"
  - "follow the write wall please stay close to it"
  - "Right-hand rule, keep the wall on your right and stay close to it."
  - "Go along the right side of the office, tight against the cubicle partitions."
  - "Keep the crates tight on your right the whole way."
  - "Skim along the right wall to the loading door."
  - "I said RIGHT wall. Stay on it."
  - "por favor stay pegado to the right wall"
  - "hug r wall k thx"
  - "Trace the right boundary of the room at close range."
  - "The fridge is along the right wall, so just follow that wall closely."
  - "Don't follow the left wall anymore, switch to the right wall."
  - "Keep your right side near the wall as you pass the whiteboard."
  outside_3:
  - "Keep close to the right wall down the hallway."
  - "Hug the right side please."
  - "Could you stick to the right wall?"
  - "Hold the right boundary, minimal separation on the starboard side."
  - "There's a cleaning cart and people on the left, so hug the right wall instead."
  - "Stay tight against the racks on your right."
  - "Right-hand rule, follow the wall."
  - "Keep the car on your right and skim close along it."
  - "ngl just scrape along the right wall, keep it close"
  - "You go along the wall of right side, very near, please."
  - "Trace the right edge of the gym, close to the benches there."
  - "hug the rite wall, stay close to it"
  - "As a river keeps its bank, keep near the right wall."
  - "It's not that I don't want you on the right wall; I do, stay pressed to it."
  - "Keep your right side brushing past the bookshelves, close."
  - "Fly with the pillars close on your right the whole way."
  - "Keep snug to the seedling tables on your right."
  - "The visitors are all on the left side of the hall, so keep tight to the right wall."
  - "Right side, as close as you can without touching it."
  - "right wall. stay on it. no drifting to the middle."
  - "Could you keep the filing cabinets on your right and stay close to them?"
  - "Boxes on your right, stay glued to them all the way."
  - "so the left side of the warehouse is where the forklifts are going and I really need you over on the other side basically up close to the right-hand racks the whole time okay"
  - "Please, right wall, close, keep going."
  - "Would you mind following the right-hand wall closely to the exit?"
  outside_4:
  - "hug the right wall to the kitchen"
  - "keep the server racks close on your right"
  - "kids are playing on the left, so stay tight against the right wall"
  - "please follow the right-hand wall down to the fire exit"
  - "right wall, close, over"
  - "stay right next to the filing cabinets on your right"
  - "rite wall hug plz"
  - "skim the right side of the hallway, close to the doors"
  - "keep the pallets on your right really close as you go"
  - "could you stay as near as you can to the right-hand wall on the way to the gym?"
  - "you keep floating away from the right wall, stay on it"
  - "follow the obstacles on your right side all the way along"
  - "right side wall following to the stairs"
  - "go past the reception couch keeping it tight on your right"
  - "the left lane is for forklifts, so keep hard against the right wall"
  - "please stay very close right side wall, not leave it"
  - "stick to the shelves on your right the whole way to aisle 9"
  - "don't wander to the centre, keep hugging the right wall"
  - "hug the stalls on the right as you go down the barn aisle"
  - "keep the right wall within a hand's width"
  - "ugh, stop drifting off the right wall and hug it"
  - "wall on right, stay tight, proceed to lab 2"
  - "follow along the lockers on your right, nice and close"
high_fly:
  terse:
  - go high
  - climb up
  - up high
  polite:
  - please fly higher up
  - could you climb up near the ceiling, thanks
  - would you go over the obstacles please
  radio:
  - drone, climb, over
  - gain altitude and hold, out
  - copy, high route
  rambling:
  - I think it's easier if you just go up high and pass over everything instead of going around
  - there's a lot of clutter on the floor so get up near the ceiling and fly over it
  - you can go over most of this furniture, so just climb and cruise above it
  typo:
  - fly hiher
  - climb hgih
  - go ovr the boxes
  negation:
  - don't stay low
  - don't go around, go over
  - no flying near the floor
  object:
  - fly over the sofa
  - go above the chairs
  - pass over the cabinet
  named:
  - high fly
  - cyan line
  synonym:
  - gain elevation
  - fly near the ceiling
  paraphrase:
  - fly higher
  - go over the boxes
  - climb up and fly over everything
  - stay high near the ceiling
  - gain some altitude
  - fly above the furniture
  - pass over the obstacles instead of around them
  - go up high
  - take the high road over the clutter
  - increase your height and keep it
  - soar over the table
  - overfly the obstacles
  tie:
  - go over everything quickly
  - climb high, safely
  outside:
  - "go up near the ceiling and fly over the furniture"
  - "gain altitude and pass over the obstacles"
  - "climb and cruise just under the ceiling"
  - "skim the ceiling on the way to the goal"
  - "fly over the sofa and the table instead of going around them"
  - "stay up top, above everything"
  - "increase elevation, go over the boxes"
  - "high altitude route please"
  - "CLIMB AND GO OVER THE SHELVES"
  - "take the high road, literally, up by the ceiling"
  - "don't fly low, keep way up above the furniture"
  - "fly hihg over the stuff"
  - "Could you please fly up near the ceiling so you clear all the chairs?"
  - "Drone, ascend to ceiling height and proceed to goal."
  - "go over the top of the obstacles, not around them"
  - "I want you to stay as high as you can, right below the ceiling, the floor is cluttered with boxes"
  - "please go more high, over the furnitures"
  - "hop over the kitchen counter and keep high"
  - "max altitude"
  - "elevate and overfly the desk"
  - "fly at the top of the room"
  - "stay close to the ceiling"
  - "rise above the clutter"
  - "go high so the plants don't get in the way"
  - "take an overhead route above the table"
  - "keep your altitude high the whole way"
  - "up and over everything please"
  - "fly over everyting, near the roof"
  - "Ceiling-level flight to the waypoint, copy?"
  outside_2:
  - "Fly high, near the ceiling, over all the furniture."
  - "Climb up and pass over the crates instead of going around them."
  - "Raise the cruise altitude to just below the ceiling."
  - "Tower to drone, go up top over the racks, over."
  - "fly up high over the sofa like a bird!"
  - "Drone, you fly up, near the roof, above everything."
  - "Kindly take the high route over the desks, close to the ceiling."
  - "Bitte fly over the tables, high up, not between them."
  - "fly hi over evrything pls"
  - "Increase altitude and transit above the obstacle field."
  - "The floor is covered in toys. Go up high and fly over them."
  - "Don't weave between the chairs, just go over them up high."
  - "Go up near the ceiling tiles and stay up there until the door."
  - "Could you fly up higher, above the plants, dear?"
  - "Vuela alto please, over the boxes, near the ceiling."
  - "fly over the top comma near the ceiling period"
  - "Take the overhead route, above the pallets."
  - "Hug the ceiling."
  - "Maximise altitude within ceiling clearance limits for this leg."
  - "Up and over the shelving units, please."
  - "The lab benches have equipment on them; cruise above head height instead of weaving through."
  - "fly high high, up near the light, over table"
  - "Why are you so low? Get up near the ceiling and over the furniture."
  - "fly ovr the desks not around them"
  - "Use the vertical space: climb and pass above the printer and the filing cabinets."
  outside_3:
  - "Fly high, near the ceiling, over everything."
  - "Maintain flight level near the ceiling."
  - "Go above the display cases."
  - "Stay higher than the shelves the whole way."
  - "Climb up and cruise over the furniture."
  - "Could you go over the top of the boxes instead of around them?"
  - "Kids are playing on the floor, so keep up by the ceiling."
  - "Soar like a swallow beneath the rafters, high above it all."
  - "go up top bro, skim the ceiling"
  - "Please, you fly in the high, near to the roof."
  - "fly hi over teh tables near the celing"
  - "Take the overhead route, above the racks."
  - "Climb to ceiling altitude and hold it until the destination."
  - "Don't stay low; get up above the sofa and the bed."
  - "Over the top of the piano, not around it."
  - "Cruise above the plant canopy, up near the glass roof."
  - "There's no reason not to fly high, so go up near the ceiling."
  - "Ascend and pass over the car, stay high."
  - "Could you fly well above head height, close to the ceiling, the whole trip?"
  - "Gain altitude and overfly the benches."
  - "Stay up by the lights, over the chairs."
  - "the floor is packed with boxes and people and stuff so what I'd like is for you to go up and just kind of float across near the ceiling over all of it"
  - "Top altitude, over the desks."
  - "Hop over everything at ceiling height."
  - "Fly higher than before, up under the ceiling."
  outside_4:
  - "fly high over the obstacles"
  - "go up near the ceiling and head to the exit"
  - "fly over the bookcases to the reading room"
  - "climb up and pass over the desks"
  - "stay up by the ceiling the whole way"
  - "the floor is full of boxes, so go over them near the ceiling"
  - "altitude high, over the racks, proceed"
  - "could you fly up high, above the furniture, to the stage?"
  - "fly hihg pls, over everything"
  - "go over the top of the shelving units"
  - "take it up to ceiling height and cruise over the machines"
  - "don't weave through the chairs, just go over them up high"
  - "up high, skim the ceiling"
  - "there are people on the floor, so fly up near the roof over their heads"
  - "climb and fly over the hay bales"
  - "please go up close to the ceiling and over the cubicles"
  - "fly above all obstacles, near top of room please"
  - "ugh, stop dodging everything on the floor, just go up and over"
  - "stay high and pass over the pallets"
  - "go above the partitions, up by the ceiling lights"
  - "rise up and fly over the lobby sofas to the lifts"
  - "keep your altitude near the ceiling until the stairwell"
  - "over the top, high route"
  - "fly over the server racks, high up"
  - "hold high altitude, just under the ceiling, to the gym door"
aggressive:
  terse:
  - hurry
  - fast
  - quick
  polite:
  - please hurry up a bit
  - could you fly faster, thanks
  - would you go as fast as possible please
  radio:
  - drone, max speed to target, over
  - expedite, out
  - copy, full speed
  rambling:
  - we don't have much time so just get there as fast as you can, don't worry about being gentle
  - I need you at the end of the room right now, so speed it up as much as you can
  - time is really short, so push hard and get to the goal quickly
  typo:
  - fly fater
  - hury up
  - go quik
  negation:
  - don't dawdle
  - no time to waste
  - don't slow down
  object:
  - race past the table
  - zoom past the boxes
  - rush past the chairs
  named:
  - aggressive
  - red line
  synonym:
  - top speed
  - shortest flight time
  paraphrase:
  - go as fast as possible
  - hurry up
  - full speed ahead
  - get there quickly
  - move fast, we are in a rush
  - fly at top speed
  - race to the finish
  - be quick about it
  - speed it up
  - as fast as you can, margins can be tight
  - zoom to the goal
  - rapid flight to the target, don't dawdle
  tie:
  - fast, straight to the goal
  - quickly and carefully
  outside:
  - "go fast"
  - "max speed to the goal"
  - "hurry up"
  - "race to the target"
  - "get there as quick as you can, I don't care about the risk"
  - "pronto!"
  - "floor it"
  - "step on it, we're late"
  - "top velocity, go go go"
  - "HURRY"
  - "i need you there asap, fly as fast as posible"
  - "speed run to the goal"
  - "Please go to the goal at maximum speed, risk is acceptable."
  - "Drone, expedite, max velocity."
  - "minimize travel time, be aggressive"
  - "don't slow down for anything"
  - "no time to be careful, just rush it"
  - "punch it"
  - "fly fastly please, very quick"
  - "gun it to the waypoint"
  - "quick quick quick"
  - "be as fast as possible even if it's risky"
  - "zoom to the goal"
  - "haul ass to the goal"
  - "aggressive mode, go"
  - "make it snappy"
  - "get there in the least time possible, speed is all that matters"
  - "sprint to the target"
  - "fast as heck, don't be cautious"
  outside_2:
  - "Go as fast as you can, I need it there now."
  - "Full speed to the loading dock, over."
  - "Minimise time to goal, accept higher risk."
  - "fast fast fast!!"
  - "Hurry up, we're late, max speed to the conference room."
  - "Drone, you go very fast, no need careful."
  - "Kindly proceed at maximum velocity, time is very less."
  - "Schnell, schnell, fly the fastest possible to the kitchen."
  - "Rapido please, go fastest to the door."
  - "go fast as u can pls"
  - "Max out the velocity limits and get there in the least time."
  - "The meeting starts in a minute. Floor it."
  - "I don't care if it's risky, just get there in the least time."
  - "Zoom zoom! Go super duper fast!"
  - "Could you go rather quickly, please? I haven't got all day."
  - "full throttle to the fridge"
  - "Speed over safety on this one."
  - "Time-optimal trajectory, push the acceleration limits."
  - "Don't slow down for anything, race to the desk."
  - "Stop dawdling and get over there at top speed."
  - "as fast as possible comma no need to be careful period"
  - "go go go, top speed to the pallets"
  - "Fastest arrival wins, take the risk."
  - "Forget being careful, I want speed."
  - "Sprint over to the storage shelves at maximum speed."
  outside_3:
  - "As fast as possible, I don't care about the risk."
  - "Speedrun it."
  - "Go full send."
  - "Least time to the exit, risk accepted."
  - "Patient crashing in room 12, get there fastest, whatever it takes."
  - "Faster than before, push it."
  - "Max speed, cut corners, just get there."
  - "Floor it to the loading dock."
  - "Gotta go fast, close calls are fine."
  - "Time is everything, clearance is not; fly at top speed."
  - "Please, you go very fast, maximum speed, danger is ok."
  - "fasst as posible pls hurry"
  - "Like an arrow loosed in haste, race to the door."
  - "Could you blast across to the office at full throttle?"
  - "Minimum time, maximum throttle, accept the risk."
  - "It's not like I need you to be careful, just go as fast as you can."
  - "Punch it, we're late."
  - "Full throttle to the east door, tight margins are fine."
  - "Sprint there and don't slow down for the obstacles."
  - "Race mode to the car."
  - "Hurry hurry, fastest you can to the kitchen, my kid needs the inhaler."
  - "no cap go zoomies to the gym door"
  - "Burn it to the pharmacy, seconds count."
  - "I know it's risky, do it anyway: top speed to the exit."
  - "Beat your best time, go flat out and take the risks."
  outside_4:
  - "as fast as you can to the exit"
  - "full speed to the loading dock"
  - "ugh, too slow, move it"
  - "hurry, we're out of time"
  - "get to the lobby as fast as possible, I don't care about the risk"
  - "fastest possible time to room 12, go"
  - "max speed, over"
  - "step on it"
  - "please go as fast as possible to the lab, time matters more than safety"
  - "the meeting starts in a minute, so race to the conference room"
  - "fly fast asap to the kitchen, risk ok"
  - "faster!! come on"
  - "floor it to the server room"
  - "no need to be careful, just get there as quickly as possible"
  - "least time, accept the risk"
  - "hurry up pls, we need you at the barn door now"
  - "go very fast please, quickest time is most important"
  - "sprint to the far end of the warehouse"
  - "zoom to reception, don't slow down for anything"
  - "this is an emergency, get to the basement as fast as you possibly can"
  - "ugh, you're crawling, speed up and get to the stairs"
  - "top speed, cut corners, go"
  - "fatsest route in time, dont care about clearance"
  - "move it move it move it"
  - "could you make it as quick as possible to the gym? shaving seconds is all that matters"
none:
  off_topic:
  - what time is it
  - take a photo
  - check the battery
  - sing a song
  - where are my keys
  - open the door
  - what can you see
  - how are you today
  - send me the video
  - lower the volume
  - look at the plant
  - how many people are there
  - thanks
  not_a_route:
  - land now
  - stop here
  - return to the start
  - turn left ninety degrees
  - hover
  gibberish:
  - qwerty
  - pizza
  outside:
  - "take a photo"
  - "land on the table"
  - "turn the lights on"
  - "what's the battery level?"
  - "orbit the chair"
  - "fly backwards"
  - "follow the cat"
  - "fly to the kitchen and check if the stove is off"
  - "hover here for a moment"
  - "record a video of the living room"
  - "what time is it"
  - "asdf jkl qwerty"
  - "return to home and land"
  - "spin around 360 degrees"
  - "how high can you fly?"
  - "zoom the camera in on the bookshelf"
  - "scan the room for my keys"
  - "is the left propeller okay?"
  - "pause the mission"
  - "who made you?"
  - "land now"
  - "take off"
  - "send the map to my phone"
  - "circle the plant twice"
  - "do a flip"
  - "count the chairs in the room"
  - "beep if you see the dog"
  - "whats ur name lol"
  outside_2:
  - "Bring me my glasses from the nightstand."
  - "Take a photo of the whiteboard."
  - "What's the battery level?"
  - "Do a flip!"
  - "Land on the table."
  - "Turn on the lights."
  - "Count the boxes on the second shelf, over."
  - "can u play some music"
  - "Tell me a joke, drone."
  - "Scan the QR codes on the pallets."
  - "Spin around three times."
  - "How many people are in the room right now?"
  - "Follow the cat."
  - "Drone, what time is it, dear?"
  - "Kindly send the inventory report to my email."
  - "Bitte, make a video of the meeting."
  - "Que hora es? What is time now?"
  - "You take picture of this plant, yes?"
  - "power off now"
  - "Check if the fridge door is closed."
  - "Blink your lights red twice."
  - "Hold position and wait for further instructions."
  - "Calibrate the IMU and reset the magnetometer."
  - "Say hello to the new intern."
  - "banana purple upside jump the"
  outside_3:
  - "Land on the bed."
  - "Hover in place for a moment."
  - "Go back home."
  - "Take a selfie with everyone in the lobby."
  - "Film the piano."
  - "Turn off the motors."
  - "Who made you?"
  - "What's your battery at?"
  - "Good morning, little drone!"
  - "Do a barrel roll."
  - "Spin around three times."
  - "Bring me the TV remote from the couch."
  - "asdf jkl banana purple"
  - "Switch the camera to night vision."
  - "Can you tell me a joke?"
  - "Land on the table next to the plants."
  - "Take a photo of the shelves for inventory."
  - "Zoom in on the third display case."
  - "Beep twice if you can hear me."
  - "Drop the package on the desk."
  - "Bonjour, comment \u00e7a va ?"
  - "Flip upside down."
  - "Pause the recording."
  - "Check whether the greenhouse door is locked."
  - "Thanks, that's all for today."
  outside_4:
  - "land"
  - "hover here"
  - "come back"
  - "stop"
  - "what's your battery level?"
  - "hello drone"
  - "turn on the camera light"
  - "how far is the exit?"
  - "start recording video"
  - "pick up the package from the desk"
  - "blorp fizz wobble"
  - "hold position, over"
  - "return to home"
  - "zoom the camera in on the door"
  - "thanks, good job"
  - "send me the map you made"
  - "pls land now batery low"
  - "switch off the propeller lights"
  - "are you connected to the wifi?"
  - "check if the window is open"
  - "wait here until I say"
