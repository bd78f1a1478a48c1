# Thesis sec. 4.2 case 5: a 7-link arm (six short links, one twice as long) in a tight
# workspace closed in by walls above and on both sides; start and goal on opposite sides.
name: case5_tight_workspace
description: 7 links (six short, one twice as long), tight workspace, start and goal on opposite sides
robot:
  lengths: [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
  masses: [1.6, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3]
  radius: 0.02
  limits: {velocity: 2.0, acceleration: 4.0}
motors: {preset: geared}
simulation: {dt: 0.002, electrical: quasi_static}   # 2 ms steps keep the run short
obstacles:
  - {name: ceiling, shape: box, xyz: [0.0, 1.05, 0], size: [2.6, 0.2, 1]}
  - {name: left_wall, shape: box, xyz: [-1.05, 0.0, 0], size: [0.2, 2.0, 1]}
  - {name: right_wall, shape: box, xyz: [1.05, 0.0, 0], size: [0.2, 2.0, 1]}
  - {name: floor_block, shape: box, xyz: [0.0, -0.75, 0], size: [0.5, 0.3, 1]}
roadmap: {nodes: 200, k: 12, seed: 5}
start: {q: [-0.3, 0.6, 0.6, 0.6, 0.5, 0.4, 0.3]}
goal: {q: [-2.84, -0.6, -0.6, -0.6, -0.5, -0.4, -0.3]}
