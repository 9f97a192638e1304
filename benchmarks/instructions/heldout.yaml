# HELD-OUT instructions: evaluation only. Written before the offline selector was tuned, never used to
# tune it, never edited to make it pass (git log shows this file's history). The selector's reference
# phrasings (the mode catalog) must not equal any line here (tests/test_instruction_set.py).
# Layout: mode -> style -> lines; "none" = fits no mode (the selector must answer "none").
# Styles: terse, polite, radio (operator radio-speak), rambling, typo, negation, object (relative to a
# thing in the room), named (the mode, its colour or index named outright), synonym (other words for
# distance / speed / height / side).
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
