# Thesis sec. 4.2 case 2, "large obstacle avoidance": a 3-link arm whose workspace is hemmed in
# by a large L-shaped obstacle over its top and right side; start and goal in opposite corners
# (upper left, lower right inside the obstacle's pocket).
name: case2_large_obstacle
description: 3 links, large surrounding obstacle, start and goal in opposite corners
robot:
  lengths: [0.5, 0.4, 0.3]
  masses: [2.0, 1.5, 1.0]
  radius: 0.03
  limits: {velocity: 1.5, acceleration: 3.0}
motors: {preset: geared}
simulation: {dt: 0.001, electrical: quasi_static}
obstacles:
  - name: big_L
    shape: prism
    polygon: [[0.25, 0.85], [1.45, 0.85], [1.45, -1.0], [1.2, -1.0], [1.2, 0.6], [0.25, 0.6]]
roadmap: {nodes: 180, k: 10, seed: 2}
start: {q: [2.3, 0.5, 0.4]}
goal: {q: [-0.5, 0.3, 0.1]}
