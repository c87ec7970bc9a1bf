format: snamo/1
name: clearing-move
description: >-
  A clearing move (issue 21; the situation of gen-r6-o30-12x12-s0-12.yaml, cut down): box_1
  (push-only) fills the corridor; the goal's room opens south of the corridor past it. Pushed
  east, box_1 meets box_2, which stands in the corridor and half in the doorway of the north
  room: pushed ahead, box_2 jams on the doorway's east wall. box_2 must first be pushed about
  0.45 m south from the north room, a move that opens nothing (box_2 then fills the corridor
  below the doorway); then box_1 pushed east pushing box_2 ahead opens the way.
resolution: 0.05
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  walls:
    - id: wall_south
      polygon: [[0.0, 0.0], [10.0, 0.0], [10.0, 0.2], [0.0, 0.2]]
    - id: wall_north
      polygon: [[0.0, 5.8], [10.0, 5.8], [10.0, 6.0], [0.0, 6.0]]
    - id: wall_west
      polygon: [[0.0, 0.2], [0.2, 0.2], [0.2, 5.8], [0.0, 5.8]]
    - id: wall_east
      polygon: [[9.8, 0.2], [10.0, 0.2], [10.0, 5.8], [9.8, 5.8]]
    - id: corridor_south_a
      polygon: [[0.2, 1.8], [5.0, 1.8], [5.0, 2.0], [0.2, 2.0]]
    - id: corridor_south_b
      polygon: [[6.6, 1.8], [9.8, 1.8], [9.8, 2.0], [6.6, 2.0]]
    - id: corridor_north_a
      polygon: [[1.3, 3.3], [4.0, 3.3], [4.0, 3.45], [1.3, 3.45]]
    - id: corridor_north_b
      polygon: [[5.0, 3.3], [9.8, 3.3], [9.8, 3.45], [5.0, 3.45]]
  obstacles:
    - id: box_1
      class: box
      polygon: [[1.6, 2.05], [2.1, 2.05], [2.1, 3.25], [1.6, 3.25]]
      movable: true
    - id: box_2
      class: box
      polygon: [[4.1, 2.5], [4.9, 2.5], [4.9, 3.7], [4.1, 3.7]]
      movable: true
robot:
  radius: 0.3
  start: [0.7, 2.65, 0.0]
  goals:
    - [5.8, 0.9, -90.0]
  movable_classes: [box]
  push_only_classes: [box]
  knows: everything
planner:
  algorithm: stilman
  push_cost: 2.0
  time_budget_s: 10.0
