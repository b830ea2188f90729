//! The paper's two scenarios end to end, with both integrators: every waypoint converged, the
//! tracking error, joint and speed limits, clearance, and KKT conditions checked independently.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use rnnik::scenarios::{Scenario, paper_circle, paper_rectangle};
use rnnik::{IntegratorKind, IntegratorSettings, Solver, SolverSettings, Status, Trajectory};

fn settings(kind: IntegratorKind) -> SolverSettings {
    SolverSettings { integrator: IntegratorSettings { kind, ..Default::default() }, ..Default::default() }
}

fn track(scenario: &Scenario, kind: IntegratorKind, with_obstacles: bool) -> Trajectory {
    let obstacles = if with_obstacles { scenario.obstacles.clone() } else { Vec::new() };
    let solver = Solver::new(scenario.robot.clone(), obstacles, settings(kind)).unwrap();
    solver.track(&scenario.positions, &scenario.q0, Some(scenario.dt)).unwrap()
}

/// Every bound the paper's scenes must meet, and the KKT conditions at every waypoint.
fn check_scenario(scenario: &Scenario, kind: IntegratorKind) {
    let trajectory = track(scenario, kind, true);
    let robot = &scenario.robot;
    assert_eq!(trajectory.len(), 100);
    assert!(
        trajectory.all_converged(),
        "{} / {kind:?}: statuses {:?}",
        scenario.name,
        trajectory.statuses().collect::<Vec<_>>()
    );
    assert!(trajectory.max_position_error() <= 1e-9, "max error {}", trajectory.max_position_error());

    let mut previous = scenario.q0.clone();
    let mut active = 0;
    for (k, report) in trajectory.waypoints.iter().enumerate() {
        let q: Vec<f64> = trajectory.q.row(k).iter().copied().collect();
        let y: Vec<f64> = trajectory.multipliers.row(k).iter().copied().collect();
        // The waypoint's box: joint limits intersected with the speed limits from the previous solution.
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for (i, joint) in robot.joints().iter().enumerate() {
            lower.push(joint.lower.max(previous[i] - joint.velocity * scenario.dt));
            upper.push(joint.upper.min(previous[i] + joint.velocity * scenario.dt));
            assert!(q[i] >= joint.lower && q[i] <= joint.upper, "waypoint {k}: joint {i} outside its limits");
            let ratio = (q[i] - previous[i]).abs() / (joint.velocity * scenario.dt);
            assert!(ratio <= 1.0 + 1e-12, "waypoint {k}: joint {i} moves at {ratio} of its speed limit");
        }
        assert!(
            report.min_clearance >= scenario.safety_margin - 1e-9,
            "waypoint {k}: clearance {}",
            report.min_clearance
        );
        let kkt = common::kkt::check(
            robot,
            &scenario.obstacles,
            scenario.safety_margin,
            &scenario.positions[k],
            &q,
            &y,
            &lower,
            &upper,
        );
        assert!(kkt.stationarity <= 1e-8, "waypoint {k}: stationarity {}", kkt.stationarity);
        assert!(kkt.primal <= 1e-9, "waypoint {k}: constraint violated by {}", kkt.primal);
        assert!(kkt.dual >= 0.0, "waypoint {k}: negative multiplier {}", kkt.dual);
        assert!(kkt.complementarity <= 1e-9, "waypoint {k}: complementarity {}", kkt.complementarity);
        // The clearance reported agrees with parry's.
        let parry_min =
            common::kkt::clearances(robot, &scenario.obstacles, &q).into_iter().fold(f64::INFINITY, f64::min);
        assert!((parry_min - report.min_clearance).abs() < 1e-9);
        active += usize::from(report.min_clearance < scenario.safety_margin + 1e-3);
        previous = q;
    }
    // The obstacle shapes these paths: some waypoints come within a millimetre of the margin.
    assert!(active >= 5, "{}: only {active} waypoints near the margin", scenario.name);
}

/// Without the obstacle the same path would break the clearance, so the checks above can fail.
fn check_unconstrained_violates(scenario: &Scenario, expected_min: f64) {
    let free = track(scenario, IntegratorKind::Rosenbrock, false);
    assert!(free.all_converged());
    let worst = (0..free.len())
        .map(|k| {
            let q: Vec<f64> = free.q.row(k).iter().copied().collect();
            common::kkt::clearances(&scenario.robot, &scenario.obstacles, &q).into_iter().fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(worst < scenario.safety_margin, "unconstrained clearance {worst}");
    assert!(
        (worst - expected_min).abs() < 2e-3,
        "unconstrained clearance {worst}, docs/method.md §5 says about {expected_min}"
    );
}

#[test]
fn circle_with_rosenbrock() {
    check_scenario(&paper_circle(), IntegratorKind::Rosenbrock);
}

#[test]
fn circle_with_dopri5() {
    check_scenario(&paper_circle(), IntegratorKind::Dopri5);
}

#[test]
fn rectangle_with_rosenbrock() {
    check_scenario(&paper_rectangle(), IntegratorKind::Rosenbrock);
}

#[test]
fn rectangle_with_dopri5() {
    check_scenario(&paper_rectangle(), IntegratorKind::Dopri5);
}

#[test]
fn circle_without_the_obstacle_hits_it() {
    check_unconstrained_violates(&paper_circle(), -0.011);
}

#[test]
fn rectangle_without_the_obstacle_hits_it() {
    check_unconstrained_violates(&paper_rectangle(), -0.020);
}

#[test]
fn start_angles_miss_the_first_waypoint_slightly() {
    for scenario in [paper_circle(), paper_rectangle()] {
        let mut data = rnnik::kinematics::KinematicsData::new(&scenario.robot);
        rnnik::kinematics::forward_kinematics(&scenario.robot, &mut data, &scenario.q0);
        let miss = (scenario.positions[0].coords - data.tip.translation.vector).norm();
        assert!(miss > 1e-6 && miss < 2e-4, "{}: FK(q0) misses waypoint 0 by {miss}", scenario.name);
    }
}

#[test]
fn integrators_reach_the_same_quality() {
    // The joint angles may differ (a self-motion family), the quality may not.
    let scenario = paper_circle();
    let a = track(&scenario, IntegratorKind::Rosenbrock, true);
    let b = track(&scenario, IntegratorKind::Dopri5, true);
    for (ra, rb) in a.waypoints.iter().zip(&b.waypoints) {
        assert_eq!(ra.status, Status::Converged);
        assert_eq!(rb.status, Status::Converged);
        assert!(ra.residual <= 1e-12 && rb.residual <= 1e-12);
    }
    // The implicit integrator needs far fewer evaluations: the reason it is the default.
    let evals = |t: &Trajectory| t.waypoints.iter().map(|w| w.stats.rhs_evals).sum::<usize>();
    assert!(evals(&a) * 20 < evals(&b), "rosenbrock {} vs dopri5 {}", evals(&a), evals(&b));
}
