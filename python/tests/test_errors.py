"""Bad input raises armplan.Error (a ValueError) carrying the library's message."""
import numpy as np
import pytest

import armplan


def test_bad_scenario_names_file_line_column_and_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nrobot: {preset: nope}\n")
    with pytest.raises(armplan.Error, match=r"bad\.yaml:2:\d+: robot\.preset: unknown preset 'nope'"):
        armplan.Scenario.load(str(bad))
    with pytest.raises(armplan.Error, match="bad.yaml"):
        armplan.run_scenario(str(bad))
    assert issubclass(armplan.Error, ValueError)


def test_bad_arrays_shapes_and_poses():
    robot = armplan.Robot.preset("puma560")
    with pytest.raises(armplan.Error, match=r"tool_pose: q: expected an array of shape \(6\), got \(5\)"):
        robot.tool_pose(np.zeros(5))
    with pytest.raises(armplan.Error, match=r"rnea: qd"):
        robot.rnea(np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6)))
    with pytest.raises(armplan.Error, match="Shape.box"):
        armplan.Shape.box([0.1, -0.2, 0.1])
    with pytest.raises(armplan.Error, match="not a rigid transform"):
        armplan.Shape.sphere(0.1, pose=np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(armplan.Error, match="preset: unknown robot"):
        armplan.Robot.preset("r2d2")
    world = armplan.World()
    world.add_obstacle("a", armplan.Shape.sphere(0.1))
    with pytest.raises(armplan.Error):
        world.add_obstacle("a", armplan.Shape.sphere(0.2))


def test_bad_planner_calls(scenario):
    planner = armplan.Scenario.load(scenario("default")).motion_planner()
    with pytest.raises(armplan.Error, match="ghost"):
        planner.remove_obstacle("ghost")
    with pytest.raises(armplan.Error, match="set_start: q"):
        planner.set_start(np.zeros(7))
    assert planner.set_start(np.full(3, 10.0)).status == armplan.AttachStatus.OutsideLimits
    robot = armplan.Robot.planar([0.5, 0.5], [1.0, 1.0])
    world = armplan.World()
    world.add_obstacle("wall", armplan.Shape.box([0.2, 2.0, 1.0], armplan.pose([0.8, 0.0, 0.0])))
    with pytest.raises(armplan.Error):  # the start lies inside the wall
        armplan.MotionPlanner(robot, world, [0.0, 0.0], [2.0, 0.5], nodes=20)
