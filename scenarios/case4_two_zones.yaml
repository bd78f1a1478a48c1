# Thesis sec. 4.2 case 4: a 5-link arm (four short links and one long) in a workspace split into
# two zones by two big dividers; it moves from the right zone to the left one through the gap.
name: case4_two_zones
description: 5 links (four short, one long), two big dividers forming two zones
robot:
  lengths: [0.6, 0.25, 0.25, 0.25, 0.25]
  masses: [2.5, 1.0, 0.9, 0.8, 0.7]
  radius: 0.025
  limits: {velocity: 2.0, acceleration: 4.0}
motors: {preset: geared}
simulation: {dt: 0.002, electrical: quasi_static}   # 2 ms steps keep the run short
obstacles:
  - {name: upper_divider, shape: box, xyz: [0.0, 1.15, 0], size: [0.16, 0.7, 1]}
  - {name: lower_divider, shape: box, xyz: [0.0, -1.0, 0], size: [0.16, 1.0, 1]}
roadmap: {nodes: 260, k: 10, seed: 4}
start: {q: [0.3, -0.4, -0.3, -0.3, -0.2]}
goal: {q: [2.84, 0.4, 0.3, 0.3, 0.2]}
