# Thesis sec. 4.3 case 7 (re-planning): a 3-link arm moves a part from right to left over an
# empty workspace; on the way its sensor detects a new obstacle (within 0.2 m) hanging above the
# base that blocks the planned route, and it has to take a totally different path.
name: case7_new_obstacle
description: a new obstacle detected on the way forces a totally different path
robot:
  lengths: [0.5, 0.4, 0.3]
  masses: [2.0, 1.5, 1.0]
  radius: 0.03
  limits: {velocity: 1.5, acceleration: 3.0}
  payload: {mass: 0.5}
motors: {preset: geared}
simulation: {dt: 0.001, electrical: quasi_static}
obstacles:
  - {name: station_right, shape: box, xyz: [0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
  - {name: station_left, shape: box, xyz: [-0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
roadmap: {nodes: 150, k: 10, seed: 7}
start: {q: [0.14, -0.8, -0.5]}
goal: {q: [3.0, 0.8, 0.5]}
events:
  - name: hanging obstacle detected
    at: {distance: 0.2}
    add_obstacle: {name: hanging, shape: box, xyz: [0.0, 0.95, 0.0], size: [1.4, 0.6, 1.0]}
