# 3-D: a Universal Robots UR5e read from its URDF (robots/ur5e.urdf, written by
# scripts/make_ur5e_urdf.py from the manufacturer's published DH rows, masses and centres of
# mass) in a pick cell: it lifts a part out of a U-shaped fixture (a closed STL mesh, written by
# scripts/make_fixture_stl.py) and carries it over to a shelf. Part-way through the motion an
# overhead hoist lowers a crate into the rest of its path, and the arm replans around it. Harmonic drives of ratio 101 on
# every joint, the wrists with the smaller motor assigned by joint name.
name: ur5e_cell
description: UR5e lifts a part from a mesh fixture to a shelf and replans around a lowered crate
robot:
  urdf: robots/ur5e.urdf
  base_link: base_link
  tip_link: tool0
  limits: {lower: -3.14159, upper: 3.14159, acceleration: 3.0}
  payload: {mass: 1.0, com: [0.0, 0.0, 0.05]}
motors:
  preset: geared
  gear_ratio: 101
  voltage_limit: none
  current_limit: none
  joints:
    - {joint: wrist_1_joint, rotor_inertia: 2.0e-6}
    - {joint: wrist_2_joint, rotor_inertia: 2.0e-6}
    - {joint: wrist_3_joint, rotor_inertia: 2.0e-6}
simulation: {dt: 0.001, electrical: quasi_static}
obstacles:
  - {name: table, shape: box, xyz: [0.0, 0.0, -0.05], size: [1.8, 1.8, 0.1]}
  - {name: fixture, shape: mesh, file: meshes/fixture.stl, xyz: [0.45, -0.25, 0.0], rpy: [0, 0, 0.3]}
  - {name: shelf_board, shape: box, xyz: [-0.35, 0.45, 0.3], size: [0.4, 0.3, 0.03]}
  - {name: shelf_back, shape: box, xyz: [-0.35, 0.62, 0.35], size: [0.4, 0.03, 0.7]}
roadmap: {nodes: 250, k: 10, seed: 5, resolution: 0.02}
# The link pairs `arm_plan acm ur5e_cell.yaml` finds always touching at the roadmap's padding:
# with them, `self_collision: true` plans this cell too.
collision: {allowed_pairs: [[elbow_joint, wrist_2_joint], [wrist_1_joint, wrist_3_joint]]}
start: {tip: [0.45, -0.25, 0.30]}
goal: {tip: [-0.35, 0.42, 0.48]}
events:
  - name: hoist lowers a crate into the path
    at: {path_index: 1}
    add_obstacle: {name: crate, shape: box, xyz: [0.1, -0.2, 0.9], size: [0.08, 0.08, 0.08]}
