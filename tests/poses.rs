//! Pose targets: the orientation task and its Jacobian, free tool axes, tool and base frames,
//! pose tracking, unreachable orientations, cold pose solves with restarts, determinism.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::Rng;
use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rnnik::kinematics::{KinematicsData, forward_kinematics, point_position};
use rnnik::problem::tasks::{inverse_left_jacobian, log_so3};
use rnnik::problem::{Goal, Problem};
use rnnik::{IntegratorKind, IntegratorSettings, OrientationWeights, Robot, Solver, SolverSettings, Status, Target};

const PA10_GRIPPER: &str = include_str!("../crates/rnnik-core/data/pa10_gripper.urdf");

fn arms() -> Vec<Robot> {
    vec![
        Robot::pa10(),
        Robot::from_urdf_str(rnnik::model::PA10_URDF, None, "flange").unwrap(),
        Robot::from_urdf_str(PA10_GRIPPER, None, "palm").unwrap(),
    ]
}

fn random_rotation(rng: &mut Rng, min_angle: f64, max_angle: f64) -> Rotation3<f64> {
    let axis = loop {
        let v = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            break v.normalize();
        }
    };
    Rotation3::from_scaled_axis(axis * rng.range(min_angle, max_angle))
}

fn tool_pose(robot: &Robot, q: &[f64]) -> IsometryMatrix3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    data.tip
}

/// Task residual at `q` (first `rows` entries).
fn residual(problem: &Problem, q: &[f64], goal: &Goal) -> Vec<f64> {
    let mut eval = problem.evaluation();
    problem.evaluate(&mut eval, q, goal, false);
    eval.residual().iter().copied().collect()
}

/// Largest difference between the task Jacobian and central differences of the residual
/// (`r(q + dq) = r - J dq`, so `J = -dr/dq`).
fn jacobian_error(problem: &Problem, q: &[f64], goal: &Goal) -> f64 {
    let mut eval = problem.evaluation();
    problem.evaluate(&mut eval, q, goal, true);
    let jac = eval.task_jacobian().into_owned();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for i in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[i] += h;
        qm[i] -= h;
        let (rp, rm) = (residual(problem, &qp, goal), residual(problem, &qm, goal));
        for row in 0..jac.nrows() {
            let fd = -(rp[row] - rm[row]) / (2.0 * h);
            worst = worst.max((fd - jac[(row, i)]).abs());
        }
    }
    worst
}

#[test]
fn orientation_jacobian_matches_central_differences_small_and_large_angles() {
    let mut rng = Rng::new(17);
    let bands = [(1e-7, 1e-4), (1e-3, 1.0), (1.0, 2.5), (2.5, 3.0)];
    for robot in arms().into_iter().chain([Robot::from_urdf_str(
        include_str!("../crates/rnnik-core/data/ur5_like.urdf"),
        None,
        "tool0",
    )
    .unwrap()])
    {
        for weights in [[1.0, 1.0, 1.0], [0.3, 2.0, 0.7], [1.0, 1.0, 0.0], [0.0, 0.5, 1.5]] {
            let problem = Problem::new(robot.clone(), vec![], 0.0)
                .unwrap()
                .with_orientation_weights(OrientationWeights::new(weights).unwrap());
            let mut worst: f64 = 0.0;
            for k in 0..250 {
                let q = rng.configuration(&robot);
                let (lo, hi) = bands[k % bands.len()];
                let current = tool_pose(&robot, &q);
                let rotation = current.rotation * random_rotation(&mut rng, lo, hi);
                let goal = Goal { position: Point3::new(0.3, -0.2, 0.9), rotation: Some(rotation) };
                worst = worst.max(jacobian_error(&problem, &q, &goal));
            }
            assert!(worst < 2e-7, "{} weights {weights:?}: Jacobian off by {worst:e}", robot.name());
        }
    }
}

#[test]
fn plausible_but_wrong_jacobian_is_wrong_at_large_angles() {
    // -Jr^-1(e) R^T J_w differs from the true d e/dq away from 0: make sure the test above would
    // catch it (the two agree at e = 0 only).
    let e = Vector3::new(0.4, -1.1, 0.9);
    let left = inverse_left_jacobian(&e);
    let right = inverse_left_jacobian(&(-e)); // Jr^-1(e) = Jl^-1(-e)
    assert!((left - right).abs().max() > 0.3);
    assert!((inverse_left_jacobian(&Vector3::zeros()) - Matrix3::identity()).abs().max() == 0.0);
}

