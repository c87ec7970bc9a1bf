format: snamo/1
name: chain-then-push
description: 'A trimmed copy of the generated world gen-r3-o10-8x8-s0-8 (snamo generate, seed 0, world 8; docs/benchmarks.md,
  Plans of many moves), its second goal from where stilman''s run of the first ended (box_2 pushed 1 m east, the
  robot known to know everything): box_1 (push-only) fills the only doorway to the goal''s room and box_2 (push-only)
  keeps the robot from its north side. The plan: box_2 pushed east, box_1 pushed south far enough to pass (pushing
  bin_1 ahead of it), then box_1 pushed west off the goal. That last push slides box_1 along its contact with bin_1:
  a chain push that left the two overlapping by more than the contact tolerance (issue 21) blocked it, and there
  was no plan. Taboo zones and the obstacles that play no part removed.'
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
    - - 2.38
      - 0.2
    - - 2.51
      - 0.2
    - - 2.51
      - 3.32
    - - 2.38
      - 3.32
  - id: wall_1b
    polygon:
    - - 2.38
      - 4.51
    - - 2.51
      - 4.51
    - - 2.51
      - 7.8
    - - 2.38
      - 7.8
  - id: wall_2a
    polygon:
    - - 2.51
      - 2.88
    - - 2.82
      - 2.88
    - - 2.82
      - 2.99
    - - 2.51
      - 2.99
  - id: wall_2b
    polygon:
    - - 4.11
      - 2.88
    - - 7.8
      - 2.88
    - - 7.8
      - 2.99
    - - 4.11
      - 2.99
  obstacles:
  - id: box_1
    class: box
    polygon:
    - - 2.967
      - 2.581
    - - 3.937
      - 2.581
    - - 3.937
      - 3.255
    - - 2.967
      - 3.255
    movable: true
  - id: box_2
    class: box
    polygon:
    - - 3.127
      - 3.377
    - - 3.672
      - 3.377
    - - 3.672
      - 4.313
    - - 3.127
      - 4.313
    movable: true
  - id: table_1
    class: table
    polygon:
    - - 5.453
      - 3.557
    - - 5.029
      - 4.352
    - - 4.465
      - 4.052
    - - 4.889
      - 3.257
    movable: false
  - id: table_2
    class: table
    polygon:
    - - 7.416
      - 0.538
    - - 7.416
      - 1.616
    - - 6.517
      - 1.616
    - - 6.517
      - 0.538
    movable: false
  - id: chair_2
    class: chair
    polygon:
    - - 6.546
      - 1.872
    - - 6.856
      - 2.158
    - - 6.502
      - 2.614
    - - 6.12
      - 2.262
    movable: true
  - id: bin_1
    class: bin
    polygon:
    - - 3.238
      - 1.904
    - - 2.965
      - 2.011
    - - 2.736
      - 1.828
    - - 2.78
      - 1.538
    - - 3.053
      - 1.431
    - - 3.282
      - 1.614
    movable: true
robot:
  radius: 0.3
  start:
  - 5.725
  - 3.725
  - -65.11
  goals:
  - - 4.03
    - 1.4
    - -120.0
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
