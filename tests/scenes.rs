//! Real scenes: boxes, cylinders and meshes as constraints, self-collision, far shapes culled,
//! and the clearance certified between waypoints.
#![allow(clippy::unwrap_used)]

mod common;

use common::Rng;
use nalgebra::{Isometry3, Point3, Vector3};
use rnnik::collision::{Capsule, Cuboid, Cylinder, TriMesh};
use rnnik::kinematics::KinematicsData;
use rnnik::scenarios::paper_circle;
use rnnik::{Obstacle, Robot, Solver, SolverSettings, Sphere, Status, SweptStatus};

/// A closed cube mesh of half size `h` centred at `c` (outward faces).
fn cube_mesh(c: [f64; 3], h: f64) -> TriMesh {
    let v: Vec<Point3<f64>> = (0..8)
        .map(|i| {
            let s = |bit: usize| if i & bit == 0 { -h } else { h };
            Point3::new(c[0] + s(1), c[1] + s(2), c[2] + s(4))
        })
        .collect();
    let faces = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    TriMesh::new(v, faces, Isometry3::identity(), true)
}

fn min_clearances(solver: &Solver, q: &nalgebra::DMatrix<f64>) -> f64 {
    let mut kinematics = KinematicsData::new(solver.robot());
    let mut out = nalgebra::DVector::zeros(solver.problem().constraint_count());
    let mut worst = f64::INFINITY;
    for row in q.row_iter() {
        let q: Vec<f64> = row.iter().copied().collect();
        solver.problem().clearances(&mut kinematics, &q, &mut out);
        worst = worst.min(out.min());
    }
    worst
}

#[test]
fn boxes_cylinders_and_meshes_hold_the_margin_where_the_free_path_breaks_it() {
    let scenario = paper_circle();
    let center = [0.6, 0.0, 0.5];
    // Each shape sits where the paper's sphere is, sized so the unconstrained forearm (0.089 m
    // from the centre at its closest) cuts into it.
    let shapes: Vec<(&str, Obstacle)> = vec![
        (
            "box",
            Obstacle::new(Cuboid::new([0.08, 0.08, 0.08], Isometry3::translation(center[0], center[1], center[2]))),
        ),
        (
            "cylinder",
            Obstacle::new(Cylinder::new(
                0.095,
                0.1,
                Isometry3::new(
                    Vector3::new(center[0], center[1], center[2]),
                    Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0),
                ),
            )),
        ),
        ("trimesh", Obstacle::new(cube_mesh(center, 0.08))),
    ];
    let free = Solver::new(scenario.robot.clone(), vec![], SolverSettings::default()).unwrap();
    let unconstrained = free.track(&scenario.positions, &scenario.q0, Some(scenario.dt)).unwrap();
    for (kind, obstacle) in shapes {
        let solver = Solver::new(scenario.robot.clone(), vec![obstacle], SolverSettings::default()).unwrap();
        let broken = min_clearances(&solver, &unconstrained.q);
        assert!(broken < scenario.safety_margin - 1e-3, "{kind}: the free path keeps {broken} m");
        let traj = solver.track(&scenario.positions, &scenario.q0, Some(scenario.dt)).unwrap();
        assert!(traj.all_converged(), "{kind}: {} of 100", traj.converged_count());
        assert!(traj.max_position_error() <= 1e-9, "{kind}");
        let held = min_clearances(&solver, &traj.q);
        assert!(held >= scenario.safety_margin - 1e-9, "{kind}: clearance {held}");
        assert!(held <= scenario.safety_margin + 1e-6, "{kind}: the constraint binds ({held})");
        for w in &traj.waypoints {
            assert!(w.stationarity <= 1e-8 && w.complementarity <= 1e-9 && w.max_violation <= 1e-9, "{kind}: {w:?}");
        }
    }
}

