# Thesis sec. 4.3 case 8 (re-planning): triangular hot zones. Two zones are known from the start
# and make every edge through them 5 times as expensive; after the first edge a third,
# forbidden, triangle is declared where the planned path runs, and the arm replans around it.
name: case8_hot_zones
description: triangular hot zones; a path too close to one is avoided
robot:
  lengths: [0.5, 0.4, 0.3]
  masses: [2.0, 1.5, 1.0]
  radius: 0.03
  limits: {velocity: 1.5, acceleration: 3.0}
motors: {preset: geared}
simulation: {dt: 0.001, electrical: quasi_static}
obstacles:
  - {name: station_right, shape: box, xyz: [0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
  - {name: station_left, shape: box, xyz: [-0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
hazards:
  - {name: hot_left, shape: prism, polygon: [[-0.9, 0.5], [-0.5, 0.5], [-0.7, 0.85]], multiplier: 5}
  - {name: hot_right, shape: prism, polygon: [[0.5, 0.5], [0.9, 0.5], [0.7, 0.85]], multiplier: 5}
roadmap: {nodes: 150, k: 10, seed: 8}
start: {q: [0.14, -0.8, -0.5]}
goal: {q: [3.0, 0.8, 0.5]}
events:
  - name: hot zone declared
    at: {path_index: 1}
    add_hazard: {name: hot_centre, shape: prism, polygon: [[-0.25, -1.0], [0.25, -1.0], [0.0, -0.55]], forbidden: true}
