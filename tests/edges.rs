//! Honest statuses at the edges: targets on the workspace boundary (the stretched arm, a singular
//! Jacobian) say why they stop, and `alpha` changes no status; a large self margin removes no
//! pair, far targets and placements are refused, and the swept bound is a lower bound in every
//! status.
#![allow(clippy::unwrap_used)]

mod common;

use common::Rng;
use nalgebra::{IsometryMatrix3, Point3, Translation3};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::problem::Exclusion;
use rnnik::{
    Error, InputError, ModelError, Robot, Solver, SolverSettings, Sphere, Status, StopReason, SweptStatus, Target,
};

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

fn self_pairs(solver: &Solver) -> Vec<(String, String)> {
    let problem = solver.problem();
    problem.pairs()[problem.obstacle_pair_count()..].iter().map(|p| problem.pair_name(p)).collect()
}

#[test]
fn a_large_self_margin_removes_no_pair() {
    let robot = Robot::pa10();
    let pairs_at = |self_margin: f64| {
        let settings = SolverSettings { self_collision: true, self_margin, ..Default::default() };
        Solver::new(robot.clone(), vec![], settings).unwrap()
    };
    let reference = pairs_at(0.01);
    let names = self_pairs(&reference);
    assert!(names.contains(&("upper_arm".into(), "hand".into())), "{names:?}");
    for self_margin in [0.5, 1.0, 10.0] {
        let solver = pairs_at(self_margin);
        assert_eq!(self_pairs(&solver), names, "self_margin {self_margin}");
        let problem = solver.problem();
        assert!(problem.excluded_pairs().iter().all(|(_, why)| *why != Exclusion::NeverApart), "{self_margin}");
    }
    // No configuration holds upper_arm and hand a metre apart (they share the elbow's reach), so
    // with that margin the constraint is violated, and the status says so rather than `converged`.
    let solver = pairs_at(1.0);
    let q0 = [0.0, 0.3, 0.0, 0.9, 0.0, 0.5, 0.0];
    let s = solver.solve(flange(&robot, &[0.1, 0.4, 0.0, 1.0, 0.0, 0.6, 0.0]), &q0).unwrap();
    assert!(!s.converged(), "{:?}", s.status);
    assert!(s.max_violation > 0.1, "{}", s.max_violation);
    assert_eq!(s.status, Status::Infeasible, "{:?}", s.stop);
}

#[test]
fn capsules_that_always_overlap_are_never_apart_whatever_the_margin() {
    // Fat links overlap everywhere: their pairs cannot separate, at any margin.
    let mut robot = Robot::pa10();
    robot.set_link_radius(0.6).unwrap();
    robot.set_segment_radius("base", 0.6).unwrap();
    for self_margin in [0.0, 0.01, 1.0] {
        let settings = SolverSettings { self_collision: true, self_margin, ..Default::default() };
        let solver = Solver::new(robot.clone(), vec![], settings).unwrap();
        let never: Vec<_> =
            solver.problem().excluded_pairs().iter().filter(|(_, w)| *w == Exclusion::NeverApart).collect();
        assert!(!never.is_empty(), "self_margin {self_margin}");
        assert!(self_pairs(&solver).is_empty(), "{:?}", self_pairs(&solver));
    }
}

#[test]
fn placements_beyond_the_coordinate_bound_are_refused() {
    let at = |z: f64| IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, z), Default::default());
    let err = Robot::pa10().with_tool(at(1e12)).unwrap_err();
    assert!(
        matches!(&err, ModelError::InvalidGeometry { joint, field: "translation", .. } if joint == "tool"),
        "{err:?}"
    );
    assert!(err.to_string().contains("translation") && err.to_string().contains("1e12"), "{err}");
    let err = Robot::pa10().with_base(at(-2e6)).unwrap_err();
    assert!(
        matches!(&err, ModelError::InvalidGeometry { joint, field: "translation", .. } if joint == "base"),
        "{err:?}"
    );
    // A placed robot still solves within the bound.
    let robot = Robot::pa10().with_base(at(1e5)).unwrap();
    let solver = Solver::new(robot.clone(), vec![], SolverSettings::default()).unwrap();
    let target = flange(&robot, &[0.2, 0.5, 0.0, 0.9, 0.0, 0.6, 0.0]);
    assert!(solver.solve(target, &[0.1, 0.4, 0.0, 0.8, 0.0, 0.5, 0.0]).unwrap().position_error.is_finite());
}