#[test]
fn far_obstacles_change_nothing() {
    let scenario = rnnik::scenarios::workcell();
    let settings = scenario.settings().unwrap();
    let near = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings.clone()).unwrap();
    let mut crowded = scenario.obstacles.clone();
    for k in 0..96 {
        let angle = k as f64 * 0.0654;
        let at = Isometry3::translation(3.0 * angle.cos(), 3.0 * angle.sin(), 0.1 * (k % 10) as f64);
        crowded.push(match k % 3 {
            0 => Obstacle::new(Cuboid::new([0.1, 0.2, 0.1], at)),
            1 => Obstacle::new(Cylinder::new(0.1, 0.3, at)),
            _ => Obstacle::new(cube_mesh([at.translation.x, at.translation.y, at.translation.z], 0.1)),
        });
    }
    let far = Solver::new(scenario.robot.clone(), crowded, settings).unwrap();
    let targets = scenario.targets();
    let a = near.track(&targets, &scenario.q0, Some(scenario.dt)).unwrap();
    let b = far.track(&targets, &scenario.q0, Some(scenario.dt)).unwrap();
    assert!(a.all_converged());
    assert_eq!(a.q, b.q, "far shapes moved the path");
    for (x, y) in a.waypoints.iter().zip(&b.waypoints) {
        assert_eq!((x.status, x.min_clearance, x.position_error), (y.status, y.min_clearance, y.position_error));
    }
}

#[test]
fn self_collision_keeps_the_links_and_the_base_column_apart() {
    // Capsule links; a path that folds the hand back onto the pedestal.
    let mut robot = Robot::pa10();
    robot.set_link_radius(0.05).unwrap();
    robot.set_segment_radius("base", 0.08).unwrap();
    let on = SolverSettings { self_collision: true, self_margin: 0.02, ..Default::default() };
    let probe = Solver::new(robot.clone(), vec![], on.clone()).unwrap();
    // A configuration where a link cuts into another (found by seeded sampling), reached along a
    // straight joint path from the zero configuration: the flange positions of that path are
    // the waypoints.
    let mut rng = Rng::new(4);
    let mut kinematics = KinematicsData::new(&robot);
    let mut out = nalgebra::DVector::zeros(probe.problem().constraint_count());
    let folded = loop {
        let q = rng.configuration(&robot);
        probe.problem().clearances(&mut kinematics, &q, &mut out);
        if out.min() < -0.03 {
            break q;
        }
    };
    let q0 = vec![0.0; 7];
    let waypoints: Vec<Point3<f64>> = (1..=60)
        .map(|k| {
            let q: Vec<f64> = folded.iter().map(|v| v * k as f64 / 60.0).collect();
            rnnik::kinematics::forward_kinematics(&robot, &mut kinematics, &q);
            Point3::from(kinematics.tip.translation.vector)
        })
        .collect();
    let guarded = Solver::new(robot.clone(), vec![], on.clone()).unwrap();
    let names = guarded.problem().pair_names();
    assert!(names.iter().any(|(a, b)| a == "hand" && b == "base"), "{names:?}");
    assert!(guarded.problem().excluded_pairs().iter().any(|(_, why)| *why == rnnik::problem::Exclusion::Adjacent));
    let free = Solver::new(robot.clone(), vec![], SolverSettings::default()).unwrap();
    let loose = free.track(&waypoints, &q0, None).unwrap();
    let broken = min_clearances(&guarded, &loose.q);
    assert!(broken < 0.0, "without self-collision the links stay {broken} m apart");
    let held = guarded.track(&waypoints, &q0, None).unwrap();
    let kept = min_clearances(&guarded, &held.q);
    assert!(kept >= 0.02 - 1e-9, "self clearance {kept}");
    assert!(held.min_self_clearance() >= 0.02 - 1e-9);
    // Where the margin cannot be kept the target is not reached; nothing claims otherwise.
    for w in &held.waypoints {
        assert!(w.status == Status::Converged || w.status == Status::TargetNotReached, "{w:?}");
    }
    // An unknown name in the ignore list is a model error.
    let e = Solver::with_ignored_pairs(robot, vec![], on, vec![("hand".into(), "tail".into())]).unwrap_err();
    assert!(e.to_string().contains("tail"), "{e}");
}

