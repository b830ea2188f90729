"""Secondary objectives: the target is met as without them, the posture moves towards its
reference, weight 0 changes nothing, bad settings name their field."""

import numpy as np
import pytest

import rnnik


def _track(sc, **objectives):
    solver = rnnik.Solver(sc.robot, obstacles=sc.obstacles, safety_margin=sc.safety_margin, **objectives)
    return solver.track(sc.waypoints, sc.q0, dt=sc.dt)


def test_the_target_is_met_waypoint_by_waypoint_with_objectives():
    for sc in (rnnik.scenarios.paper_circle(), rnnik.scenarios.paper_circle_pose()):
        plain = _track(sc)
        chosen = _track(sc, posture_weight=0.1, least_motion_weight=0.1)
        assert np.all(chosen.converged[plain.converged])
        assert np.all(chosen.position_error[plain.converged] <= 1e-9)
        assert np.all(chosen.orientation_error[plain.converged] <= 1e-9)


def test_posture_moves_the_circle_towards_mid_range():
    sc = rnnik.scenarios.paper_circle()
    robot = sc.robot
    mid = 0.5 * (np.asarray(robot.lower) + np.asarray(robot.upper))
    plain = np.abs(_track(sc).q - mid).mean()
    chosen = np.abs(_track(sc, posture_weight=0.1).q - mid).mean()
    assert chosen < 0.8 * plain
    # An explicit reference equal to mid-range is the default.
    same = _track(sc, posture_weight=0.1, posture=mid)
    np.testing.assert_array_equal(same.q, _track(sc, posture_weight=0.1).q)


def test_weight_zero_changes_nothing():
    sc = rnnik.scenarios.paper_circle()
    np.testing.assert_array_equal(_track(sc).q, _track(sc, posture_weight=0.0, posture=sc.q0).q)
    assert rnnik.Solver._DEFAULTS["posture_weight"] == 0.0
    assert rnnik.Solver._DEFAULTS["least_motion_weight"] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"posture_weight": -1.0}, "posture_weight"),
        ({"posture_weight": float("nan")}, "posture_weight"),
        ({"least_motion_weight": -0.5}, "least_motion_weight"),
        ({"posture_weight": 1.0, "posture": [0.0, 0.0, 0.0]}, "posture"),
        ({"posture_weight": 1.0, "posture": [float("nan")] * 7}, "posture"),
        ({"posture_weight": 1.0, "posture": [4.0] * 7}, "posture"),
    ],
)
def test_bad_objectives_name_their_field(kwargs, field):
    with pytest.raises(rnnik.SettingsError, match=field):
        rnnik.Solver(rnnik.Robot.pa10(), **kwargs)