#[test]
fn far_targets_are_refused_naming_the_row() {
    let solver = Solver::new(Robot::pa10(), vec![], SolverSettings::default()).unwrap();
    let q0 = [0.1, 0.4, 0.0, 0.8, 0.0, 0.5, 0.0];
    let err = solver.solve(Point3::new(1e155, 0.0, 0.5), &q0).unwrap_err();
    assert!(matches!(err, Error::Input(InputError::OutOfScale { row: Some(0), .. })), "{err:?}");
    let mut waypoints: Vec<Target> = (0..5).map(|k| Point3::new(0.3, 0.1 * k as f64, 0.6).into()).collect();
    waypoints[3] = Point3::new(0.3, 0.0, -2e6).into();
    let err = solver.track(&waypoints, &q0, Some(0.1)).unwrap_err();
    assert!(matches!(err, Error::Input(InputError::OutOfScale { name: "waypoints", row: Some(3), .. })), "{err:?}");
    assert!(err.to_string().contains("`waypoints`[3] has z = -2e6"), "{err}");
    let pose = nalgebra::Isometry3::translation(0.0, 1e7, 0.0);
    let err = solver.solve_many(&[Target::from(pose)], &q0, None).unwrap_err();
    assert!(matches!(err, Error::Input(InputError::OutOfScale { name: "targets", row: Some(0), .. })), "{err:?}");
    // At the bound the target is accepted, reported unreachable with a finite error.
    let s = solver.solve(Point3::new(1e6, 0.0, 0.5), &q0).unwrap();
    assert!(s.position_error.is_finite() && s.position_error > 9e5, "{}", s.position_error);
}

#[test]
fn the_swept_bound_is_a_lower_bound_in_every_status() {
    let scenario = rnnik::scenarios::workcell();
    let settings = SolverSettings { self_collision: true, ..Default::default() };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
    let mut rng = Rng::new(44);
    let mut kinematics = KinematicsData::new(&scenario.robot);
    let mut out = nalgebra::DVector::zeros(solver.problem().constraint_count());
    let mut seen = [0usize; 3];
    for k in 0..150 {
        let qa = rng.configuration(&scenario.robot);
        let step = [0.1, 0.4, 1.2][k % 3];
        let qb: Vec<f64> = qa
            .iter()
            .zip(scenario.robot.joints())
            .map(|(q, j)| (q + rng.range(-step, step)).clamp(j.lower, j.upper))
            .collect();
        let path: Vec<f64> = qa.iter().chain(&qb).copied().collect();
        let report = solver.certify_path(&path).unwrap()[0];
        let (mut truth, mut at) = (f64::INFINITY, 0.0);
        for s in 0..=1000 {
            let t = s as f64 / 1000.0;
            let q: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| a + t * (b - a)).collect();
            solver.problem().clearances(&mut kinematics, &q, &mut out);
            if out.min() < truth {
                (truth, at) = (out.min(), t);
            }
        }
        let index = match report.status {
            SweptStatus::Clear => 0,
            SweptStatus::Contact => 1,
            SweptStatus::Undecided => 2,
            SweptStatus::Off => unreachable!(),
        };
        seen[index] += 1;
        assert!(
            report.bound <= truth + 1e-12,
            "{:?}: bound {} > dense minimum {truth} at {at}",
            report.status,
            report.bound
        );
        assert!(report.bound <= report.witness_clearance, "{report:?}");
        assert!(report.witness_clearance >= truth - 1e-12, "{report:?}: witness below the dense minimum {truth}");
        assert!((0.0..=1.0).contains(&report.witness), "{report:?}");
        // The witness is a clearance the motion does reach.
        let q: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| a + report.witness * (b - a)).collect();
        solver.problem().clearances(&mut kinematics, &q, &mut out);
        assert_eq!(out.min(), report.witness_clearance, "{report:?}");
        match report.status {
            SweptStatus::Clear => assert!(report.bound >= 0.0),
            SweptStatus::Contact => assert!(report.witness_clearance < 0.0 && report.bound < 0.0),
            _ => assert!(report.bound < 0.0),
        }
    }
    println!("clear, contact, undecided: {seen:?}");
    assert!(seen[0] > 10 && seen[1] > 10 && seen[2] > 0, "clear, contact, undecided: {seen:?}");
}

