# Start and goal 8 m apart on the x axis, 1 m above the floor (world frame: x forward, y left, z up).
start: [0.0, 0.0, 1.0]
goal: [8.0, 0.0, 1.0]
notes: >
  Moving boxes (1.5 m tall) cross the axis at x = 2.8, offset to the right: a left passage (1.2 m to
  the sofa) and a right passage (1.7 m to the wall) both exist, and the boxes can be overflown under
  the 3 m ceiling. A dining table with chairs (x = 5.3) and a low cabinet (x = 6.9) sit on the axis
  below the cruise altitude; a TV stand and an armchair line the right wall, a sofa and a lamp the left.
