# Two robots swap the ends of a corridor one robot wide: a deadlock, resolved when
# the lower-priority robot (the second of robots:) steps aside into the side alcove.
format: snamo/1
name: corridor-swap
description: >-
  Two robots swap the ends of an 8 m corridor one robot wide, with a 1 m side alcove
  in the middle where one of them can step aside.
resolution: 0.05
world:                            # bounds: the walls' bounding box [-0.2, -1.4, 8.2, 1.2]
  walls:
    - {id: north, polygon: [[-0.2, 1.0], [8.2, 1.0], [8.2, 1.2], [-0.2, 1.2]]}
    - {id: west, polygon: [[-0.2, -0.2], [0, -0.2], [0, 1.0], [-0.2, 1.0]]}
    - {id: east, polygon: [[8, -0.2], [8.2, -0.2], [8.2, 1.0], [8, 1.0]]}
    - {id: south_west, polygon: [[0, -0.2], [3.5, -0.2], [3.5, 0], [0, 0]]}
    - {id: south_east, polygon: [[4.5, -0.2], [8, -0.2], [8, 0], [4.5, 0]]}
    - {id: alcove_west, polygon: [[3.3, -1.4], [3.5, -1.4], [3.5, -0.2], [3.3, -0.2]]}
    - {id: alcove_east, polygon: [[4.5, -1.4], [4.7, -1.4], [4.7, -0.2], [4.5, -0.2]]}
    - {id: alcove_south, polygon: [[3.5, -1.4], [4.5, -1.4], [4.5, -1.2], [3.5, -1.2]]}
  obstacles: []
  taboo_zones: []
robots:                           # file order = priority order (first = highest)
  - id: west
    radius: 0.3
    start: [0.6, 0.5, 0]
    goals: [[7.4, 0.5, 0]]
    knows: walls
  - id: east
    radius: 0.3
    start: [7.4, 0.5, 180]
    goals: [[0.6, 0.5, 180]]
    knows: walls
planner:                          # both robots plan with these (a robot may have its own)
  algorithm: snamo
coordination:                     # the defaults, written out
  conflicts: true
  horizon: 40
  wait: true
  wait_min: 2
  wait_max: 8
  replan: true
  deadlocks: true
  evade: true
  evade_by: distance
  evade_radius: 3.0
  evade_wait: 10
