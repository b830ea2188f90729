//! Secondary objectives: the tasks' accuracy with and without them, waypoint by waypoint; the
//! posture and least-motion objectives doing what they say; weight 0 changing nothing; bad
//! settings named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::Rng;
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::problem::Objectives;
use rnnik::scenarios::{Scenario, paper_circle, paper_circle_pose};
use rnnik::{Error, Robot, SettingsError, Solver, SolverSettings, Target, Trajectory};

fn with(objectives: Objectives) -> SolverSettings {
    SolverSettings { objectives, ..SolverSettings::default() }
}

fn posture(weight: f64) -> Objectives {
    Objectives { posture_weight: weight, ..Objectives::default() }
}

fn track(sc: &Scenario, settings: SolverSettings) -> Trajectory {
    let solver = Solver::new(sc.robot.clone(), sc.obstacles.clone(), settings).unwrap();
    solver.track(&sc.targets(), &sc.q0, Some(sc.dt)).unwrap()
}

fn mid_range(robot: &Robot) -> Vec<f64> {
    robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect()
}

/// Mean over waypoints and joints of `|q - q_mid|` (rad).
fn mean_off_mid(robot: &Robot, t: &Trajectory) -> f64 {
    let mid = mid_range(robot);
    let sum: f64 = t.q.row_iter().map(|q| q.iter().zip(&mid).map(|(a, b)| (a - b).abs()).sum::<f64>()).sum();
    sum / (t.len() * mid.len()) as f64
}

/// Summed joint path length `sum_k |q_k - q_(k-1)|` (rad).
fn path_length(t: &Trajectory) -> f64 {
    (1..t.len()).map(|k| (t.q.row(k) - t.q.row(k - 1)).norm()).sum()
}

#[test]
fn the_tasks_are_met_waypoint_by_waypoint_with_any_weight() {
    for sc in [paper_circle(), paper_circle_pose()] {
        let plain = track(&sc, sc.settings().unwrap());
        for objectives in [
            posture(1e-3),
            posture(0.1),
            posture(10.0),
            Objectives { least_motion_weight: 1.0, ..Objectives::default() },
            Objectives { posture_weight: 0.5, least_motion_weight: 0.5, posture: None },
        ] {
            let settings = SolverSettings { objectives: objectives.clone(), ..sc.settings().unwrap() };
            let chosen = track(&sc, settings);
            for (k, (a, b)) in plain.waypoints.iter().zip(&chosen.waypoints).enumerate() {
                if a.status.is_converged() {
                    assert!(b.status.is_converged(), "{} {objectives:?} waypoint {k}: {:?}", sc.name, b.status);
                    assert!(b.position_error <= 1e-9 && b.orientation_error <= 1e-9, "{} waypoint {k}", sc.name);
                    // The obstacle's margin holds as without objectives.
                    assert!(b.min_clearance >= sc.safety_margin - 1e-9, "{} waypoint {k}", sc.name);
                }
            }
        }
    }
}

#[test]
fn cold_pose_solves_keep_their_accuracy() {
    let robot = Robot::pa10();
    let mut rng = Rng::new(11);
    let mut data = KinematicsData::new(&robot);
    let targets: Vec<Target> = (0..200)
        .map(|_| {
            let q = rng.configuration(&robot);
            forward_kinematics(&robot, &mut data, &q);
            Target::from(data.tip)
        })
        .collect();
    let q0: Vec<f64> = [0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0].iter().map(|v: &f64| v.to_radians()).collect();
    let base = SolverSettings { restarts: 4, ..SolverSettings::default() };
    let plain = Solver::new(robot.clone(), Vec::new(), base.clone()).unwrap().solve_many(&targets, &q0, None).unwrap();
    let objectives = Objectives { posture_weight: 0.1, least_motion_weight: 0.1, posture: None };
    let chosen = Solver::new(robot.clone(), Vec::new(), SolverSettings { objectives, ..base })
        .unwrap()
        .solve_many(&targets, &q0, None)
        .unwrap();
    let mut converged = 0;
    for (k, (a, b)) in plain.iter().zip(&chosen).enumerate() {
        if a.converged() {
            converged += 1;
            assert!(b.converged(), "target {k}: {:?}", b.status);
            assert!(b.position_error <= 1e-9 && b.orientation_error <= 1e-9, "target {k}");
        }
    }
    assert!(converged >= 190, "{converged}");
}