/// The left Jacobian of SO(3), closed form, for the test.
fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let k = phi.cross_matrix();
    Matrix3::identity()
        + k * ((1.0 - theta.cos()) / (theta * theta))
        + k * k * ((theta - theta.sin()) / (theta * theta * theta))
}

#[test]
fn log_and_inverse_left_jacobian_closed_forms_near_zero_and_pi() {
    let axis = Vector3::new(0.36, -0.48, 0.8);
    // Either side of the switch to the series (sine and angle 1e-2), and near pi, where the sine is
    // small again but the series does not apply.
    for angle in
        [1e-12, 1e-9, 1e-6, 1e-3, 5e-3, 0.0099, 0.0101, 0.02, 0.5, 2.0, 3.0, 3.1, 3.13, std::f64::consts::PI - 1e-7]
    {
        let phi = axis * angle;
        let back = log_so3(&Rotation3::from_scaled_axis(phi));
        assert!((back - phi).norm() <= 1e-15 + 1e-12 * angle, "angle {angle}: log off by {:e}", (back - phi).norm());
        if angle > 1e-4 {
            let product = inverse_left_jacobian(&phi) * left_jacobian(&phi);
            assert!((product - Matrix3::identity()).abs().max() < 1e-14, "angle {angle}: Jl^-1 Jl != I");
        }
    }
    // Small angles: exact to rounding, where acos((tr - 1) / 2) would lose half the digits.
    let tiny = Rotation3::from_scaled_axis(Vector3::new(3e-9, 0.0, 0.0));
    assert!((log_so3(&tiny).x - 3e-9).abs() < 1e-22);
    // At pi the angle is exact and the axis is one of the two opposite ones.
    let half_turn = log_so3(&Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    assert!((half_turn.norm() - std::f64::consts::PI).abs() < 1e-15);
    assert!(half_turn.x.abs() < 1e-15 && half_turn.y.abs() < 1e-15);
}

#[test]
fn a_free_tool_axis_ignores_rotation_about_it() {
    let robot = Robot::pa10();
    let mut rng = Rng::new(5);
    let free = Problem::new(robot.clone(), vec![], 0.0)
        .unwrap()
        .with_orientation_weights(OrientationWeights::new([1.0, 1.0, 0.0]).unwrap());
    for _ in 0..200 {
        let q = rng.configuration(&robot);
        let target = random_rotation(&mut rng, 0.0, 3.0);
        let spun = target * Rotation3::from_axis_angle(&Vector3::z_axis(), rng.range(-3.0, 3.0));
        let (mut a, mut b) = (free.evaluation(), free.evaluation());
        let p = Point3::new(0.5, 0.1, 0.6);
        free.evaluate(&mut a, &q, &Goal { position: p, rotation: Some(target) }, true);
        free.evaluate(&mut b, &q, &Goal { position: p, rotation: Some(spun) }, true);
        assert!((a.cost() - b.cost()).abs() < 1e-12, "cost changed: {} vs {}", a.cost(), b.cost());
        assert!((a.orientation_error() - b.orientation_error()).abs() < 1e-12);
    }
    // A zero weight on the z component of log(M) would not free the axis: with M = Rz(1) Rx(0.5)
    // the x and y components of log(M) change as the target spins about z.
    let m1 = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5);
    let m2 = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.0) * m1;
    let (l1, l2) = (log_so3(&m1), log_so3(&m2));
    assert!(((l1.x * l1.x + l1.y * l1.y) - (l2.x * l2.x + l2.y * l2.y)).abs() > 1e-2);
}

