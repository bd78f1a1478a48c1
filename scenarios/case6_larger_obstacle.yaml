# Thesis sec. 4.3 case 6 (re-planning): a 4-link arm (identical links) places a part between two
# obstacles on the right. The right-hand obstacle turns out larger than estimated: when the arm
# comes within 0.15 m of its true shape the estimate is corrected, the edges whose swept boxes
# touch it are re-checked and the planner repairs the path from the node the arm is at.
name: case6_larger_obstacle
description: 4 identical links, goal between two obstacles, one is larger than estimated
robot:
  lengths: [0.35, 0.35, 0.35, 0.35]
  masses: [1.2, 1.0, 0.8, 0.6]
  radius: 0.025
  limits: {velocity: 2.0, acceleration: 4.0}
motors: {preset: geared}
simulation: {dt: 0.002, electrical: quasi_static}
obstacles:
  - {name: near_block, shape: box, xyz: [0.7, -0.75, 0], size: [0.2, 0.5, 1]}
  - {name: far_block, shape: box, xyz: [1.3, -0.75, 0], size: [0.2, 0.5, 1]}
roadmap: {nodes: 250, k: 10, seed: 6}
start: {q: [2.4, 0.3, 0.3, 0.2]}
goal: {q: [-0.245, 0.0, 0.0, -1.326]}
events:
  - name: far block is larger
    at: {distance: 0.15}
    resize_obstacle: {name: far_block, size: [0.4, 1.0, 1.0]}
