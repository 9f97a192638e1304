# Start and goal 8.5 m apart along +y, 1 m above the floor. Here LEFT of the axis is -x.
start: [0.0, 0.0, 1.0]
goal: [0.0, 8.5, 1.0]
notes: >
  Open-plan office. A floor-to-ceiling pillar stands just right of the axis at y = 2.6 (pass it on
  either side), a desk pair with monitors (1.35 m tall) crosses the axis at y = 5.2 (go round or over),
  and a printer cabinet (1.15 m) sits on the axis at y = 7.3; both are offset to the right. Shelves line the west (left) wall; a
  whiteboard and a sofa the east (right). Ceiling at 2.8 m.