#[test]
fn tool_and_base_frames_compose_as_by_hand() {
    let robot = Robot::pa10();
    let tool =
        IsometryMatrix3::from_parts(Translation3::new(0.01, -0.02, 0.15), Rotation3::from_euler_angles(0.1, -0.4, 0.7));
    let base =
        IsometryMatrix3::from_parts(Translation3::new(1.0, 2.0, 0.5), Rotation3::from_euler_angles(0.0, 0.2, 1.3));
    let placed = robot.clone().with_tool(tool).unwrap().with_base(base).unwrap();
    let mut rng = Rng::new(3);
    let (mut plain, mut moved) = (KinematicsData::new(&robot), KinematicsData::new(&placed));
    for _ in 0..1000 {
        let q = rng.configuration(&robot);
        forward_kinematics(&robot, &mut plain, &q);
        forward_kinematics(&placed, &mut moved, &q);
        let expected = base * plain.tip * tool;
        assert!((expected.to_homogeneous() - moved.tip.to_homogeneous()).abs().max() < 1e-14);
        for segment in robot.segments() {
            let a = base * point_position(&plain, &segment.start);
            assert!((a - point_position(&moved, &segment.start)).norm() < 1e-14);
        }
    }
    // Reflections and non-finite transforms are refused.
    let bad = IsometryMatrix3::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), Rotation3::identity());
    assert!(robot.clone().with_tool(bad).is_err());
    // Targets and solutions then speak of the tool in the world: a pose from FK is reached.
    let solver = Solver::new(placed.clone(), vec![], SolverSettings::default()).unwrap();
    let q = rng.configuration(&placed);
    let target = tool_pose(&placed, &q);
    let q0: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
    let solution = solver.solve(target, &q0).unwrap();
    assert_eq!(solution.status, Status::Converged, "{solution:?}");
    assert!((solution.pose.translation.vector - target.translation.vector).norm() <= 1e-9);
}

#[test]
fn pose_circle_tracks_to_nanometres_and_nanoradians_within_the_speed_limits() {
    let scenario = rnnik::scenarios::paper_circle_pose();
    let targets = scenario.targets();
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        // DOPRI5 brings both errors to ~1e-12 here, but the noise an explicit step leaves at its
        // stability limit keeps its residual near 3e-12 (measured: every waypoint at the step cap
        // with tol 1e-12), so it gets a residual tolerance it can reach.
        let tol = if kind == IntegratorKind::Dopri5 { 1e-10 } else { 1e-12 };
        let settings = SolverSettings {
            integrator: IntegratorSettings { kind, tol, ..Default::default() },
            ..scenario.settings().unwrap()
        };
        let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
        let traj = solver.track(&targets, &scenario.q0, Some(scenario.dt)).unwrap();
        if kind == IntegratorKind::Dopri5 {
            // Creeping along the active constraint, two waypoints (76, 77) use up DOPRI5's step
            // cap (measured: 20,000 steps, errors 7e-6 and 1e-4 m); the cap is reported as such.
            assert!(traj.converged_count() >= 97, "{kind:?}: {} of {} converged", traj.converged_count(), traj.len());
            for w in traj.waypoints.iter().filter(|w| !w.converged()) {
                assert_eq!(w.status, Status::StepCap);
            }
            assert!(
                traj.waypoints
                    .iter()
                    .filter(|w| w.converged())
                    .all(|w| w.position_error <= 1e-9 && w.orientation_error <= 1e-9)
            );
            continue;
        }
        assert!(traj.all_converged(), "{kind:?}: {} of {} converged", traj.converged_count(), traj.len());
        assert!(traj.max_position_error() <= 1e-9, "{kind:?}: {:e} m", traj.max_position_error());
        assert!(traj.max_orientation_error() <= 1e-9, "{kind:?}: {:e} rad", traj.max_orientation_error());
        assert!(traj.min_clearance() >= scenario.safety_margin - 1e-9);
        // The constraint binds somewhere: the margin is reached, to 1e-6 m.
        assert!(traj.min_clearance() <= scenario.safety_margin + 1e-6, "{kind:?}: {}", traj.min_clearance());
        // Independent check of every waypoint from FK.
        let mut previous = scenario.q0.clone();
        let mut worst_speed: f64 = 0.0;
        for (k, row) in traj.q.row_iter().enumerate() {
            let q: Vec<f64> = row.iter().copied().collect();
            let pose = tool_pose(&scenario.robot, &q);
            let wanted = scenario.orientation.unwrap();
            let position_error = (pose.translation.vector - scenario.positions[k].coords).norm();
            let angle = log_so3(&(pose.rotation.inverse() * wanted)).norm();
            assert!(position_error <= 1e-9 && angle <= 1e-9, "waypoint {k}: {position_error:e} m, {angle:e} rad");
            for (i, joint) in scenario.robot.joints().iter().enumerate() {
                worst_speed = worst_speed.max((q[i] - previous[i]).abs() / (joint.velocity * scenario.dt));
            }
            previous = q;
        }
        assert!(worst_speed <= 1.0 + 1e-12, "{kind:?}: speed ratio {worst_speed}");
        // Without the speed box the same poses are reached with steps that break it.
        if kind == IntegratorKind::Rosenbrock {
            assert!(worst_speed > 0.99, "the speed box binds on this path: {worst_speed}");
        }
    }
}

