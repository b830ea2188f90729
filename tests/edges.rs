//! Honest statuses at the edges: targets on the workspace boundary (the stretched arm, a singular
//! Jacobian) say why they stop, and `alpha` changes no status.
#![allow(clippy::unwrap_used)]

mod common;

use common::Rng;
use nalgebra::Point3;
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::{Robot, Solver, SolverSettings, Status, StopReason, Target};

fn flange(robot: &Robot, q: &[f64]) -> Point3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    Point3::from(data.tip.translation.vector)
}

#[test]
fn targets_on_the_workspace_boundary_stop_as_singular_not_as_a_plain_equilibrium() {
    let robot = Robot::pa10();
    let solver = Solver::new(robot.clone(), vec![], SolverSettings::default()).unwrap();
    let mut rng = Rng::new(11);
    let mut singular = 0;
    for _ in 0..100 {
        // The stretched arm (elbow and wrist straight): reach 1.0 m from the shoulder, the edge.
        let mut q = rng.configuration(&robot);
        q[3] = 0.0;
        q[5] = 0.0;
        let target = flange(&robot, &q);
        let reach = (target - Point3::new(0.0, 0.0, 0.317)).norm();
        assert!((reach - 1.0).abs() < 1e-12);
        let start = [0.1, 0.4, 0.0, 0.8, 0.0, 0.5, 0.0];
        let s = solver.solve(target, &start).unwrap();
        match s.status {
            Status::Converged => assert!(s.position_error <= 1e-9),
            Status::TargetNotReached => {
                assert!(matches!(s.stop, StopReason::Singular { .. }), "{:?}", s.stop);
                assert!(s.position_error < 1e-6, "{}", s.position_error);
                singular += 1;
            }
            other => assert!(matches!(other, Status::Stalled), "{other:?}"),
        }
    }
    assert!(singular > 50, "only {singular} of 100 stopped as singular");
}

#[test]
fn alpha_changes_no_status() {
    let robot = Robot::pa10();
    let mut rng = Rng::new(5);
    let targets: Vec<Target> = (0..200).map(|_| flange(&robot, &rng.configuration(&robot)).into()).collect();
    let q0: Vec<f64> = [10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0].iter().map(|d: &f64| d.to_radians()).collect();
    for alpha in [1e-8, 1e-6, 1e-3, 1.0, 1e3] {
        let solver = Solver::new(robot.clone(), vec![], SolverSettings { alpha, ..Default::default() }).unwrap();
        let solutions = solver.solve_many(&targets, &q0, None).unwrap();
        let converged = solutions.iter().filter(|s| s.converged()).count();
        assert_eq!(converged, 200, "alpha {alpha}: {converged} of 200 converged");
        assert!(solutions.iter().all(|s| s.position_error <= 1e-9));
    }
}

#[test]
fn dopri5_at_the_workspace_boundary_says_why_it_stops() {
    let robot = Robot::pa10();
    let settings = SolverSettings {
        integrator: rnnik::IntegratorSettings { kind: rnnik::IntegratorKind::Dopri5, ..Default::default() },
        ..Default::default()
    };
    let solver = Solver::new(robot.clone(), vec![], settings).unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..3 {
        let mut q = rng.configuration(&robot);
        q[3] = 0.0;
        q[5] = 0.0;
        let s = solver.solve(flange(&robot, &q), &[0.1, 0.4, 0.0, 0.8, 0.0, 0.5, 0.0]).unwrap();
        // Not a bare cap: the cap was reached creeping towards a singular configuration.
        assert!(matches!(s.stop, StopReason::Singular { .. }), "{:?} ({:?})", s.stop, s.stats);
        assert!(s.position_error < 1e-3);
        assert_eq!(s.status, Status::TargetNotReached);
    }
}
