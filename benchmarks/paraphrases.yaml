# Instructions an operator might type, by the mode they mean. Written to sound like different people;
# none of them is one of the offline selector's own intent phrasings (grounding/selectors/offline.py).
shortest:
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
safe_center:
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
left_hug:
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
right_hug:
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
high_fly:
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
aggressive:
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
