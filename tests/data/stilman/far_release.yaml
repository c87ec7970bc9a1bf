format: snamo/1
name: far-release
description: 'A copy of the generated world gen-r6-o30-12x12-s0-36 (snamo generate, seed 0, world 36; docs/benchmarks.md,
  Plans of many moves), its second goal from where stilman''s run of the first ended, the robot knowing everything.
  box_1 (push-only) fills the doorway next to the robot and no push of it opens it; the way round goes along a corridor
  box_4 and box_3 (push-only) block: box_4 pushed 4.45 m east, pushing box_3 ahead of it, past the next doorway.
  The first three releases of box_4 (1.20, 1.85 and 2.50 m, the cheapest that let the robot past it) open nothing
  further: SC keeping three transfers per obstacle ends without a plan (issue 21).'
resolution: 0.05
world:
  bounds:
  - 0.0
  - 0.0
  - 12.0
  - 12.0
  walls:
  - id: wall_south
    polygon:
    - - 0.0
      - 0.0
    - - 12.0
      - 0.0
    - - 12.0
      - 0.2
    - - 0.0
      - 0.2
  - id: wall_north
    polygon:
    - - 0.0
      - 11.8
    - - 12.0
      - 11.8
    - - 12.0
      - 12.0
    - - 0.0
      - 12.0
  - id: wall_west
    polygon:
    - - 0.0
      - 0.2
    - - 0.2
      - 0.2
    - - 0.2
      - 11.8
    - - 0.0
      - 11.8
  - id: wall_east
    polygon:
    - - 11.8
      - 0.2
    - - 12.0
      - 0.2
    - - 12.0
      - 11.8
    - - 11.8
      - 11.8
  - id: wall_1a
    polygon:
    - - 0.2
      - 5.57
    - - 0.35
      - 5.57
    - - 0.35
      - 5.73
    - - 0.2
      - 5.73
  - id: wall_1b
    polygon:
    - - 1.65
      - 5.57
    - - 9.87
      - 5.57
    - - 9.87
      - 5.73
    - - 1.65
      - 5.73
  - id: wall_1c
    polygon:
    - - 10.99
      - 5.57
    - - 11.8
      - 5.57
    - - 11.8
      - 5.73
    - - 10.99
      - 5.73
  - id: wall_2a
    polygon:
    - - 0.2
      - 7.0
    - - 6.66
      - 7.0
    - - 6.66
      - 7.17
    - - 0.2
      - 7.17
  - id: wall_2b
    polygon:
    - - 7.94
      - 7.0
    - - 11.8
      - 7.0
    - - 11.8
      - 7.17
    - - 7.94
      - 7.17
  - id: wall_3a
    polygon:
    - - 2.82
      - 0.2
    - - 3.02
      - 0.2
    - - 3.02
      - 1.4
    - - 2.82
      - 1.4
  - id: wall_3b
    polygon:
    - - 2.82
      - 2.62
    - - 3.02
      - 2.62
    - - 3.02
      - 3.93
    - - 2.82
      - 3.93
  - id: wall_3c
    polygon:
    - - 2.82
      - 4.93
    - - 3.02
      - 4.93
    - - 3.02
      - 5.57
    - - 2.82
      - 5.57
  - id: wall_4a
    polygon:
    - - 3.02
      - 2.96
    - - 8.71
      - 2.96
    - - 8.71
      - 3.14
    - - 3.02
      - 3.14
  - id: wall_4b
    polygon:
    - - 9.94
      - 2.96
    - - 11.8
      - 2.96
    - - 11.8
      - 3.14
    - - 9.94
      - 3.14
  - id: wall_5a
    polygon:
    - - 0.2
      - 9.24
    - - 6.45
      - 9.24
    - - 6.45
      - 9.37
    - - 0.2
      - 9.37
  - id: wall_5b
    polygon:
    - - 7.74
      - 9.24
    - - 11.8
      - 9.24
    - - 11.8
      - 9.37
    - - 7.74
      - 9.37
  - id: wall_6a
    polygon:
    - - 5.64
      - 9.37
    - - 5.75
      - 9.37
    - - 5.75
      - 9.52
    - - 5.64
      - 9.52
  - id: wall_6b
    polygon:
    - - 5.64
      - 10.47
    - - 5.75
      - 10.47
    - - 5.75
      - 11.8
    - - 5.64
      - 11.8
  obstacles:
  - id: box_1
    class: box
    polygon:
    - - 10.047
      - 5.227
    - - 10.718
      - 5.227
    - - 10.718
      - 6.064
    - - 10.047
      - 6.064
    movable: true
  - id: box_2
    class: box
    polygon:
    - - 5.322
      - 9.864
    - - 5.934
      - 9.864
    - - 5.934
      - 10.347
    - - 5.322
      - 10.347
    movable: true
  - id: box_3
    class: box
    polygon:
    - - 4.819
      - 5.778
    - - 5.296
      - 5.778
    - - 5.296
      - 6.624
    - - 4.819
      - 6.624
    movable: true
  - id: box_4
    class: box
    polygon:
    - - 3.254
      - 5.936
    - - 3.803
      - 5.936
    - - 3.803
      - 6.965
    - - 3.254
      - 6.965
    movable: true
  - id: table_1
    class: table
    polygon:
    - - 7.027
      - 0.358
    - - 7.027
      - 1.265
    - - 6.172
      - 1.265
    - - 6.172
      - 0.358
    movable: false
  - id: table_2
    class: table
    polygon:
    - - 8.884
      - 10.097
    - - 8.884
      - 11.213
    - - 7.964
      - 11.213
    - - 7.964
      - 10.097
    movable: false
  - id: table_3
    class: table
    polygon:
    - - 2.995
      - 7.818
    - - 2.995
      - 8.909
    - - 2.323
      - 8.909
    - - 2.323
      - 7.818
    movable: false
  - id: table_4
    class: table
    polygon:
    - - 4.52
      - 3.934
    - - 5.378
      - 3.934
    - - 5.378
      - 4.867
    - - 4.52
      - 4.867
    movable: false
  - id: table_5
    class: table
    polygon:
    - - 8.186
      - 4.064
    - - 9.033
      - 4.064
    - - 9.033
      - 4.874
    - - 8.186
      - 4.874
    movable: false
  - id: cabinet_1
    class: cabinet
    polygon:
    - - 1.208
      - 0.23
    - - 2.041
      - 0.23
    - - 2.041
      - 0.695
    - - 1.208
      - 0.695
    movable: false
  - id: cabinet_2
    class: cabinet
    polygon:
    - - 0.825
      - 7.884
    - - 0.825
      - 9.024
    - - 0.23
      - 9.024
    - - 0.23
      - 7.884
    movable: false
  - id: cabinet_3
    class: cabinet
    polygon:
    - - 11.77
      - 0.467
    - - 11.77
      - 1.628
    - - 11.262
      - 1.628
    - - 11.262
      - 0.467
    movable: false
  - id: cabinet_4
    class: cabinet
    polygon:
    - - 11.77
      - 7.365
    - - 11.77
      - 8.385
    - - 11.268
      - 8.385
    - - 11.268
      - 7.365
    movable: false
  - id: box_5
    class: box
    polygon:
    - - 4.377
      - 7.306
    - - 4.462
      - 7.724
    - - 3.567
      - 7.906
    - - 3.482
      - 7.488
    movable: true
  - id: box_6
    class: box
    polygon:
    - - 7.453
      - 1.467
    - - 7.546
      - 2.325
    - - 6.996
      - 2.385
    - - 6.903
      - 1.527
    movable: true
  - id: box_7
    class: box
    polygon:
    - - 1.057
      - 2.621
    - - 1.254
      - 3.497
    - - 0.678
      - 3.627
    - - 0.481
      - 2.751
    movable: true
  - id: box_8
    class: box
    polygon:
    - - 4.221
      - 10.104
    - - 4.646
      - 10.891
    - - 3.825
      - 11.334
    - - 3.4
      - 10.547
    movable: true
  - id: box_9
    class: box
    polygon:
    - - 7.658
      - 10.28
    - - 7.675
      - 11.032
    - - 7.043
      - 11.046
    - - 7.027
      - 10.294
    movable: true
  - id: box_10
    class: box
    polygon:
    - - 10.205
      - 3.785
    - - 11.146
      - 3.785
    - - 11.146
      - 4.397
    - - 10.205
      - 4.397
    movable: true
  - id: box_11
    class: box
    polygon:
    - - 6.739
      - 3.199
    - - 7.297
      - 3.349
    - - 7.052
      - 4.258
    - - 6.494
      - 4.108
    movable: true
  - id: box_12
    class: box
    polygon:
    - - 10.012
      - 7.7
    - - 10.865
      - 7.7
    - - 10.865
      - 8.413
    - - 10.012
      - 8.413
    movable: true
  - id: chair_1
    class: chair
    polygon:
    - - 8.96
      - 9.127
    - - 8.517
      - 9.074
    - - 8.528
      - 8.486
    - - 9.087
      - 8.553
    movable: true
  - id: chair_2
    class: chair
    polygon:
    - - 11.051
      - 8.502
    - - 11.227
      - 8.902
    - - 10.76
      - 9.143
    - - 10.558
      - 8.684
    movable: true
  - id: chair_3
    class: chair
    polygon:
    - - 1.67
      - 10.417
    - - 1.209
      - 10.449
    - - 1.138
      - 9.987
    - - 1.676
      - 9.95
    movable: true
  - id: chair_4
    class: chair
    polygon:
    - - 9.398
      - 11.27
    - - 9.2
      - 10.845
    - - 9.665
      - 10.571
    - - 9.907
      - 11.089
    movable: true
  - id: chair_5
    class: chair
    polygon:
    - - 4.749
      - 3.824
    - - 4.623
      - 3.434
    - - 5.033
      - 3.231
    - - 5.2
      - 3.75
    movable: true
  - id: bin_1
    class: bin
    polygon:
    - - 7.406
      - 11.54
    - - 7.323
      - 11.677
    - - 7.168
      - 11.715
    - - 7.031
      - 11.632
    - - 6.993
      - 11.476
    - - 7.076
      - 11.34
    - - 7.232
      - 11.302
    - - 7.368
      - 11.385
    movable: true
  - id: bin_2
    class: bin
    polygon:
    - - 4.615
      - 2.248
    - - 4.403
      - 2.271
    - - 4.276
      - 2.099
    - - 4.363
      - 1.903
    - - 4.576
      - 1.88
    - - 4.702
      - 2.053
    movable: true
  - id: bin_3
    class: bin
    polygon:
    - - 6.369
      - 7.989
    - - 6.242
      - 8.162
    - - 6.028
      - 8.139
    - - 5.941
      - 7.942
    - - 6.068
      - 7.769
    - - 6.282
      - 7.792
    movable: true
  - id: bin_4
    class: bin
    polygon:
    - - 6.647
      - 11.61
    - - 6.531
      - 11.744
    - - 6.354
      - 11.755
    - - 6.22
      - 11.639
    - - 6.208
      - 11.462
    - - 6.325
      - 11.328
    - - 6.502
      - 11.316
    - - 6.635
      - 11.433
    movable: true
  taboo_zones:
  - id: door_1
    polygon:
    - - 0.2
      - 4.71
    - - 1.85
      - 4.71
    - - 1.85
      - 6.59
    - - 0.2
      - 6.59
  - id: door_2
    polygon:
    - - 9.67
      - 4.96
    - - 11.19
      - 4.96
    - - 11.19
      - 6.34
    - - 9.67
      - 6.34
  - id: door_3
    polygon:
    - - 6.46
      - 6.07
    - - 8.14
      - 6.07
    - - 8.14
      - 8.1
    - - 6.46
      - 8.1
  - id: door_4
    polygon:
    - - 2.03
      - 1.2
    - - 3.81
      - 1.2
    - - 3.81
      - 2.82
    - - 2.03
      - 2.82
  - id: door_5
    polygon:
    - - 2.08
      - 3.73
    - - 3.76
      - 3.73
    - - 3.76
      - 5.13
    - - 2.08
      - 5.13
  - id: door_6
    polygon:
    - - 8.51
      - 2.18
    - - 10.14
      - 2.18
    - - 10.14
      - 3.92
    - - 8.51
      - 3.92
  - id: door_7
    polygon:
    - - 6.25
      - 8.47
    - - 7.94
      - 8.47
    - - 7.94
      - 10.14
    - - 6.25
      - 10.14
  - id: door_8
    polygon:
    - - 4.87
      - 9.32
    - - 6.52
      - 9.32
    - - 6.52
      - 10.67
    - - 4.87
      - 10.67
  - id: carpet_1
    polygon:
    - - 9.15
      - 9.71
    - - 11.4
      - 9.71
    - - 11.4
      - 11.41
    - - 9.15
      - 11.41
  - id: carpet_2
    polygon:
    - - 6.09
      - 0.81
    - - 8.08
      - 0.81
    - - 8.08
      - 2.19
    - - 6.09
      - 2.19
  - id: carpet_3
    polygon:
    - - 1.41
      - 9.72
    - - 3.01
      - 9.72
    - - 3.01
      - 11.36
    - - 1.41
      - 11.36
robot:
  radius: 0.3
  start:
  - 11.025
  - 5.225
  - 81.943
  goals:
  - - 2.74
    - 10.72
    - -176.0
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
