//! Solver behaviour beyond the paper's scenes: speed and joint limits that bind, unreachable
//! targets, starts inside obstacles, bad input, pinned integrator statistics, batch solving.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use nalgebra::Point3;
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::scenarios::paper_circle;
use rnnik::{
    Error, InputError, IntegratorKind, IntegratorSettings, Robot, SettingsError, Solver, SolverSettings, Sphere, Status,
};

fn settings(kind: IntegratorKind) -> SolverSettings {
    SolverSettings { integrator: IntegratorSettings { kind, ..Default::default() }, ..Default::default() }
}

fn flange(robot: &Robot, q: &[f64]) -> Point3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    Point3::from(data.tip.translation.vector)
}

fn deg(values: [f64; 7]) -> Vec<f64> {
    values.iter().map(|v| v.to_radians()).collect()
}

/// Largest |dq_i| / (v_i dt) along a path that starts at `q0`.
fn speed_ratio(robot: &Robot, q0: &[f64], q: &nalgebra::DMatrix<f64>, dt: f64) -> f64 {
    let mut previous = q0.to_vec();
    let mut worst: f64 = 0.0;
    for row in q.row_iter() {
        for (i, joint) in robot.joints().iter().enumerate() {
            worst = worst.max((row[i] - previous[i]).abs() / (joint.velocity * dt));
            previous[i] = row[i];
        }
    }
    worst
}

#[test]
fn the_circle_in_one_second_is_held_to_the_speed_limits() {
    // Ten times faster than the paper: the path asks for about 2.7 times the joints' speed limits.
    let scenario = paper_circle();
    let dt = 0.01;
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings(kind)).unwrap();
        let held = solver.track(&scenario.positions, &scenario.q0, Some(dt)).unwrap();
        let ratio = speed_ratio(&scenario.robot, &scenario.q0, &held.q, dt);
        assert!(ratio <= 1.0 + 1e-12, "{kind:?}: speed ratio {ratio} with the speed box");
        assert!(ratio > 0.999, "{kind:?}: the speed box never bound ({ratio})");
        // Waypoints the arm cannot keep up with say so; none is silently fine.
        for report in &held.waypoints {
            if report.status == Status::Converged {
                assert!(report.position_error <= 1e-9);
            } else {
                assert!(report.status != Status::Infeasible, "{kind:?}: clearance lost");
            }
            assert!(report.min_clearance >= scenario.safety_margin - 1e-9);
        }
        // Without the speed box (no dt) the same path breaks the limits.
        let free = solver.track(&scenario.positions, &scenario.q0, None).unwrap();
        assert!(free.all_converged());
        let ratio = speed_ratio(&scenario.robot, &scenario.q0, &free.q, dt);
        assert!(ratio > 2.0, "{kind:?}: without the box the speed ratio is only {ratio}");
    }
}

/// The PA-10 made planar: joints 3, 5, 7 locked at 0 and joint 1 limited to +-10 deg, so the
/// flange's azimuth is joint 1's angle.
fn planar_pa10(joint1_limit_deg: f64) -> Robot {
    let base = Robot::pa10();
    let mut joints = base.joints().to_vec();
    joints[0].lower = -joint1_limit_deg.to_radians();
    joints[0].upper = joint1_limit_deg.to_radians();
    for i in [2, 4, 6] {
        joints[i].lower = 0.0;
        joints[i].upper = 0.0;
    }
    Robot::from_parts("planar_pa10", joints, *base.tip(), base.segments().to_vec()).unwrap()
}

#[test]
fn a_target_reachable_only_at_a_joint_limit_is_reached_there() {
    let robot = planar_pa10(10.0);
    let limit = 10f64.to_radians();
    let target = flange(&robot, &deg([10.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0]));
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        let solver = Solver::new(robot.clone(), Vec::new(), settings(kind)).unwrap();
        let solution = solver.solve(target, &[0.0; 7]).unwrap();
        assert_eq!(solution.status, Status::Converged, "{kind:?}: {solution:?}");
        assert!(solution.position_error <= 1e-9);
        assert!((solution.q[0] - limit).abs() <= 1e-9, "{kind:?}: joint 1 at {} not at its limit", solution.q[0]);
        assert!(solution.q[0] <= limit);
    }
}

