"""Self-collision, the base column, swept clearance and the workcell from Python."""

from __future__ import annotations

import numpy as np
import pytest

import rnnik


def test_base_column_and_self_collision_pairs() -> None:
    robot = rnnik.Robot.pa10().with_link_radius(0.05).with_link_radius(0.08, link="base")
    np.testing.assert_allclose(robot.base_column, [[0, 0, 0], [0, 0, 0.317]], atol=1e-15)
    assert robot.base_radius == 0.08
    solver = rnnik.Solver(robot, self_collision=True, self_margin=0.02)
    assert solver.self_collision and solver.self_margin == 0.02
    self_pairs = [p for p in solver.pairs if p[1] in robot.link_names + ["base"]]
    assert ("hand", "base") in self_pairs and ("upper_arm", "hand") in self_pairs
    reasons = {(a, b): why for a, b, why in solver.excluded_pairs}
    assert reasons[("upper_arm", "forearm")] == "adjacent"
    ignoring = rnnik.Solver(robot, self_collision=True, ignore_pairs=[("base", "hand")])
    assert ("hand", "base") not in ignoring.pairs
    assert any(why == "ignored" for _, _, why in ignoring.excluded_pairs)
    with pytest.raises(rnnik.ModelError, match="tail"):
        rnnik.Solver(robot, self_collision=True, ignore_pairs=[("hand", "tail")])
    with pytest.raises(rnnik.SettingsError, match="ignore_pairs"):
        rnnik.Solver(robot, self_collision=True, ignore_pairs=5)
    # Clearances follow solver.pairs; the self part is inf-free and measured exactly.
    q = np.zeros(7)
    assert solver.clearances(q).shape == (len(solver.pairs),)
    sol = solver.solve([0.5, 0.0, 0.6], np.radians([0, 30, 0, 60, 0, 45, 0]))
    assert np.isfinite(sol.min_self_clearance) and sol.min_self_clearance >= 0.02 - 1e-9
    assert rnnik.Solver(robot).solve([0.5, 0.0, 0.6], np.zeros(7)).min_self_clearance == np.inf


def test_certify_path_flags_a_motion_through_an_obstacle() -> None:
    robot = rnnik.Robot.pa10()
    qa = np.array([-0.8, 0.6, 0.0, 1.2, 0.0, 0.5, 0.0])
    qb = qa.copy()
    qb[0] = 0.8
    mid = (qa + qb) / 2
    forearm = robot.link_segments(mid)[1]
    solver = rnnik.Solver(robot, obstacles=[rnnik.Sphere(center=forearm.mean(axis=0), radius=0.05)])
    assert solver.clearances(qa).min() > 0.1 and solver.clearances(qb).min() > 0.1
    bounds, statuses = solver.certify_path(np.stack([qa, qb]))
    assert statuses == ["contact"] and bounds[0] < 0.0
    far = rnnik.Solver(robot, obstacles=[rnnik.Sphere(center=(-1.5, 0, 1), radius=0.05)])
    bounds, statuses = far.certify_path(np.stack([qa, mid, qb]))
    assert statuses == ["clear", "clear"] and np.all(bounds >= 0.0)
    with pytest.raises(rnnik.InputError):
        solver.certify_path(qa)


def test_workcell_tracks_with_swept_check() -> None:
    sc = rnnik.scenarios.workcell()
    assert sc.self_collision and sc.orientation_weights == (1.0, 1.0, 0.0)
    assert {type(o).__name__ for o in sc.obstacles} == {"HalfSpace", "Box", "Capsule"}
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, orientation_weights=sc.orientation_weights,
                          self_collision=True, swept_check=True)
    traj = solver.track(sc.waypoints, sc.q0, dt=sc.dt)
    assert traj.all_converged and traj.swept_unclear == 0
    assert set(traj.swept_status) == {"clear"} and np.all(traj.swept_clearance >= 0.0)
    assert traj.min_clearance.min() >= sc.safety_margin - 1e-9
    assert traj.min_self_clearance.min() >= sc.safety_margin - 1e-9
    off = rnnik.Solver(sc.robot, obstacles=sc.obstacles, orientation_weights=sc.orientation_weights).track(
        sc.waypoints, sc.q0, dt=sc.dt
    )
    assert set(off.swept_status) == {"off"} and np.all(np.isnan(off.swept_clearance))
