"""armplan: energy-optimal, collision-free motion planning for serial robot arms, with
incremental replanning.

Robots (``Robot.preset``, ``Robot.from_dh``, ``Robot.from_urdf``) give kinematics and dynamics
on NumPy arrays; ``World`` and ``Shape`` describe obstacles and hazard zones; ``MotionPlanner``
builds an energy-priced roadmap, plans, replans after world changes and smooths the route into
one trajectory; ``Scenario`` and ``run_scenario`` run scenario files as ``arm_plan run`` does.
Errors raise ``armplan.Error`` (a ValueError) with the library's message. See docs/python.md.
"""
import numpy as _np

from ._armplan import (AttachResult, AttachStatus, Error, MotionPlanner, PlanResult, PlanStatus,
                       Robot, Scenario, Shape, Trajectory, TrajectoryStatus, World, __version__,
                       run_scenario)

__all__ = ["AttachResult", "AttachStatus", "Error", "MotionPlanner", "PlanResult", "PlanStatus",
           "Robot", "Scenario", "Shape", "Trajectory", "TrajectoryStatus", "World",
           "__version__", "pose", "run_scenario"]


def pose(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    """A 4 × 4 pose from a translation [m] and roll, pitch, yaw [rad] (R = Rz(y)·Ry(p)·Rx(r),
    the URDF and scenario-file convention)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = _np.cos(r), _np.sin(r), _np.cos(p), _np.sin(p), _np.cos(y), _np.sin(y)
    m = _np.eye(4)
    m[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    m[:3, 3] = [float(v) for v in xyz]
    return m
