format: snamo/1
name: grasp-along-edge
description: 'A trimmed copy of the generated world gen-r3-o10-8x8-s0-27 (snamo generate, seed 0, world
  27; docs/benchmarks.md, Plans of many moves), its first goal: box_1 (push-only) fills the only doorway
  to the goal''s room; the robot can push it only from its east edge, where table_1 stands in front of
  the edge''s middle: only a grasp near the edge''s south end is free. Taboo zones, the second goal and
  the obstacles that play no part removed.'
resolution: 0.05
world:
  bounds:
  - 0.0
  - 0.0
  - 8.0
  - 8.0
  walls:
  - id: wall_south
    polygon:
    - - 0.0
      - 0.0
    - - 8.0
      - 0.0
    - - 8.0
      - 0.2
    - - 0.0
      - 0.2
  - id: wall_north
    polygon:
    - - 0.0
      - 7.8
    - - 8.0
      - 7.8
    - - 8.0
      - 8.0
    - - 0.0
      - 8.0
  - id: wall_west
    polygon:
    - - 0.0
      - 0.2
    - - 0.2
      - 0.2
    - - 0.2
      - 7.8
    - - 0.0
      - 7.8
  - id: wall_east
    polygon:
    - - 7.8
      - 0.2
    - - 8.0
      - 0.2
    - - 8.0
      - 7.8
    - - 7.8
      - 7.8
  - id: wall_1a
    polygon:
    - - 3.41
      - 0.2
    - - 3.55
      - 0.2
    - - 3.55
      - 3.99
    - - 3.41
      - 3.99
  - id: wall_1b
    polygon:
    - - 3.41
      - 5.3
    - - 3.55
      - 5.3
    - - 3.55
      - 7.8
    - - 3.41
      - 7.8
  - id: wall_2a
    polygon:
    - - 5.6
      - 0.2
    - - 5.72
      - 0.2
    - - 5.72
      - 5.47
    - - 5.6
      - 5.47
  - id: wall_2b
    polygon:
    - - 5.6
      - 6.88
    - - 5.72
      - 6.88
    - - 5.72
      - 7.8
    - - 5.6
      - 7.8
  obstacles:
  - id: box_1
    class: box
    polygon:
    - - 5.342
      - 5.722
    - - 6.009
      - 5.722
    - - 6.009
      - 6.699
    - - 5.342
      - 6.699
    movable: true
  - id: table_1
    class: table
    polygon:
    - - 7.013
      - 5.722
    - - 7.757
      - 6.569
    - - 7.234
      - 7.028
    - - 6.49
      - 6.18
    movable: false
  taboo_zones: []
robot:
  radius: 0.3
  start:
  - 7.15
  - 5.22
  - -49.0
  goals:
  - - 4.39
    - 2.42
    - 156.0
  movable_classes:
  - bin
  - box
  push_only_classes:
  - box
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