#[test]
fn posture_moves_the_circle_towards_mid_range() {
    let sc = paper_circle();
    let plain = track(&sc, sc.settings().unwrap());
    let chosen = track(&sc, SolverSettings { objectives: posture(0.1), ..sc.settings().unwrap() });
    let (before, after) = (mean_off_mid(&sc.robot, &plain), mean_off_mid(&sc.robot, &chosen));
    // Measured: 0.493 -> 0.365 rad (-26 %).
    assert!(after < 0.8 * before, "{before} -> {after}");
    // A weight moves the self-motion w / (1 + w) of the way per waypoint: more weight, closer.
    let light = track(&sc, SolverSettings { objectives: posture(1e-3), ..sc.settings().unwrap() });
    let light = mean_off_mid(&sc.robot, &light);
    assert!(after < light && light < before, "{before} {light} {after}");
}

#[test]
fn least_motion_shortens_the_joint_path() {
    let sc = paper_circle();
    let plain = path_length(&track(&sc, sc.settings().unwrap()));
    let pulled = path_length(&track(&sc, SolverSettings { objectives: posture(1.0), ..sc.settings().unwrap() }));
    let both = Objectives { posture_weight: 1.0, least_motion_weight: 10.0, posture: None };
    let damped = path_length(&track(&sc, SolverSettings { objectives: both, ..sc.settings().unwrap() }));
    let alone = Objectives { least_motion_weight: 1.0, ..Objectives::default() };
    let still = path_length(&track(&sc, SolverSettings { objectives: alone, ..sc.settings().unwrap() }));
    assert!(damped < pulled, "posture {pulled}, with least motion {damped}");
    // Alone on a warm-started track it is what Gauss-Newton's least-norm steps already do
    // (measured: 2.45925 rad without, 2.45947 with).
    assert!((still - plain).abs() < 1e-3 * plain, "without {plain}, least motion {still}");
}

#[test]
fn weight_zero_is_todays_result_bit_for_bit() {
    let sc = paper_circle_pose();
    let plain = track(&sc, sc.settings().unwrap());
    let zero = Objectives { posture_weight: 0.0, least_motion_weight: 0.0, posture: Some(sc.q0.clone()) };
    let same = track(&sc, SolverSettings { objectives: zero, ..sc.settings().unwrap() });
    assert_eq!(plain.q, same.q);
    for (a, b) in plain.waypoints.iter().zip(&same.waypoints) {
        assert_eq!((a.stats, a.residual.to_bits()), (b.stats, b.residual.to_bits()));
    }
}

#[test]
fn bad_objectives_are_refused_naming_the_field() {
    let robot = Robot::pa10();
    let field = |objectives: Objectives| match Solver::new(robot.clone(), Vec::new(), with(objectives)) {
        Err(Error::Settings(
            SettingsError::Invalid { field, .. }
            | SettingsError::WrongLength { field, .. }
            | SettingsError::OutsideLimits { field, .. },
        )) => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(posture(-0.1)), "posture_weight");
    assert_eq!(field(posture(f64::NAN)), "posture_weight");
    let lm = Objectives { least_motion_weight: -1.0, ..Objectives::default() };
    assert_eq!(field(lm), "least_motion_weight");
    assert_eq!(field(Objectives { posture: Some(vec![0.0; 3]), ..posture(1.0) }), "posture");
    assert_eq!(field(Objectives { posture: Some(vec![f64::NAN; 7]), ..posture(1.0) }), "posture");
    assert_eq!(field(Objectives { posture: Some(vec![4.0; 7]), ..posture(1.0) }), "posture");
    let message =
        Solver::new(robot.clone(), Vec::new(), with(Objectives { posture: Some(vec![4.0; 7]), ..posture(1.0) }))
            .unwrap_err()
            .to_string();
    assert!(message.contains("posture") && message.contains("[0]"), "{message}");
}