#[test]
fn an_unreachable_orientation_is_target_not_reached_with_both_errors() {
    // At the top of the workspace only the stretched arm reaches: the flange then points up, so a
    // tool pointing sideways there cannot be had.
    let robot = Robot::pa10();
    let solver = Solver::new(robot.clone(), vec![], SolverSettings::default()).unwrap();
    // 0.993 m from the shoulder of a 1.0 m chain: the hand is within a few degrees of vertical.
    let top = Point3::new(0.0, 0.0, 1.31);
    let sideways = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let target = Isometry3::from_parts(Translation3::from(top.coords), sideways);
    let q0 = [0.1, 0.2, 0.0, 0.3, 0.0, 0.2, 0.0];
    let solution = solver.solve(target, &q0).unwrap();
    assert_eq!(solution.status, Status::TargetNotReached, "{solution:?}");
    assert!(solution.position_error > 1e-6 || solution.orientation_error > 1e-6);
    assert!(solution.orientation_error.is_finite() && solution.position_error.is_finite());
    assert!(solution.stats.rhs_evals < 2000, "{:?}", solution.stats);
    // The same position alone is reachable.
    let position = solver.solve(top, &q0).unwrap();
    assert_eq!(position.status, Status::Converged);
}

/// Reachable poses from FK of random configurations, solved cold from one start with restarts.
fn cold_pose_solves(robot: &Robot, count: usize, seed: u64) -> (usize, usize, usize) {
    let settings = SolverSettings { restarts: 16, seed: 1, ..Default::default() };
    let solver = Solver::new(robot.clone(), vec![], settings).unwrap();
    let mut rng = Rng::new(seed);
    let targets: Vec<Target> = (0..count).map(|_| tool_pose(robot, &rng.configuration(robot)).into()).collect();
    let q0: Vec<f64> = robot.joints().iter().map(|j| 0.0_f64.clamp(j.lower, j.upper)).collect();
    let solutions = solver.solve_many(&targets, &q0, None).unwrap();
    let mut converged = 0;
    let mut false_claims = 0;
    let mut restarted = 0;
    for (target, solution) in targets.iter().zip(&solutions) {
        let q: Vec<f64> = solution.q.iter().copied().collect();
        let pose = tool_pose(robot, &q);
        let Target::Pose(wanted) = target else { unreachable!() };
        let position_error = (pose.translation.vector - wanted.translation.vector).norm();
        let angle = log_so3(&(pose.rotation.inverse() * wanted.rotation.to_rotation_matrix())).norm();
        if solution.converged() {
            converged += 1;
            if position_error > 1e-9 || angle > 1e-9 {
                false_claims += 1;
            }
        }
        assert!((position_error - solution.position_error).abs() < 1e-12);
        assert!((angle - solution.orientation_error).abs() < 1e-9);
        if solution.attempts > 1 {
            restarted += 1;
        }
    }
    (converged, false_claims, restarted)
}

#[test]
fn cold_pose_solves_with_restarts_converge_on_every_seven_joint_arm() {
    for (k, robot) in arms().iter().enumerate() {
        let (converged, false_claims, restarted) = cold_pose_solves(robot, 1000, 40 + k as u64);
        assert_eq!(false_claims, 0, "{}: converged while out of tolerance", robot.name());
        assert!(converged >= 999, "{}: {converged} of 1000 converged ({restarted} restarted)", robot.name());
        // The restarts are what gets there: some solves needed them.
        assert!(restarted > 0, "{}: no solve restarted", robot.name());
    }
}

