format: snamo/1
name: people
description: >-
  Two rooms joined by a door, a box to push, and three people (issue 22): h1 walks
  from the right room through the door to the left, h2 waits in the door for 12 s
  before walking on, h3 stands by the wall and does not yield. Run it with
  `snamo run examples/people.yaml --png people.png`.
resolution: 0.05
world:
  bounds: [0, 0, 10, 4]
  walls:
    - {id: door_low, polygon: [[4.8, 0], [5.2, 0], [5.2, 1.3], [4.8, 1.3]]}
    - {id: door_high, polygon: [[4.8, 2.7], [5.2, 2.7], [5.2, 4], [4.8, 4]]}
  obstacles:
    - {id: box_1, class: box, polygon: [[7, 0.5], [7.6, 0.5], [7.6, 1.1], [7, 1.1]]}
robot:
  radius: 0.25
  start: [1, 2, 0]
  goals: [[9, 2, 0], [2, 3.2, 180]]
  movable_classes: [box]
  sensors:
    geometric: {max_range: 3.0, fov_deg: 180}
    semantic: {max_range: 2.5, fov_deg: 100}
  knows: walls
humans:
  - id: h1
    radius: 0.25
    start: [9, 3.2]
    route: [[6, 2.0], [1.5, 1.0]]
    speed: 0.8
    waits: [0, 5]
  - id: h2
    radius: 0.25
    start: [5.0, 2.0]
    route: [[5.0, 2.0], [8.5, 3.4]]
    speed: 1.0
    waits: [12, 0]
  - id: h3
    radius: 0.3
    start: [3.2, 3.6]
    route: []
    yields: false
people:
  personal_space_m: 0.45
  front_time_s: 1.0
