format: snamo/1
name: push-to-contact
description: 'A trimmed copy of the generated world gen-r4-o20-10x10-s0-30 (snamo generate, seed 0, world
  30; docs/benchmarks.md, Plans of many moves), its second goal from where the first ended: box_2 (push-only)
  fills the doorway to the goal''s room from the corridor, box_1 the other doorway. Pushed south, box_2
  lets the robot pass once 0.934 m in, and chair_3 stops it at 0.945 m: between two 0.05 m steps. Taboo
  zones and the obstacles that play no part removed.'
resolution: 0.05
world:
  bounds:
  - 0.0
  - 0.0
  - 10.0
  - 10.0
  walls:
  - id: wall_south
    polygon:
    - - 0.0
      - 0.0
    - - 10.0
      - 0.0
    - - 10.0
      - 0.2
    - - 0.0
      - 0.2
  - id: wall_north
    polygon:
    - - 0.0
      - 9.8
    - - 10.0
      - 9.8
    - - 10.0
      - 10.0
    - - 0.0
      - 10.0
  - id: wall_west
    polygon:
    - - 0.0
      - 0.2
    - - 0.2
      - 0.2
    - - 0.2
      - 9.8
    - - 0.0
      - 9.8
  - id: wall_east
    polygon:
    - - 9.8
      - 0.2
    - - 10.0
      - 0.2
    - - 10.0
      - 9.8
    - - 9.8
      - 9.8
  - id: wall_1a
    polygon:
    - - 0.2
      - 3.98
    - - 3.26
      - 3.98
    - - 3.26
      - 4.15
    - - 0.2
      - 4.15
  - id: wall_1b
    polygon:
    - - 4.49
      - 3.98
    - - 6.81
      - 3.98
    - - 6.81
      - 4.15
    - - 4.49
      - 4.15
  - id: wall_1c
    polygon:
    - - 8.25
      - 3.98
    - - 9.8
      - 3.98
    - - 9.8
      - 4.15
    - - 8.25
      - 4.15
  - id: wall_2a
    polygon:
    - - 0.2
      - 5.59
    - - 2.92
      - 5.59
    - - 2.92
      - 5.7
    - - 0.2
      - 5.7
  - id: wall_2b
    polygon:
    - - 3.88
      - 5.59
    - - 7.82
      - 5.59
    - - 7.82
      - 5.7
    - - 3.88
      - 5.7
  - id: wall_2c
    polygon:
    - - 8.94
      - 5.59
    - - 9.8
      - 5.59
    - - 9.8
      - 5.7
    - - 8.94
      - 5.7
  - id: wall_3a
    polygon:
    - - 5.54
      - 0.2
    - - 5.72
      - 0.2
    - - 5.72
      - 1.47
    - - 5.54
      - 1.47
  - id: wall_3b
    polygon:
    - - 5.54
      - 2.97
    - - 5.72
      - 2.97
    - - 5.72
      - 3.98
    - - 5.54
      - 3.98
  - id: wall_4a
    polygon:
    - - 4.59
      - 5.7
    - - 4.76
      - 5.7
    - - 4.76
      - 7.94
    - - 4.59
      - 7.94
  - id: wall_4b
    polygon:
    - - 4.59
      - 8.93
    - - 4.76
      - 8.93
    - - 4.76
      - 9.8
    - - 4.59
      - 9.8
  obstacles:
  - id: box_1
    class: box
    polygon:
    - - 5.341
      - 1.679
    - - 5.954
      - 1.679
    - - 5.954
      - 2.789
    - - 5.341
      - 2.789
    movable: true
  - id: box_2
    class: box
    polygon:
    - - 7.075
      - 3.828
    - - 8.164
      - 3.828
    - - 8.164
      - 4.314
    - - 7.075
      - 4.314
    movable: true
  - id: chair_3
    class: chair
    polygon:
    - - 7.202
      - 2.346
    - - 7.336
      - 2.778
    - - 6.88
      - 2.961
    - - 6.722
      - 2.453
    movable: true
  taboo_zones: []
robot:
  radius: 0.3
  start: [6.4, 4.85, 0.0]
  goals:
    - [8.15, 2.43, 90.0]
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
