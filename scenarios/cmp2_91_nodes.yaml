# Thesis sec. 4.1 comparison setup 2: 91-node roadmap (89 sampled + start and goal), best path of about 7 nodes. Search
# benchmark: costs are joint-space lengths (no energies), so `arm_plan compare` measures the
# planners alone. A*, D* Lite and MPD* Lite must return identical costs.
name: cmp2_91_nodes
description: planner comparison, about 91 nodes, best path about 7 nodes
robot:
  lengths: [0.5, 0.4, 0.3]
  masses: [2.0, 1.5, 1.0]
  radius: 0.03
simulation: {energy: false}
costs: {length: 1.0}
obstacles:
  - {name: pillar, shape: box, xyz: [0.9, 0.6, 0], size: [0.2, 0.3, 1]}
roadmap: {sampler: halton, nodes: 89, k: 3, seed: 1}
start: {q: [0.2, -0.5, 0.2]}
goal: {q: [3.0, -1.5, -1.0]}
events:                           # an obstacle appears on the rest of the path part-way
  - name: box on the path
    at: {path_index: 2}
    add_obstacle: {name: intruder, shape: sphere, xyz: [0.44, 0.53, 0], radius: 0.05}
