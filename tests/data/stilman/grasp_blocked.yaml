format: snamo/1
name: grasp-blocked
description: >-
  A trimmed copy of the generated world gen-r3-o10-8x8-s0-3 (snamo generate, seed 0, world 3) as its
  first goal leaves it for the second: box_2 pushed 1.15 m east through the doorway stands right
  south of box_1, which fills the doorway north; the robot cannot reach box_1's south edge until
  box_2 moves. Two moves: box_2, then box_1. Taboo zones and the other obstacles removed.
resolution: 0.05
world:
  bounds: [0.0, 0.0, 8.0, 8.0]
  walls:
    - id: wall_south
      polygon: [[0.0, 0.0], [8.0, 0.0], [8.0, 0.2], [0.0, 0.2]]
    - id: wall_north
      polygon: [[0.0, 7.8], [8.0, 7.8], [8.0, 8.0], [0.0, 8.0]]
    - id: wall_west
      polygon: [[0.0, 0.2], [0.2, 0.2], [0.2, 7.8], [0.0, 7.8]]
    - id: wall_east
      polygon: [[7.8, 0.2], [8.0, 0.2], [8.0, 7.8], [7.8, 7.8]]
    - id: wall_1a
      polygon: [[0.2, 5.16], [5.54, 5.16], [5.54, 5.31], [0.2, 5.31]]
    - id: wall_1b
      polygon: [[6.62, 5.16], [7.8, 5.16], [7.8, 5.31], [6.62, 5.31]]
    - id: wall_2a
      polygon: [[5.04, 0.2], [5.17, 0.2], [5.17, 3.51], [5.04, 3.51]]
    - id: wall_2b
      polygon: [[5.04, 4.6], [5.17, 4.6], [5.17, 5.16], [5.04, 5.16]]
  obstacles:
    - id: box_1
      class: box
      polygon: [[5.735, 4.995], [6.366, 4.995], [6.366, 5.465], [5.735, 5.465]]
      movable: true
    - id: box_2
      class: box
      polygon: [[5.808999999999999, 3.685], [6.5920000000000005, 3.685], [6.5920000000000005, 4.477],
        [5.808999999999999, 4.477]]
      movable: true
  taboo_zones: []
robot:
  radius: 0.3
  start: [6.72, 3.38, -137.0]
  goals:
    - [7.13, 6.57, -62.0]
  movable_classes: [bin, box]
  push_only_classes: [box]
  sensors:
    geometric:
      min_range: 0.0
      max_range: 3.0
      fov_deg: 180.0
    semantic:
      min_range: 0.0
      max_range: 2.5
      fov_deg: 100.0
  knows: everything
planner:
  algorithm: snamo
  push_cost: 2.0
  time_budget_s: 10.0
