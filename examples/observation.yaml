# The observation case of "Towards S-NAMO", converted faithfully from the paper's
# simulator world snamo-sim-2019/04.yaml: the robot starts touching two boxes, too
# close for its semantic sensor (min_range 0.7) to identify them, and must first
# back off to an observation pose. Goal as the original simulator set it.
# MIT licence; Copyright (c) 2019 Benoit Renault, (c) 2025 David Brown, from Chroma-CITI/namosim
format: snamo/1
name: observation
description: >-
  The paper's observation case: the robot starts in contact with a cardboard box
  (white-listed, push-only) and a concrete box (physically unmovable), closer than
  the semantic sensor's minimum range, so it must first reach an observation pose.
  Converted from snamo-sim-2019/04.yaml. MIT licence; Copyright (c) 2019 Benoit
  Renault, (c) 2025 David Brown, from Chroma-CITI/namosim.
resolution: 0.1                   # discretization_data.res
world:                            # bounds: the walls' bounding box [-2.2, -3.7, 3.2, 3.7]
  walls:
    - {id: wall_ext_top, polygon: [[-2.2, 3.5], [3.2, 3.5], [3.2, 3.7], [-2.2, 3.7]]}
    - {id: wall_ext_bottom, polygon: [[-2.2, -3.5], [3.2, -3.5], [3.2, -3.7], [-2.2, -3.7]]}
    - {id: wall_ext_left, polygon: [[-2.2, 3.5], [-2.0, 3.5], [-2.0, -3.5], [-2.2, -3.5]]}
    - {id: wall_ext_right, polygon: [[3.2, 3.5], [3.2, -3.5], [3.0, -3.5], [3.0, 3.5]]}
  obstacles:
    - id: movable_box
      class: cardboard_box
      polygon: [[-0.5, -1.5], [-0.5, -2.5], [0.5, -2.5], [0.5, -1.5]]
      movable: true
    - id: unmovable_box
      class: concrete_box
      polygon: [[0.5, -1.5], [0.5, -0.5], [1.5, -0.5], [1.5, -1.5]]
      movable: false
  taboo_zones: []
robot:
  radius: 0.5
  start: [1.0, -2.0, 90.0]        # initial_pose: touching both boxes
  goals: [[-1.0, -1.0, 180.0]]
  movable_classes: [cardboard_box]     # whitelist
  push_only_classes: [cardboard_box]   # push_only_list, force_pushes_only: True
  sensors:
    geometric: {min_range: 0.0, max_range: 2.4, fov_deg: 180.0}   # g_fov_*
    semantic: {min_range: 0.7, max_range: 2.0, fov_deg: 100.0}    # s_fov_*
  knows: walls
planner:
  algorithm: snamo
  push_cost: 1.0                  # the paper's simulator weighted pushes by 1.0
  time_budget_s: 10.0