#[test]
fn a_motion_through_an_obstacle_between_clear_waypoints_is_flagged() {
    let robot = Robot::pa10();
    let qa = [-0.8, 0.6, 0.0, 1.2, 0.0, 0.5, 0.0];
    let qb = [0.8, 0.6, 0.0, 1.2, 0.0, 0.5, 0.0];
    // A sphere on the forearm at the middle of the sweep: both ends are clear.
    let mid = [0.0, 0.6, 0.0, 1.2, 0.0, 0.5, 0.0];
    let mut data = KinematicsData::new(&robot);
    rnnik::kinematics::forward_kinematics(&robot, &mut data, &mid);
    let forearm = &robot.segments()[1];
    let (e, w) = (
        rnnik::kinematics::point_position(&data, &forearm.start),
        rnnik::kinematics::point_position(&data, &forearm.end),
    );
    let c = Point3::from((e.coords + w.coords) / 2.0);
    let solver =
        Solver::new(robot.clone(), vec![Sphere::new([c.x, c.y, c.z], 0.05).into()], SolverSettings::default()).unwrap();
    let path: Vec<f64> = qa.iter().chain(&qb).copied().collect();
    let clear_ends = {
        let mut k = KinematicsData::new(&robot);
        let mut out = nalgebra::DVector::zeros(3);
        solver.problem().clearances(&mut k, &qa, &mut out);
        let a = out.min();
        solver.problem().clearances(&mut k, &qb, &mut out);
        a.min(out.min())
    };
    assert!(clear_ends > 0.1, "the ends are clear: {clear_ends}");
    let report = solver.certify_path(&path).unwrap();
    assert_eq!(report.len(), 1);
    assert_eq!(report[0].status, SweptStatus::Contact, "{report:?}");
    assert!(report[0].bound < 0.0);
    // Far from it, the same motion is certified clear.
    let away = Solver::new(robot, vec![Sphere::new([-1.5, 0.0, 1.0], 0.05).into()], SolverSettings::default()).unwrap();
    assert_eq!(away.certify_path(&path).unwrap()[0].status, SweptStatus::Clear);
}

#[test]
fn the_swept_bound_never_exceeds_the_sampled_minimum() {
    let scenario = rnnik::scenarios::workcell();
    let settings = SolverSettings { self_collision: true, ..Default::default() };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
    let mut rng = Rng::new(21);
    let mut kinematics = KinematicsData::new(&scenario.robot);
    let mut out = nalgebra::DVector::zeros(solver.problem().constraint_count());
    let mut certified = 0;
    for _ in 0..100 {
        let qa = rng.configuration(&scenario.robot);
        let qb: Vec<f64> = qa
            .iter()
            .zip(scenario.robot.joints())
            .map(|(q, j)| (q + rng.range(-0.2, 0.2)).clamp(j.lower, j.upper))
            .collect();
        let path: Vec<f64> = qa.iter().chain(&qb).copied().collect();
        let report = solver.certify_path(&path).unwrap()[0];
        let mut truth = f64::INFINITY;
        for s in 0..=400 {
            let t = s as f64 / 400.0;
            let q: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| a + t * (b - a)).collect();
            solver.problem().clearances(&mut kinematics, &q, &mut out);
            truth = truth.min(out.min());
        }
        match report.status {
            SweptStatus::Clear => {
                certified += 1;
                assert!(
                    report.bound >= 0.0 && report.bound <= truth + 1e-12,
                    "bound {} > sampled {truth}",
                    report.bound
                );
            }
            SweptStatus::Contact => assert!(truth < 0.0, "contact claimed, sampled minimum {truth}"),
            SweptStatus::Undecided => assert!(report.bound <= truth + 1e-12),
            SweptStatus::Off => unreachable!(),
        }
    }
    assert!(certified > 10, "only {certified} motions certified");
}

#[test]
fn the_workcell_tracks_with_self_collision_and_certified_motions() {
    let scenario = rnnik::scenarios::workcell();
    let settings = SolverSettings { swept_check: true, ..scenario.settings().unwrap() };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
    let traj = solver.track(&scenario.targets(), &scenario.q0, Some(scenario.dt)).unwrap();
    assert!(traj.all_converged(), "{} of 100", traj.converged_count());
    assert!(traj.max_position_error() <= 1e-9 && traj.max_orientation_error() <= 1e-9);
    assert!(traj.min_clearance() >= scenario.safety_margin - 1e-9);
    assert!(traj.min_clearance() <= scenario.safety_margin + 1e-6, "the pole binds: {}", traj.min_clearance());
    assert!(traj.min_self_clearance().is_finite() && traj.min_self_clearance() >= scenario.safety_margin - 1e-9);
    let (unclear, worst) = traj.swept_summary();
    assert_eq!(unclear, 0, "every motion certified clear");
    assert!(worst >= 0.0);
    let _ = Capsule::new([0.0; 3], [0.0, 0.0, 1.0], 0.1);
}