#[test]
fn a_contact_bound_lies_below_the_touching_sample() {
    // A small sphere on the path of the forearm's middle: only samples inside the motion touch
    // it, and the bound must still cover the stretch of the motion the samples skip.
    let robot = Robot::pa10();
    let qa = [0.0, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0];
    let qb = [1.0, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0];
    let mut data = KinematicsData::new(&robot);
    let mid = [0.5, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0];
    forward_kinematics(&robot, &mut data, &mid);
    let forearm = &robot.segments()[1];
    let e = rnnik::kinematics::point_position(&data, &forearm.start);
    let w = rnnik::kinematics::point_position(&data, &forearm.end);
    let c = Point3::from((e.coords + w.coords) / 2.0);
    let solver =
        Solver::new(robot.clone(), vec![Sphere::new([c.x, c.y, c.z], 0.08).into()], SolverSettings::default()).unwrap();
    let path: Vec<f64> = qa.iter().chain(&qb).copied().collect();
    let report = solver.certify_path(&path).unwrap()[0];
    assert_eq!(report.status, SweptStatus::Contact, "{report:?}");
    let mut out = nalgebra::DVector::zeros(solver.problem().constraint_count());
    let truth = (0..=2000)
        .map(|s| {
            let t = s as f64 / 2000.0;
            let q: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| a + t * (b - a)).collect();
            solver.problem().clearances(&mut data, &q, &mut out);
            out.min()
        })
        .fold(f64::INFINITY, f64::min);
    // The deepest point (-0.08 m, the sphere's centre on the axis) is at s = 0.5, which the first
    // split samples; the bound must not exceed it, and the witness is that sample.
    assert!(report.bound <= truth + 1e-12, "{report:?} vs {truth}");
    assert!(
        (report.witness - 0.5).abs() < 1e-12 && (report.witness_clearance - truth).abs() < 1e-9,
        "{report:?} vs {truth}"
    );
}

/// A prismatic rail without limits, then a revolute wrist 0.3 m up: configurations can carry
/// the links past the 1e6 m scale that geometry queries are defined for.
const SLIDER_URDF: &str = r#"
<robot name="slider">
  <link name="base"/><link name="carriage"/><link name="tip"/>
  <joint name="rail" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1e300" upper="1e300" velocity="1" effort="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="carriage"/><child link="tip"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
"#;

#[test]
fn a_clearance_nobody_could_measure_is_never_reported_as_kept() {
    let mut robot = Robot::from_urdf_str(SLIDER_URDF, None, "tip").unwrap();
    robot.set_link_radius(0.01).unwrap();
    let table = rnnik::Cuboid::new([0.1, 0.1, 0.1], nalgebra::Isometry3::translation(9.9e5, 0.0, 0.0));
    let mut settings = SolverSettings::default();
    settings.integrator.kind = rnnik::IntegratorKind::Dopri5;
    settings.integrator.max_steps = 1;
    settings.restarts = 0;
    let solver = Solver::new(robot, vec![rnnik::Shape::Box(table).into()], settings).unwrap();
    // Starting 2e6 m down the rail, one step cannot bring the links back within the scale: the
    // clearance there is NaN (no query is defined), and NaN must read as violated, not skipped.
    let s = solver.solve(Point3::new(0.5, 0.0, 0.3), &[2e6, 0.0]).unwrap();
    assert!(s.min_clearance.is_nan(), "{} {:?}", s.min_clearance, s.q);
    assert!(s.max_violation.is_infinite(), "{}", s.max_violation);
    assert_eq!(s.status, Status::Infeasible);
}

#[test]
fn a_motion_past_the_scale_of_shapes_is_never_certified_clear() {
    let mut robot = Robot::from_urdf_str(SLIDER_URDF, None, "tip").unwrap();
    robot.set_link_radius(0.01).unwrap();
    let post = rnnik::Cuboid::new([0.1, 0.1, 0.1], nalgebra::Isometry3::translation(9.9e5, 0.0, 2.0));
    let solver = Solver::new(robot, vec![rnnik::Shape::Box(post).into()], SolverSettings::default()).unwrap();
    // Both ends 2e6 m down the rail: the link passes 2 m under the post, but no query is
    // defined there, so the motion is undecided rather than certified.
    let report = solver.certify_path(&[2e6, 0.0, 2.1e6, 0.0]).unwrap()[0];
    assert_ne!(report.status, SweptStatus::Clear, "{report:?}");
    assert!(report.bound.is_nan() || report.bound < 0.0, "{report:?}");
}

#[test]
fn an_obstacle_named_like_a_link_is_refused_by_the_core_solver() {
    for name in ["forearm", "base"] {
        let obstacle = rnnik::Obstacle::from(Sphere::new([0.6, 0.0, 0.5], 0.1)).with_name(name);
        let err = Solver::new(Robot::pa10(), vec![obstacle], SolverSettings::default()).unwrap_err();
        assert!(matches!(&err, Error::Input(InputError::NameClash { index: 0, .. })), "{err:?}");
        assert!(err.to_string().contains(&format!("`{name}`")), "{err}");
    }
    let fine = rnnik::Obstacle::from(Sphere::new([0.6, 0.0, 0.5], 0.1)).with_name("ball");
    assert!(Solver::new(Robot::pa10(), vec![fine], SolverSettings::default()).is_ok());
}