#[test]
fn a_target_beyond_a_joint_limit_is_not_reached_and_the_limit_holds() {
    let robot = planar_pa10(10.0);
    let limit = 10f64.to_radians();
    let target = flange(&robot, &deg([20.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0]));
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        let solver = Solver::new(robot.clone(), Vec::new(), settings(kind)).unwrap();
        let solution = solver.solve(target, &[0.0; 7]).unwrap();
        assert_eq!(solution.status, Status::TargetNotReached, "{kind:?}: {solution:?}");
        assert!(!solution.converged());
        assert_eq!(solution.q[0], limit, "{kind:?}: joint 1 should rest exactly on its limit");
        assert!(solution.position_error > 0.01);
        assert!(solution.stationarity <= 1e-10);
    }
    // With the limit removed the same solve goes past it: the box is what held it.
    let wide = planar_pa10(177.0);
    let solution = Solver::new(wide, Vec::new(), SolverSettings::default()).unwrap().solve(target, &[0.0; 7]).unwrap();
    assert_eq!(solution.status, Status::Converged);
    assert!(solution.q[0] > limit + 0.1, "joint 1 at {}", solution.q[0]);
}

#[test]
fn an_unreachable_target_gets_an_honest_status_quickly() {
    let robot = Robot::pa10();
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        let solver = Solver::new(robot.clone(), Vec::new(), settings(kind)).unwrap();
        let solution = solver.solve(Point3::new(2.0, 0.5, 1.0), &deg([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0])).unwrap();
        assert_eq!(solution.status, Status::TargetNotReached, "{kind:?}: {solution:?}");
        // Fully stretched towards the target: |flange - shoulder| = 0.45 + 0.48 + 0.07.
        let reach = (solution.position() - Point3::new(0.0, 0.0, 0.317)).norm();
        assert!((reach - 1.0).abs() < 1e-6, "{kind:?}: reach {reach}");
        let cap = match kind {
            IntegratorKind::Rosenbrock => 100,
            IntegratorKind::Dopri5 => 20_000,
        };
        println!("{kind:?}: {:?} in {:.1} us", solution.stats, solution.solve_time * 1e6);
        assert!(solution.stats.rhs_evals < cap, "{kind:?}: {} evaluations", solution.stats.rhs_evals);
    }
}

#[test]
fn a_start_inside_the_obstacle_is_allowed_and_reported() {
    let robot = Robot::pa10();
    let q0 = deg([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0]);
    let mut data = KinematicsData::new(&robot);
    forward_kinematics(&robot, &mut data, &q0);
    let elbow = rnnik::kinematics::point_position(&data, &robot.segments()[1].start);
    let sphere = Sphere::new([elbow.x + 0.02, elbow.y, elbow.z], 0.08);
    let target = flange(&robot, &q0);
    let solver = Solver::new(robot, vec![sphere.into()], SolverSettings::default()).unwrap();
    let solution = solver.solve(target, &q0).unwrap();
    // Either it left the sphere and met everything, or it says which constraint it could not meet.
    match solution.status {
        Status::Converged => assert!(solution.min_clearance >= 0.01 - 1e-9),
        Status::Infeasible => assert!(solution.max_violation > 1e-9),
        other => assert!(solution.max_violation <= 1e-9, "{other:?} yet violated by {}", solution.max_violation),
    }
    assert_eq!(solution.status, Status::Converged, "{solution:?}");
}

#[test]
fn a_step_cap_is_reported_as_such() {
    let scenario = paper_circle();
    let mut capped = settings(IntegratorKind::Dopri5);
    capped.integrator.max_steps = 5;
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), capped).unwrap();
    let solution = solver.solve(scenario.positions[0], &scenario.q0).unwrap();
    assert_eq!(solution.status, Status::StepCap);
    assert_eq!(solution.stats.steps + solution.stats.rejected, 5);
}

#[test]
fn integrator_statistics_are_pinned() {
    // Step-control regressions change these counts; a change here must be explained.
    let scenario = paper_circle();
    let solve = |kind| {
        let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings(kind)).unwrap();
        solver.solve(scenario.positions[0], &scenario.q0).unwrap().stats
    };
    let rosenbrock = solve(IntegratorKind::Rosenbrock);
    let dopri5 = solve(IntegratorKind::Dopri5);
    println!("rosenbrock {rosenbrock:?}\ndopri5 {dopri5:?}");
    assert_eq!((rosenbrock.steps, rosenbrock.rejected, rosenbrock.rhs_evals), PINNED_ROSENBROCK);
    assert_eq!((dopri5.steps, dopri5.rejected, dopri5.rhs_evals), PINNED_DOPRI5);
}

/// (accepted steps, rejected steps, RHS evaluations) for waypoint 0 of the paper's circle.
const PINNED_ROSENBROCK: (usize, usize, usize) = (2, 0, 3);
const PINNED_DOPRI5: (usize, usize, usize) = (86, 2, 530);

