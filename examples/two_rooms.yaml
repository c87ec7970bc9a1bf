# The two-goal experiment of "Towards S-NAMO" (Fig. 3), converted faithfully
# from the paper's simulator world snamo-sim-2019/03.yaml (polygons, ids, sensors,
# white-list and taboo zones unchanged; goals as the original simulator set them).
# MIT licence; Copyright (c) 2019 Benoit Renault, (c) 2025 David Brown, from Chroma-CITI/namosim
format: snamo/1
name: two-rooms
description: >-
  The paper's two-room experiment: two rooms joined by a corridor, a box behind
  each doorway, taboo zones on both doorways and beside the lower-left wall.
  Plain NAMO reaches the first goal but leaves a box in a doorway; S-NAMO keeps
  the boxes out of the taboo zones and reaches both goals. Converted from
  snamo-sim-2019/03.yaml. MIT licence; Copyright (c) 2019 Benoit Renault,
  (c) 2025 David Brown, from Chroma-CITI/namosim.
resolution: 0.1                   # discretization_data.res
world:                            # bounds: the walls' bounding box [-2.2, -3.7, 3.2, 3.7]
  walls:
    - {id: wall_ext_top, polygon: [[-2.2, 3.5], [3.2, 3.5], [3.2, 3.7], [-2.2, 3.7]]}
    - {id: wall_ext_bottom, polygon: [[-2.2, -3.5], [3.2, -3.5], [3.2, -3.7], [-2.2, -3.7]]}
    - {id: wall_ext_left, polygon: [[-2.2, 3.5], [-2.0, 3.5], [-2.0, -3.5], [-2.2, -3.5]]}
    - {id: wall_ext_right, polygon: [[3.2, 3.5], [3.2, -3.5], [3.0, -3.5], [3.0, 3.5]]}
    - {id: wall_mid_top_left, polygon: [[-2.0, 0.9], [-2.0, 0.7], [-1.0, 0.7], [-1.0, 0.9]]}
    - {id: wall_mid_top_right, polygon: [[1.0, 0.9], [1.0, 0.7], [3.0, 0.7], [3.0, 0.9]]}
    - {id: wall_mid_bottom_left, polygon: [[-2.0, -0.9], [-2.0, -0.7], [-1.0, -0.7], [-1.0, -0.9]]}
    - {id: wall_mid_bottom_right, polygon: [[1.0, -0.9], [1.0, -0.7], [3.0, -0.7], [3.0, -0.9]]}
  obstacles:
    - id: movable_box
      class: box
      polygon: [[-0.5, -1.1], [-0.5, -2.1], [0.5, -2.1], [0.5, -1.1]]
      movable: true
    - id: second_movable_box
      class: box
      polygon: [[-0.5, 1.5], [-0.5, 2.5], [0.5, 2.5], [0.5, 1.5]]
      movable: true
  taboo_zones:
    - {id: top_doorway_taboo, polygon: [[-0.95, 1.9], [-0.95, 0.0], [0.95, 0.0], [0.95, 1.9]]}
    - {id: bottom_doorway_taboo, polygon: [[-0.95, 0.0], [-0.95, -1.9], [0.95, -1.9], [0.95, 0.0]]}
    - id: wall_mid_bottom_left_taboo
      polygon: [[-1.95, -0.95], [-1.0, -0.95], [-1.0, -2.1], [-1.95, -2.1]]
robot:
  radius: 0.5
  start: [0.0, -2.7, 90.0]        # initial_pose
  goals: [[2.0, 0.0, 0.0], [2.0, 2.0, 0.0]]   # reached in order
  movable_classes: [box]          # whitelist
  push_only_classes: [box]        # push_only_list, force_pushes_only: True
  sensors:
    geometric: {min_range: 0.0, max_range: 2.4, fov_deg: 100.0}   # g_fov_*
    semantic: {min_range: 0.0, max_range: 2.4, fov_deg: 100.0}    # s_fov_*
  knows: walls
planner:
  algorithm: snamo
  push_cost: 1.0                  # the paper's simulator weighted pushes by 1.0
  time_budget_s: 10.0
