# LEARN instructions: the offline selector's reference phrasings and lexicon may be tuned on these
# (the held-out part, heldout.yaml, never). Same layout and styles as heldout.yaml; the "paraphrase"
# lines are the project's earlier paraphrase set (benchmarks/paraphrases.yaml), which the earlier
# selector was tuned on, so they belong here.
# "tie" lines ask for two modes; their label is what the documented tie rule gives (route words before
# manner words, then the word said first).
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