#[test]
fn bad_input_is_an_error_that_names_it() {
    let robot = Robot::pa10();
    let solver =
        Solver::new(robot.clone(), vec![Sphere::new([0.6, 0.0, 0.5], 0.1).into()], SolverSettings::default()).unwrap();
    let q0 = vec![0.1; 7];
    let target = Point3::new(0.5, 0.0, 0.6);
    let message = |e: Error| e.to_string();

    let e = solver.solve(Point3::new(f64::NAN, 0.0, 0.0), &q0).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::NonFinite { name: "target", index: 0, .. })), "{e:?}");
    let e = solver.solve(Point3::new(0.0, f64::INFINITY, 0.0), &q0).unwrap_err();
    assert!(message(e).contains("target"));
    let e = solver.solve(target, &[0.0; 6]).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::SizeMismatch { name: "q0", got: 6, expected: 7 })), "{e:?}");
    let e = solver.solve(target, &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::OutsideLimits { index: 1, .. })), "{e:?}");
    assert!(message(e).contains("joint2"));
    let e = solver.solve(target, &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::NonFinite { name: "q0", index: 1, .. })), "{e:?}");

    let waypoints = [target, Point3::new(0.5, f64::NAN, 0.6)];
    let e = solver.track(&waypoints, &q0, Some(0.1)).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::NonFinite { name: "waypoints", index: 4, .. })), "{e:?}");
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let e = solver.track(&[target], &q0, Some(dt)).unwrap_err();
        assert!(matches!(e, Error::Input(InputError::OutOfRange { name: "dt", .. })), "dt {dt}: {e:?}");
    }

    let e = Solver::new(robot.clone(), vec![Sphere::new([0.0, 0.0, 0.0], -0.1).into()], SolverSettings::default())
        .unwrap_err();
    assert!(
        matches!(&e, Error::Input(InputError::InvalidShape { index: Some(0), field, .. }) if field == "radius"),
        "{e:?}"
    );
    let e = Solver::new(robot.clone(), vec![Sphere::new([0.0, f64::NAN, 0.0], 0.1).into()], SolverSettings::default())
        .unwrap_err();
    assert!(
        matches!(&e, Error::Input(InputError::InvalidShape { index: Some(0), field, .. }) if field == "center"),
        "{e:?}"
    );
    let e = Solver::new(robot.clone(), Vec::new(), SolverSettings { safety_margin: -0.01, ..Default::default() })
        .unwrap_err();
    assert!(matches!(e, Error::Settings(SettingsError::Invalid { field: "safety_margin", .. })), "{e:?}");
    let mut bad = SolverSettings::default();
    bad.integrator.tol = 0.0;
    let e = Solver::new(robot.clone(), Vec::new(), bad).unwrap_err();
    assert!(matches!(e, Error::Settings(SettingsError::Invalid { field: "tol", .. })), "{e:?}");
    assert!(matches!(IntegratorKind::from_name("rk4"), Err(SettingsError::UnknownIntegrator { .. })));

    let e = solver.solve_many(&[target], &[0.0; 5], None).unwrap_err();
    assert!(matches!(e, Error::Input(InputError::SizeMismatch { name: "q0s", .. })), "{e:?}");
    let e = solver.solve_many(&[target], &q0, Some(0)).unwrap_err();
    assert!(matches!(e, Error::Settings(SettingsError::Invalid { field: "threads", .. })), "{e:?}");
}

#[test]
fn solve_many_matches_one_by_one_whatever_the_thread_count() {
    let scenario = paper_circle();
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), SolverSettings::default()).unwrap();
    let mut rng = common::Rng::new(3);
    let targets: Vec<Point3<f64>> =
        (0..64).map(|_| flange(&scenario.robot, &rng.configuration(&scenario.robot))).collect();
    let one_by_one: Vec<_> = targets.iter().map(|t| solver.solve(t, &scenario.q0).unwrap()).collect();
    for threads in [Some(1), Some(2), Some(3), None] {
        let batch = solver.solve_many(&targets, &scenario.q0, threads).unwrap();
        assert_eq!(batch.len(), targets.len());
        for (a, b) in batch.iter().zip(&one_by_one) {
            // Bit-identical apart from the wall time.
            assert_eq!(a.q, b.q);
            assert_eq!(a.multipliers, b.multipliers);
            assert_eq!(a.status, b.status);
            assert_eq!(a.stats, b.stats);
            assert_eq!(a.residual.to_bits(), b.residual.to_bits());
            assert_eq!(a.position_error.to_bits(), b.position_error.to_bits());
        }
    }
    // Per-target seeds are taken in order.
    let seeds: Vec<f64> =
        (0..targets.len()).flat_map(|k| if k % 2 == 0 { scenario.q0.clone() } else { vec![0.0; 7] }).collect();
    let batch = solver.solve_many(&targets, &seeds, Some(2)).unwrap();
    for (k, solution) in batch.iter().enumerate() {
        let seed = if k % 2 == 0 { scenario.q0.clone() } else { vec![0.0; 7] };
        assert_eq!(solution.q, solver.solve(targets[k], &seed).unwrap().q);
    }
}

