"""World updates from Python: after every change of a seeded random sequence, the planner's
node and edge flags equal a full re-check, and its plan equals Dijkstra on its edge costs."""
import heapq

import numpy as np

import armplan


def dijkstra(rm, start, goal):
    n = len(rm["node_free"])
    adj = [[] for _ in range(n)]
    for e, (u, v, c) in enumerate(zip(rm["edge_from"], rm["edge_to"], rm["cost"])):
        if np.isfinite(c):
            adj[u].append((v, c))
    dist = [np.inf] * n
    dist[start] = 0.0
    heap = [(0.0, start)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, c in adj[u]:
            if d + c < dist[v]:
                dist[v] = d + c
                heapq.heappush(heap, (d + c, v))
    return dist[goal]


def test_random_world_updates_equal_a_full_recheck_and_dijkstra(scenario):
    planner = armplan.Scenario.load(scenario("default")).motion_planner()
    tips = planner.roadmap["tips"]
    rng = np.random.default_rng(5)
    names = []
    for step in range(40):
        kind = rng.integers(0, 4) if names else 0
        centre = tips[rng.integers(0, len(tips))] + rng.normal(0, 0.05, 3) * [1, 1, 0]
        if kind == 0:
            name = f"o{step}"
            shape = (armplan.Shape.sphere(rng.uniform(0.03, 0.12), armplan.pose(centre))
                     if rng.random() < 0.5 else
                     armplan.Shape.box(rng.uniform(0.05, 0.2, 3), armplan.pose(centre, [0, 0, rng.uniform(0, 3)])))
            planner.add_obstacle(name, shape)
            names.append(name)
        elif kind == 1:
            planner.move_obstacle(names[rng.integers(0, len(names))], armplan.pose(centre))
        elif kind == 2:
            planner.remove_obstacle(names.pop(rng.integers(0, len(names))))
        else:
            zone = f"z{step}"
            planner.add_hazard(zone, armplan.Shape.sphere(0.1, armplan.pose(centre)),
                               multiplier=float(rng.uniform(1.5, 4)), forbidden=bool(rng.random() < 0.3))
        full = planner.full_recheck()
        rm = planner.roadmap
        assert np.array_equal(full["node_free"], rm["node_free"]), step
        assert np.array_equal(full["collision_free"], rm["collision_free"]), step
        assert np.array_equal(full["hazard"], rm["hazard"]), step
        res = planner.plan()
        # After the plan: lazy evaluation priced the path's edges with RK4 during it.
        best = dijkstra(planner.roadmap, planner.start, planner.goal)
        if res.found:
            assert abs(res.cost - best) <= 1e-9 * max(1.0, best), step
        else:
            assert not np.isfinite(best), step


def test_attached_start_and_goal_plan_between_configurations(scenario):
    planner = armplan.Scenario.load(scenario("default")).motion_planner()
    cfg = planner.roadmap["configs"]
    q = 0.5 * (cfg[0] + cfg[planner.plan().path[1]])  # part-way along the first edge
    attached = planner.set_start(q)
    assert attached.status == armplan.AttachStatus.Attached
    assert planner.start == attached.node
    res = planner.plan()
    assert res.found and res.path[0] == attached.node
    assert np.allclose(planner.roadmap["configs"][attached.node], q)
