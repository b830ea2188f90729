//! Acceleration limits along a track: every second difference held, and limits that cannot be
//! met reported as such.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{DMatrix, Point3};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::scenarios::paper_circle;
use rnnik::{Robot, SettingsError, Solver, SolverSettings, Status, StopReason};

/// Per joint, the largest `|q_k - 2 q_(k-1) + q_(k-2)| / dt^2` from the second waypoint on, the
/// start counting as `q_(-1)`.
fn accelerations(q0: &[f64], q: &DMatrix<f64>, dt: f64) -> Vec<f64> {
    let rows: Vec<Vec<f64>> =
        std::iter::once(q0.to_vec()).chain(q.row_iter().map(|r| r.iter().copied().collect())).collect();
    let mut worst = vec![0.0_f64; q0.len()];
    for k in 2..rows.len() {
        for (i, w) in worst.iter_mut().enumerate() {
            *w = w.max((rows[k][i] - 2.0 * rows[k - 1][i] + rows[k - 2][i]).abs() / (dt * dt));
        }
    }
    worst
}

#[test]
fn a_track_with_acceleration_limits_holds_every_second_difference() {
    let sc = paper_circle();
    let targets = sc.targets();
    let free = Solver::new(sc.robot.clone(), sc.obstacles.clone(), sc.settings().unwrap()).unwrap();
    let unlimited = free.track(&targets, &sc.q0, Some(sc.dt)).unwrap();
    let seen = accelerations(&sc.q0, &unlimited.q, sc.dt);
    // Half of what the free track does on every joint, so the limits bind.
    let limits: Vec<f64> = seen.iter().map(|a| 0.5 * a).collect();
    assert!(limits.iter().all(|&a| a > 0.0), "{seen:?}");
    let settings = SolverSettings { acceleration_limits: Some(limits.clone()), ..sc.settings().unwrap() };
    let solver = Solver::new(sc.robot.clone(), sc.obstacles.clone(), settings).unwrap();
    assert_eq!(solver.acceleration_limits(), Some(&limits[..]));
    let limited = solver.track(&targets, &sc.q0, Some(sc.dt)).unwrap();
    let held = accelerations(&sc.q0, &limited.q, sc.dt);
    for i in 0..7 {
        assert!(seen[i] > limits[i] * (1.0 + 1e-9), "joint {i}: the free track must break the limit");
        assert!(held[i] <= limits[i] * (1.0 + 1e-9), "joint {i}: {} > {}", held[i], limits[i]);
    }
    assert!(limited.statuses().all(|s| s != Status::Infeasible), "{:?}", limited.statuses().collect::<Vec<_>>());
    // The limits slow the arm down, so it lags the circle somewhere, but keeps tracking.
    assert!(limited.converged_count() < unlimited.converged_count());
    assert!(limited.converged_count() > 0);
    // Infinite limits are no limits: the same path bit for bit.
    let settings = SolverSettings { acceleration_limits: Some(vec![f64::INFINITY; 7]), ..sc.settings().unwrap() };
    let inf = Solver::new(sc.robot.clone(), sc.obstacles.clone(), settings).unwrap();
    assert_eq!(inf.track(&targets, &sc.q0, Some(sc.dt)).unwrap().q, unlimited.q);
}

#[test]
fn acceleration_limits_that_cannot_be_met_give_an_infeasible_status_naming_the_joint() {
    // Joint 0 (the base rotation) runs towards its upper limit at 0.9 of its speed limit: no
    // acceleration within 1 rad/s^2 stops it before the limit.
    let robot = Robot::pa10();
    let dt = 0.1;
    let upper = robot.joints()[0].upper;
    let speed = robot.joints()[0].velocity;
    let mut q0 = vec![0.0, 0.4, 0.0, 1.2, 0.0, 0.6, 0.0];
    q0[0] = upper - speed * dt;
    let flange = |q: &[f64]| {
        let mut data = KinematicsData::new(&robot);
        forward_kinematics(&robot, &mut data, q);
        Point3::from(data.tip.translation.vector)
    };
    let waypoints: Vec<Point3<f64>> = (1..=3)
        .map(|k| {
            let mut q = q0.clone();
            q[0] = (q0[0] + 0.9 * speed * dt * k as f64).min(upper);
            flange(&q)
        })
        .collect();
    let settings = SolverSettings { acceleration_limits: Some(vec![1.0; 7]), ..Default::default() };
    let solver = Solver::new(robot.clone(), Vec::new(), settings).unwrap();
    let trajectory = solver.track(&waypoints, &q0, Some(dt)).unwrap();
    let first = &trajectory.waypoints[0];
    assert_eq!(first.status, Status::Converged, "the first waypoint has no acceleration bound");
    let second = &trajectory.waypoints[1];
    assert_eq!(second.status, Status::Infeasible);
    assert_eq!(second.stop, StopReason::LimitsInfeasible { joint: 0 });
    assert_eq!(second.stop.as_str(), "limits_infeasible");
    // Pinned at the nearest end: the joint limit, kept.
    assert_eq!(trajectory.q[(1, 0)], upper);
    // Without acceleration limits the same track is feasible.
    let free = Solver::new(robot, Vec::new(), SolverSettings::default()).unwrap();
    let trajectory = free.track(&waypoints, &q0, Some(dt)).unwrap();
    assert!(trajectory.statuses().all(|s| s != Status::Infeasible));
}

#[test]
fn acceleration_limits_are_validated_per_joint() {
    let robot = Robot::pa10();
    let make = |limits: Vec<f64>| {
        Solver::new(
            robot.clone(),
            Vec::new(),
            SolverSettings { acceleration_limits: Some(limits), ..Default::default() },
        )
    };
    let e = make(vec![1.0; 6]).unwrap_err();
    assert_eq!(e, SettingsError::WrongLength { field: "acceleration_limits", got: 6, expected: 7 }.into());
    for bad in [0.0, -1.0, f64::NAN] {
        let mut limits = vec![1.0; 7];
        limits[3] = bad;
        match make(limits).unwrap_err() {
            rnnik::Error::Settings(SettingsError::InvalidEntry { field: "acceleration_limits", index: 3, .. }) => {}
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert!(make(vec![f64::INFINITY; 7]).is_ok());
}

#[test]
fn the_robots_own_acceleration_limits_are_held_without_the_setting() {
    let sc = paper_circle();
    let targets = sc.targets();
    let free = Solver::new(sc.robot.clone(), sc.obstacles.clone(), sc.settings().unwrap()).unwrap();
    assert_eq!(free.acceleration_limits(), None);
    let seen = accelerations(&sc.q0, &free.track(&targets, &sc.q0, Some(sc.dt)).unwrap().q, sc.dt);
    let limits: Vec<f64> = seen.iter().map(|a| 0.5 * a).collect();
    let limited_robot = sc
        .robot
        .clone()
        .with_limits(&rnnik::JointLimits { acceleration: Some(limits.clone()), ..Default::default() })
        .unwrap();
    let solver = Solver::new(limited_robot, sc.obstacles.clone(), sc.settings().unwrap()).unwrap();
    assert_eq!(solver.acceleration_limits(), Some(&limits[..]));
    let held = accelerations(&sc.q0, &solver.track(&targets, &sc.q0, Some(sc.dt)).unwrap().q, sc.dt);
    for i in 0..7 {
        assert!(held[i] <= limits[i] * (1.0 + 1e-9), "joint {i}: {} > {}", held[i], limits[i]);
    }
}
