# Default scenario (what `arm_plan` runs without arguments): the thesis's sec. 4.2 case 1,
# "typical object manipulation". A 3-link arm in a vertical plane carries a 0.5 kg part from a
# station on the right to one on the left, around a large divider hanging above its base, with
# geared DC motors. Energy-optimal path vs shortest path, no events.
name: case1_divider
description: 3 links, large divider, start right, goal left (thesis sec. 4.2 case 1)
robot:
  name: planar3
  lengths: [0.5, 0.4, 0.3]        # [m]
  masses: [2.0, 1.5, 1.0]         # [kg], uniform solid cylinders
  radius: 0.03                    # link capsule radius [m]
  limits: {velocity: 1.5, acceleration: 3.0}
  payload: {mass: 0.5}
motors:
  preset: geared                  # 48 V, 100:1 (see docs/scenario.md)
simulation:
  dt: 0.001
  electrical: quasi_static        # L/R = 0.28 ms: the stiff mode at dt = 1 ms
obstacles:
  - {name: divider, shape: box, xyz: [0.0, 1.1, 0.0], size: [0.2, 0.9, 1.0]}
  - {name: station_right, shape: box, xyz: [0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
  - {name: station_left, shape: box, xyz: [-0.95, -0.75, 0.0], size: [0.3, 0.2, 1.0]}
roadmap:
  nodes: 150
  k: 10
  seed: 1
  resolution: 0.02
costs: {energy: 1.0}
start: {q: [0.14, -0.8, -0.5]}
goal: {q: [3.0, 0.8, 0.5]}
planner: mpdstar
