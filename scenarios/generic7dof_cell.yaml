# 3-D: a generic 7-DoF anthropomorphic arm (spherical shoulder, elbow, spherical wrist; about
# 20 kg of cylinder links) reaching from one side of a pillar to a bin on the other side.
name: generic7dof_cell
description: generic 7-DoF arm reaches around a pillar into a bin
robot:
  preset: generic7dof
  payload: {mass: 1.0}
motors: {preset: geared}
simulation: {dt: 0.002, electrical: quasi_static}
obstacles:
  - {name: pillar, shape: cylinder, xyz: [0.45, 0.0, 0.6], radius: 0.08, length: 1.2}
  - {name: bin_wall, shape: box, xyz: [0.3, -0.55, 0.15], size: [0.4, 0.04, 0.3]}
  - {name: floor, shape: box, xyz: [0.0, 0.0, -0.2], size: [3.0, 3.0, 0.1]}
roadmap: {nodes: 150, k: 10, seed: 12}
start: {tip: [0.35, 0.45, 0.5]}
goal: {tip: [0.3, -0.4, 0.35]}
