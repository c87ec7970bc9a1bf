format: snamo/1
name: covered-after-the-first-push
description: >-
  A trimmed copy of the generated world gen-r3-o10-8x8-s0-13 (snamo generate, seed 0, world 13;
  docs/benchmarks.md, Plans of many moves), its first goal: box_1 fills the only open doorway to
  the goal's room. Pushed south through it, far enough for the robot to pass, it covers the goal;
  pushed too far, it lands where the bin keeps it from being pushed east off the goal. Two moves
  of box_1. Taboo zones, the second goal and the obstacles that play no part removed.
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
      polygon: [[5.55, 0.2], [5.72, 0.2], [5.72, 2.96], [5.55, 2.96]]
    - id: wall_1b
      polygon: [[5.55, 4.21], [5.72, 4.21], [5.72, 7.8], [5.55, 7.8]]
    - id: wall_2a
      polygon: [[0.2, 4.5], [0.68, 4.5], [0.68, 4.64], [0.2, 4.64]]
    - id: wall_2b
      polygon: [[2.16, 4.5], [3.6, 4.5], [3.6, 4.64], [2.16, 4.64]]
    - id: wall_2c
      polygon: [[4.93, 4.5], [5.55, 4.5], [5.55, 4.64], [4.93, 4.64]]
  obstacles:
    - id: box_1
      class: box
      polygon: [[0.951, 4.22], [2.05, 4.22], [2.05, 4.918], [0.951, 4.918]]
      movable: true
    - id: box_2
      class: box
      polygon: [[3.678, 4.194], [4.821, 4.194], [4.821, 5.067], [3.678, 5.067]]
      movable: true
    - id: table_2
      class: table
      polygon: [[0.956, 1.583], [1.768, 1.583], [1.768, 2.432], [0.956, 2.432]]
      movable: false
    - id: chair_2
      class: chair
      polygon: [[4.596, 2.707], [4.283, 3.027], [3.886, 2.689], [4.248, 2.318]]
      movable: true
    - id: bin_1
      class: bin
      polygon: [[3.11, 2.835], [2.992, 3.011], [2.784, 3.051], [2.608, 2.933], [2.567, 2.725], [2.685,
          2.549], [2.893, 2.508], [3.069, 2.627]]
      movable: true
  taboo_zones: []
robot:
  radius: 0.3
  start: [2.68, 6.88, 44.0]
  goals:
    - [1.2, 2.98, -104.0]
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
