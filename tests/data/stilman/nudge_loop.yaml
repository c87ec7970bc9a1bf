format: snamo/1
name: gen-r6-o30-12x12-s0-35
description: >-
  The generated study world gen-r6-o30-12x12-s0-35 (snamo generate, seed 0, world 35; 6 rooms, 30
  obstacles), unchanged: its first goal needs three moves, and stilman, re-planning from scratch after
  each move, nudged box_3 by 0.05 m again and again (58 pushes with a budget of 30 million expansions).
resolution: 0.05
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
  walls:
    - id: wall_south
      polygon: [[0.0, 0.0], [12.0, 0.0], [12.0, 0.2], [0.0, 0.2]]
    - id: wall_north
      polygon: [[0.0, 11.8], [12.0, 11.8], [12.0, 12.0], [0.0, 12.0]]
    - id: wall_west
      polygon: [[0.0, 0.2], [0.2, 0.2], [0.2, 11.8], [0.0, 11.8]]
    - id: wall_east
      polygon: [[11.8, 0.2], [12.0, 0.2], [12.0, 11.8], [11.8, 11.8]]
    - id: wall_1a
      polygon: [[0.2, 5.06], [1.65, 5.06], [1.65, 5.21], [0.2, 5.21]]
    - id: wall_1b
      polygon: [[3.02, 5.06], [5.15, 5.06], [5.15, 5.21], [3.02, 5.21]]
    - id: wall_1c
      polygon: [[6.61, 5.06], [9.24, 5.06], [9.24, 5.21], [6.61, 5.21]]
    - id: wall_1d
      polygon: [[10.35, 5.06], [11.8, 5.06], [11.8, 5.21], [10.35, 5.21]]
    - id: wall_2a
      polygon: [[0.2, 6.54], [1.13, 6.54], [1.13, 6.65], [0.2, 6.65]]
    - id: wall_2b
      polygon: [[2.33, 6.54], [5.26, 6.54], [5.26, 6.65], [2.33, 6.65]]
    - id: wall_2c
      polygon: [[6.76, 6.54], [10.44, 6.54], [10.44, 6.65], [6.76, 6.65]]
    - id: wall_2d
      polygon: [[11.57, 6.54], [11.8, 6.54], [11.8, 6.65], [11.57, 6.65]]
    - id: wall_3a
      polygon: [[7.61, 0.2], [7.77, 0.2], [7.77, 2.01], [7.61, 2.01]]
    - id: wall_3b
      polygon: [[7.61, 3.05], [7.77, 3.05], [7.77, 5.06], [7.61, 5.06]]
    - id: wall_4a
      polygon: [[4.63, 0.2], [4.81, 0.2], [4.81, 0.69], [4.63, 0.69]]
    - id: wall_4b
      polygon: [[4.63, 1.63], [4.81, 1.63], [4.81, 5.06], [4.63, 5.06]]
    - id: wall_5a
      polygon: [[8.63, 6.65], [8.79, 6.65], [8.79, 9.98], [8.63, 9.98]]
    - id: wall_5b
      polygon: [[8.63, 10.89], [8.79, 10.89], [8.79, 11.8], [8.63, 11.8]]
    - id: wall_6a
      polygon: [[4.55, 6.65], [4.68, 6.65], [4.68, 8.86], [4.55, 8.86]]
    - id: wall_6b
      polygon: [[4.55, 9.97], [4.68, 9.97], [4.68, 11.8], [4.55, 11.8]]
  obstacles:
    - id: box_1
      class: box
      polygon: [[1.811, 4.885], [2.712, 4.885], [2.712, 5.519], [1.811, 5.519]]
      movable: true
    - id: box_2
      class: box
      polygon: [[4.377, 0.798], [5.19, 0.798], [5.19, 1.425], [4.377, 1.425]]
      movable: true
    - id: box_3
      class: box
      polygon: [[3.957, 5.251], [4.603, 5.251], [4.603, 6.391], [3.957, 6.391]]
      movable: true
    - id: box_4
      class: box
      polygon: [[7.014, 5.433], [7.758, 5.433], [7.758, 6.494], [7.014, 6.494]]
      movable: true
    - id: table_1
      class: table
      polygon: [[3.335, 10.8], [4.364, 10.8], [4.364, 11.682], [3.335, 11.682]]
      movable: false
    - id: table_2
      class: table
      polygon: [[7.356, 0.446], [7.356, 1.549], [6.646, 1.549], [6.646, 0.446]]
      movable: false
    - id: table_3
      class: table
      polygon: [[3.434, 2.641], [4.521, 2.641], [4.521, 3.606], [3.434, 3.606]]
      movable: false
    - id: table_4
      class: table
      polygon: [[0.649, 2.969], [1.79, 2.969], [1.79, 3.7], [0.649, 3.7]]
      movable: false
    - id: table_5
      class: table
      polygon: [[10.782, 7.889], [11.732, 7.889], [11.732, 8.856], [10.782, 8.856]]
      movable: false
    - id: cabinet_1
      class: cabinet
      polygon: [[0.66, 0.349], [0.66, 1.156], [0.23, 1.156], [0.23, 0.349]]
      movable: false
    - id: cabinet_2
      class: cabinet
      polygon: [[7.151, 11.195], [8.198, 11.195], [8.198, 11.77], [7.151, 11.77]]
      movable: false
    - id: cabinet_3
      class: cabinet
      polygon: [[11.77, 3.234], [11.77, 4.193], [11.313, 4.193], [11.313, 3.234]]
      movable: false
    - id: cabinet_4
      class: cabinet
      polygon: [[10.444, 0.23], [11.532, 0.23], [11.532, 0.636], [10.444, 0.636]]
      movable: false
    - id: box_5
      class: box
      polygon: [[5.699, 9.87], [6.061, 10.071], [5.738, 10.653], [5.376, 10.452]]
      movable: true
    - id: box_6
      class: box
      polygon: [[7.48, 7.991], [8.349, 7.991], [8.349, 8.975], [7.48, 8.975]]
      movable: true
    - id: box_7
      class: box
      polygon: [[0.794, 0.928], [1.402, 0.99], [1.338, 1.623], [0.729, 1.561]]
      movable: true
    - id: box_8
      class: box
      polygon: [[3.232, 7.445], [4.043, 7.445], [4.043, 8.165], [3.232, 8.165]]
      movable: true
    - id: box_9
      class: box
      polygon: [[9.528, 1.314], [9.975, 1.314], [9.975, 1.794], [9.528, 1.794]]
      movable: true
    - id: box_10
      class: box
      polygon: [[1.121, 8.914], [1.634, 9.54], [1.061, 10.01], [0.547, 9.384]]
      movable: true
    - id: box_11
      class: box
      polygon: [[2.666, 3.632], [3.463, 4.035], [3.229, 4.497], [2.432, 4.094]]
      movable: true
    - id: box_12
      class: box
      polygon: [[2.134, 2.39], [2.712, 2.39], [2.712, 3.24], [2.134, 3.24]]
      movable: true
    - id: chair_1
      class: chair
      polygon: [[2.478, 9.293], [2.85, 9.503], [2.64, 9.996], [2.164, 9.727]]
      movable: true
    - id: chair_2
      class: chair
      polygon: [[0.908, 1.922], [1.062, 2.357], [0.547, 2.562], [0.379, 2.086]]
      movable: true
    - id: chair_3
      class: chair
      polygon: [[8.5, 4.555], [8.231, 4.171], [8.678, 3.792], [9.009, 4.264]]
      movable: true
    - id: chair_4
      class: chair
      polygon: [[8.457, 1.091], [8.855, 1.164], [8.859, 1.625], [8.291, 1.521]]
      movable: true
    - id: chair_5
      class: chair
      polygon: [[6.422, 1.483], [6.009, 1.685], [5.739, 1.19], [6.196, 0.966]]
      movable: true
    - id: bin_1
      class: bin
      polygon: [[11.075, 11.365], [10.951, 11.515], [10.758, 11.534], [10.608, 11.411], [10.589, 11.217],
        [10.712, 11.067], [10.906, 11.048], [11.056, 11.171]]
      movable: true
    - id: bin_2
      class: bin
      polygon: [[6.079, 8.743], [5.955, 8.845], [5.794, 8.828], [5.693, 8.703], [5.709, 8.543], [5.834,
          8.442], [5.994, 8.458], [6.096, 8.583]]
      movable: true
    - id: bin_3
      class: bin
      polygon: [[10.768, 9.309], [10.664, 9.405], [10.523, 9.401], [10.426, 9.297], [10.431, 9.155], [
          10.534, 9.058], [10.676, 9.063], [10.773, 9.167]]
      movable: true
    - id: bin_4
      class: bin
      polygon: [[3.318, 10.461], [3.262, 10.598], [3.125, 10.654], [2.989, 10.597], [2.933, 10.461], [
          2.99, 10.325], [3.126, 10.268], [3.262, 10.325]]
      movable: true
  taboo_zones:
    - id: door_1
      polygon: [[1.45, 4.54], [3.22, 4.54], [3.22, 5.73], [1.45, 5.73]]
    - id: door_2
      polygon: [[4.95, 4.15], [6.81, 4.15], [6.81, 6.12], [4.95, 6.12]]
    - id: door_3
      polygon: [[9.04, 4.38], [10.55, 4.38], [10.55, 5.89], [9.04, 5.89]]
    - id: door_4
      polygon: [[0.93, 5.85], [2.53, 5.85], [2.53, 7.34], [0.93, 7.34]]
    - id: door_5
      polygon: [[5.06, 5.96], [6.96, 5.96], [6.96, 7.23], [5.06, 7.23]]
    - id: door_6
      polygon: [[10.24, 5.68], [11.77, 5.68], [11.77, 7.51], [10.24, 7.51]]
    - id: door_7
      polygon: [[7.0, 1.81], [8.38, 1.81], [8.38, 3.25], [7.0, 3.25]]
    - id: door_8
      polygon: [[3.85, 0.49], [5.59, 0.49], [5.59, 1.83], [3.85, 1.83]]
    - id: door_9
      polygon: [[7.85, 9.78], [9.57, 9.78], [9.57, 11.09], [7.85, 11.09]]
    - id: door_10
      polygon: [[3.91, 8.66], [5.32, 8.66], [5.32, 10.17], [3.91, 10.17]]
    - id: carpet_1
      polygon: [[5.59, 7.8], [6.86, 7.8], [6.86, 9.09], [5.59, 9.09]]
    - id: carpet_2
      polygon: [[9.74, 7.71], [10.76, 7.71], [10.76, 9.43], [9.74, 9.43]]
    - id: carpet_3
      polygon: [[5.42, 9.96], [7.61, 9.96], [7.61, 11.32], [5.42, 11.32]]
robot:
  radius: 0.3
  start: [6.96, 10.73, 10.0]
  goals:
    - [2.06, 0.92, 161.0]
    - [6.66, 3.17, -117.0]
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
  knows: walls
planner:
  algorithm: snamo
  push_cost: 2.0
  time_budget_s: 10.0