#[test]
fn restarted_batches_are_bit_identical_across_threads_and_splits() {
    let robot = Robot::pa10();
    let settings = SolverSettings { restarts: 8, seed: 99, ..Default::default() };
    let solver = Solver::new(robot.clone(), vec![rnnik::Sphere::new([0.5, 0.0, 0.6], 0.1).into()], settings).unwrap();
    let mut rng = Rng::new(8);
    let targets: Vec<Target> = (0..300)
        .map(|k| {
            let pose = tool_pose(&robot, &rng.configuration(&robot));
            if k % 2 == 0 { pose.into() } else { Point3::from(pose.translation.vector).into() }
        })
        .collect();
    let q0 = [0.0; 7];
    let reference = solver.solve_many(&targets, &q0, Some(1)).unwrap();
    // Printed, not compared with ==: the swept bound is NaN without the check.
    let strip = |s: &rnnik::Solution| {
        let mut s = s.clone();
        s.diagnostics.solve_time = 0.0;
        format!("{s:?}")
    };
    for threads in [Some(2), Some(3), None] {
        let other = solver.solve_many(&targets, &q0, threads).unwrap();
        assert!(reference.iter().zip(&other).all(|(a, b)| strip(a) == strip(b)), "threads {threads:?}");
    }
    let (first, second) = targets.split_at(137);
    let mut split = solver.solve_many(first, &q0, Some(2)).unwrap();
    split.extend(solver.solve_many(second, &q0, Some(2)).unwrap());
    assert!(reference.iter().zip(&split).all(|(a, b)| strip(a) == strip(b)));
    for (k, target) in targets.iter().enumerate().step_by(7) {
        assert_eq!(strip(&solver.solve(*target, &q0).unwrap()), strip(&reference[k]));
    }
    assert!(reference.iter().any(|s| s.attempts > 1), "no restart was exercised");
}

#[test]
fn rotations_in_are_checked() {
    let mut m = [0.0; 16];
    m[0] = 1.0;
    m[5] = -1.0;
    m[10] = 1.0;
    m[15] = 1.0; // det -1: a reflection
    let e = Target::from_row_major(&m, "targets", Some(4)).unwrap_err();
    assert!(e.to_string().contains("reflection") && e.to_string().contains("targets`[4]"), "{e}");
    m[5] = 1.0;
    m[12] = 0.5; // bad last row
    let e = Target::from_row_major(&m, "targets", Some(0)).unwrap_err();
    assert!(e.to_string().contains("last row"), "{e}");
    m[12] = 0.0;
    m[1] = 1e-3; // not orthonormal
    let e = Target::from_row_major(&m, "target", None).unwrap_err();
    assert!(e.to_string().contains("orthonormal"), "{e}");
    m[1] = 1e-8; // within tolerance: projected onto SO(3)
    let Target::Pose(p) = Target::from_row_major(&m, "target", None).unwrap() else { unreachable!() };
    let r = p.rotation.to_rotation_matrix();
    assert!((r.matrix().transpose() * r.matrix() - Matrix3::identity()).abs().max() < 1e-15);
    // Two or three zero orientation weights are refused.
    assert!(OrientationWeights::new([0.0, 0.0, 1.0]).is_err());
    assert!(OrientationWeights::new([1.0, -1.0, 1.0]).is_err());
}

#[test]
fn results_and_models_round_trip_through_the_core_format() {
    let scenario = rnnik::scenarios::paper_circle_pose();
    let robot = scenario
        .robot
        .clone()
        .with_tool(IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, 0.1), Rotation3::identity()))
        .unwrap();
    let solver =
        Solver::new(robot.clone(), scenario.obstacles.clone(), SolverSettings { restarts: 3, ..Default::default() })
            .unwrap();
    let back = Solver::from_bytes(&solver.to_bytes()).unwrap();
    assert_eq!(back, solver);
    assert_eq!(Robot::from_bytes(&robot.to_bytes()).unwrap(), robot);
    let traj = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), SolverSettings::default())
        .unwrap()
        .track(&scenario.targets(), &scenario.q0, Some(scenario.dt))
        .unwrap();
    // Printed, not compared with ==: the swept bound is NaN without the check.
    assert_eq!(format!("{:?}", rnnik::Trajectory::from_bytes(&traj.to_bytes()).unwrap()), format!("{traj:?}"));
    let solution = solver.solve(scenario.targets()[3], &scenario.q0).unwrap();
    assert_eq!(format!("{:?}", rnnik::Solution::from_bytes(&solution.to_bytes()).unwrap()), format!("{solution:?}"));
    // Bytes of one kind are not read as another.
    assert!(rnnik::Trajectory::from_bytes(&solution.to_bytes()).is_err());
}
