format: snamo/1
name: chain-push
description: 'A trimmed copy of the generated world gen-r3-o10-8x8-s0-16 (snamo generate, seed 0, world 16; docs/benchmarks.md,
  Plans of many moves), its second goal from where the first ended: box_2 (push-only) fills the only doorway to
  the goal''s room; pushed west from the robot''s side, it lets the robot pass once 0.843 m in, and box_3 (push-only,
  in the goal''s room, which the robot cannot reach before) stops it at about 0.839 m. A chain push (box_2 pushing
  box_3 ahead of it) opens the doorway. Taboo zones and the obstacles that play no part removed.'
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
    - - 3.15
      - 0.2
    - - 3.26
      - 0.2
    - - 3.26
      - 5.07
    - - 3.15
      - 5.07
  - id: wall_1b
    polygon:
    - - 3.15
      - 6.08
    - - 3.26
      - 6.08
    - - 3.26
      - 7.8
    - - 3.15
      - 7.8
  - id: wall_2a
    polygon:
    - - 5.56
      - 0.2
    - - 5.73
      - 0.2
    - - 5.73
      - 4.39
    - - 5.56
      - 4.39
  - id: wall_2b
    polygon:
    - - 5.56
      - 5.31
    - - 5.73
      - 5.31
    - - 5.73
      - 7.8
    - - 5.56
      - 7.8
  obstacles:
  - id: box_2
    class: box
    polygon:
    - - 2.826
      - 5.131
    - - 3.393
      - 5.131
    - - 3.393
      - 6.048
    - - 2.826
      - 6.048
    movable: true
  - id: box_3
    class: box
    polygon:
    - - 1.429
      - 4.62
    - - 1.987
      - 5.147
    - - 1.437
      - 5.729
    - - 0.88
      - 5.202
    movable: true
  taboo_zones: []
robot:
  radius: 0.3
  start:
  - 4.58
  - 3.43
  - 159.0
  goals:
  - - 2.42
    - 6.92
    - 168.0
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
  knows: walls
planner:
  algorithm: snamo
  push_cost: 2.0
  time_budget_s: 10.0
