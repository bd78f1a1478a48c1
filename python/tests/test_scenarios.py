"""Scenario runs from Python equal `arm_plan run`: same paths, same costs and energies."""
import json
import subprocess

import numpy as np
import pytest

import armplan


def rel(a, b):
    return abs(a - b) / max(1.0, abs(b))


@pytest.mark.parametrize("name", ["default", "ur5e_cell"])
def test_run_scenario_equals_arm_plan_run(name, scenario, cli, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([cli, "run", scenario(name), "--out", str(out), "--quiet"], check=True)
    want = json.loads((out / "summary.json").read_text())
    got = armplan.run_scenario(scenario(name), out=str(tmp_path / "py"))
    for key in ("initial_path", "executed_path", "shortest_path", "nodes", "edges"):
        assert got[key] == want[key], key
    for key in ("initial_cost", "initial_path_energy", "energy", "rest_to_rest_energy",
                "motion_time", "cost"):
        assert rel(got[key], want[key]) <= 1e-12, (key, got[key], want[key])
    assert len(got["replans"]) == len(want["replans"])
    for a, b in zip(got["replans"], want["replans"]):
        assert a["path"] == b["path"] and rel(a["cost"], b["cost"]) <= 1e-12
    # The folder holds the same outputs, summary.json equal up to timings.
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == sorted(p.name for p in out.iterdir())


@pytest.mark.parametrize("name", ["default", "ur5e_cell"])
def test_motion_planner_of_a_scenario_plans_its_initial_path(name, scenario):
    summary = armplan.run_scenario(scenario(name))
    planner = armplan.Scenario.load(scenario(name)).motion_planner()
    res = planner.plan()
    assert res.status == armplan.PlanStatus.Found
    assert res.path.tolist() == summary["initial_path"]
    assert rel(res.cost, summary["initial_cost"]) <= 1e-12
    edges = planner.path_edges(res.path)
    assert len(edges["edge"]) == len(res.path) - 1
    assert rel(edges["cost"].sum(), res.cost) <= 1e-12
    # The smooth trajectory of that path: never worse than rest to rest, ends at the goal.
    traj = planner.smooth_trajectory(res.path)
    assert traj.energy <= traj.rest_to_rest_energy * (1 + 1e-12)
    q, qd, _ = traj.sample(np.array([0.0, traj.duration]))
    cfg = planner.roadmap["configs"]
    assert np.allclose(q[0], cfg[res.path[0]], atol=1e-12)
    assert np.allclose(q[1], cfg[res.path[-1]], atol=1e-12)
    assert np.allclose(qd, 0.0, atol=1e-12)


def test_budgeted_plan_resumes_to_the_unbudgeted_result(scenario):
    full = armplan.Scenario.load(scenario("default")).motion_planner().plan()
    planner = armplan.Scenario.load(scenario("default")).motion_planner()
    calls = 0
    while True:
        res = planner.plan(max_expansions=5)
        calls += 1
        if res.status != armplan.PlanStatus.BudgetExhausted:
            break
    assert calls > 1
    assert res.path.tolist() == full.path.tolist() and res.cost == full.cost
