# Thesis sec. 4.2 case 3: a 4-link arm (equal links) among six obstacles of different shapes
# (boxes, a triangle, a pentagon, a disc, a capsule); it picks a part between two obstacles in
# the lower-right corner and drops it between two in the lower-left corner.
name: case3_pick_and_place
description: 4 equal links, six obstacles of different shapes, pick in one corner, drop in another
robot:
  lengths: [0.35, 0.35, 0.35, 0.35]
  masses: [1.5, 1.2, 1.0, 0.8]
  radius: 0.025
  limits: {velocity: 2.0, acceleration: 4.0}
  payload: {mass: 0.3}
motors: {preset: geared}
simulation: {dt: 0.002, electrical: quasi_static}   # 2 ms steps keep the run short
obstacles:
  - {name: right_post, shape: box, xyz: [1.25, -0.55, 0], size: [0.12, 0.5, 1]}
  - {name: right_wedge, shape: prism, polygon: [[0.55, -1.0], [0.8, -1.0], [0.68, -0.7]]}
  - {name: left_post, shape: box, xyz: [-1.25, -0.55, 0], size: [0.12, 0.5, 1]}
  - {name: left_pentagon, shape: prism,
     polygon: [[-0.75, -0.95], [-0.55, -0.95], [-0.5, -0.8], [-0.65, -0.68], [-0.8, -0.8]]}
  - {name: disc, shape: cylinder, xyz: [0.35, 0.95, 0], radius: 0.15, length: 1.0}
  - {name: bar, shape: capsule, xyz: [-0.55, 0.9, 0], rpy: [0, 1.5708, 0.3], radius: 0.06, length: 0.4}
roadmap: {nodes: 220, k: 10, seed: 3}
start: {tip: [1.0, -0.75, 0.0]}
goal: {tip: [-1.0, -0.75, 0.0]}
