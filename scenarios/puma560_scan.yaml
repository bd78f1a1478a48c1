# 3-D, sensed: the PUMA 560 cell (puma560_cell.yaml) watched by a depth camera. Part-way along
# the motion the camera's scan (scans/puma560_box.ply, written by scripts/make_scan.py: 9216
# returns from a camera at (1.4, 0.6, 1.4)) shows a box hanging in the arm's path; the scan is
# integrated into the occupancy map `camera` (3 cm voxels, empty at the start) and the arm
# replans around what it sees while moving.
#
# The cell: PUMA 560 with its published parameters (Corke & Armstrong-Hélouvry; docs/puma560.md: DH,
# masses, COMs, inertias, gear ratios, motor inertia and friction reflected to the joints) in a
# work cell with a table and a shelf, moving a 2 kg payload (an 8 × 8 × 10 cm box, collision-checked
# like a link) from the table to the shelf. The
# preset already carries the real drives' armature and friction, so the motors here add only their
# electrical model (rotor inertia and viscous friction set to zero), with each joint's real gear
# ratio |G| (the preset's reflected inertia and friction use the same).
name: puma560_scan
description: PUMA 560 replans around a box a depth camera sees on its path
robot:
  preset: puma560
  payload: {mass: 2.0, com: [0.0, 0.0, 0.05], shape: {shape: box, xyz: [0.0, 0.0, 0.05], size: [0.08, 0.08, 0.1]}}
motors:
  preset: geared
  rotor_inertia: 0.0
  rotor_viscous: 0.0
  voltage_limit: none
  current_limit: none
  joints:
    - {joint: 1, gear_ratio: 62.6111}
    - {joint: 2, gear_ratio: 107.815}
    - {joint: 3, gear_ratio: 53.7063}
    - {joint: 4, gear_ratio: 76.0364}
    - {joint: 5, gear_ratio: 71.923}
    - {joint: 6, gear_ratio: 76.686}
simulation: {dt: 0.002, electrical: quasi_static}
obstacles:
  - {name: table, shape: box, xyz: [0.6, -0.35, 0.25], size: [0.6, 0.5, 0.05]}
  - {name: table_leg, shape: box, xyz: [0.6, -0.35, 0.0], size: [0.1, 0.1, 0.45]}
  - {name: shelf_board, shape: box, xyz: [-0.1, 0.65, 0.9], size: [0.6, 0.35, 0.04]}
  - {name: shelf_back, shape: box, xyz: [-0.1, 0.86, 0.8], size: [0.6, 0.04, 0.8]}
  - {name: floor, shape: box, xyz: [0.0, 0.0, -0.2], size: [3.0, 3.0, 0.1]}   # below the base capsule
  - {name: camera, shape: point_cloud, resolution: 0.03, points: []}   # the sensed occupancy
roadmap: {nodes: 160, k: 10, seed: 11, resolution: 0.02}
start: {tip: [0.55, -0.3, 0.45]}
goal: {tip: [-0.1, 0.55, 1.05]}
events:
  - name: the camera sees a box on the path
    at: {path_index: 0}
    sense_cloud: {obstacle: camera, file: scans/puma560_box.ply, origin: [1.4, 0.6, 1.4]}