#[test]
fn the_same_inputs_give_bit_identical_tracks() {
    let scenario = paper_circle();
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), SolverSettings::default()).unwrap();
    let a = solver.track(&scenario.positions, &scenario.q0, Some(scenario.dt)).unwrap();
    let mut workspace = solver.workspace();
    let mut b = rnnik::Trajectory::with_capacity(0, 7, 3);
    // A workspace that has already solved something else must not change the result.
    solver.solve_with(&mut workspace, Point3::new(0.3, 0.3, 0.3), &[0.0; 7], &mut solver.empty_solution()).unwrap();
    solver.track_with(&mut workspace, &scenario.positions, &scenario.q0, Some(scenario.dt), &mut b).unwrap();
    assert_eq!(a.q, b.q);
    assert_eq!(a.multipliers, b.multipliers);
}

#[test]
fn cold_solves_from_one_seed_reach_random_reachable_targets() {
    // The bar: at least 99.5 % of random reachable targets from a single fixed seed,
    // error below 1e-6 m, inside the limits. Measured: all 1,000 converge to 1e-9 m.
    let robot = Robot::pa10();
    let solver = Solver::new(robot.clone(), Vec::new(), SolverSettings::default()).unwrap();
    let seed = deg([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0]);
    let mut rng = common::Rng::new(2024);
    let mut workspace = solver.workspace();
    let mut solution = solver.empty_solution();
    let mut reached = 0;
    let mut evals = Vec::new();
    for _ in 0..1_000 {
        let target = flange(&robot, &rng.configuration(&robot));
        solver.solve_with(&mut workspace, target, &seed, &mut solution).unwrap();
        let inside = robot.joints().iter().zip(solution.q.iter()).all(|(j, &q)| q >= j.lower && q <= j.upper);
        if solution.converged() && solution.position_error < 1e-6 && inside {
            reached += 1;
        }
        evals.push(solution.stats.rhs_evals);
    }
    evals.sort_unstable();
    println!("reached {reached}/1000, rhs evaluations median {} max {}", evals[500], evals[999]);
    assert!(reached >= 995, "only {reached} of 1000 cold solves reached their target");
    assert!(evals[500] <= 15, "median {} evaluations per cold solve", evals[500]);
}

#[test]
fn an_attempt_a_restart_follows_gives_up_early_and_the_last_does_not() {
    // An unreachable target: every attempt ends short of it. With 4 restarts the first 4 give up
    // after 25 steps (still metres away), so the 5 attempts cost at most 4 x 26 steps more than
    // the last one alone, which runs to its equilibrium as a solve without restarts does.
    let robot = Robot::pa10();
    let target = Point3::new(2.0, 0.5, 1.0);
    let q0 = deg([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0]);
    let restarted = SolverSettings { restarts: 4, ..Default::default() };
    let solution = Solver::new(robot.clone(), Vec::new(), restarted).unwrap().solve(target, &q0).unwrap();
    assert_eq!(solution.attempts, 5);
    assert_eq!(solution.status, Status::TargetNotReached, "{solution:?}");
    // The last attempt is a plain solve from the 4th restart's start.
    let alone = Solver::new(robot.clone(), Vec::new(), SolverSettings::default()).unwrap();
    let mut start = vec![0.0; 7];
    rnnik::tracking::restart_start(&robot, 0, 4, &mut start);
    let last = alone.solve(target, &start).unwrap();
    let steps = |s: &rnnik::Solution| s.stats.steps + s.stats.rejected;
    println!("5 attempts: {} steps; the last alone: {}", steps(&solution), steps(&last));
    assert!(steps(&solution) <= steps(&last) + 4 * 26, "{} vs {}", steps(&solution), steps(&last));
    assert!(steps(&solution) > steps(&last) + 4 * 20, "the exploratory attempts ran: {}", steps(&solution));
}
