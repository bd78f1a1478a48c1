# Thesis sec. 4.1 comparison setup 5: 273-node roadmap (271 sampled + start and goal), best path of about 21 nodes. Search
# benchmark: costs are joint-space lengths (no energies), so `arm_plan compare` measures the
# planners alone. A*, D* Lite and MPD* Lite must return identical costs.
name: cmp5_273_nodes
description: planner comparison, about 273 nodes, best path about 21 nodes
robot:
  lengths: [0.5, 0.4, 0.3]
  masses: [2.0, 1.5, 1.0]
  radius: 0.03
simulation: {energy: false}
costs: {length: 1.0}
obstacles:
  - {name: pillar, shape: box, xyz: [0.9, 0.6, 0], size: [0.2, 0.3, 1]}
roadmap: {sampler: halton, nodes: 271, k: 2, seed: 1}
start: {q: [-1.2, 2.0, 1.5]}
goal: {q: [1.8, -1.2, -0.8]}
events:                           # an obstacle appears on the rest of the path part-way
  - name: box on the path
    at: {path_index: 7}
    add_obstacle: {name: intruder, shape: sphere, xyz: [-0.78, -0.4, 0], radius: 0.05}
