//! Clearances of link bodies: against an independent query, their gradients against central
//! differences, the honest cases (a body inside a solid mesh), and a Panda path where the
//! segment model says clear while the hull bodies touch a box.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

mod common;

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rnnik::collision::{Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, Obstacle, Shape, Sphere, TriMesh};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::problem::{CULL_DISTANCE, Problem, SelfCollision};
use rnnik::{BodyShape, CollisionMode, Robot, Solver, SolverSettings, Status, SweptStatus, Target};

use common::Rng;

fn pose(x: f64, y: f64, z: f64, roll: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, 0.3 * roll, 0.0))
}

/// The Panda with one body of every kind on its links (in the link frames).
fn panda_with_every_kind() -> Robot {
    let hull = vec![
        Point3::new(-0.04, -0.04, -0.05),
        Point3::new(0.05, -0.03, -0.04),
        Point3::new(0.0, 0.06, -0.05),
        Point3::new(0.01, 0.0, 0.08),
        Point3::new(-0.03, 0.03, 0.06),
    ];
    let mut bodies = BTreeMap::new();
    bodies.insert("panda_link2".to_string(), vec![BodyShape::Sphere(Sphere::new([0.0, -0.05, 0.0], 0.08))]);
    bodies.insert(
        "panda_link3".to_string(),
        vec![BodyShape::Capsule(Capsule::new([0.0, 0.0, -0.1], [0.08, 0.0, 0.0], 0.06))],
    );
    bodies.insert(
        "panda_link4".to_string(),
        vec![BodyShape::Box(Cuboid::new([0.05, 0.06, 0.07], pose(-0.04, 0.05, 0.0, 0.4)))],
    );
    bodies.insert(
        "panda_link5".to_string(),
        vec![BodyShape::Cylinder(Cylinder::new(0.06, 0.1, pose(0.0, 0.05, -0.1, 0.2)))],
    );
    bodies.insert(
        "panda_link7".to_string(),
        vec![BodyShape::ConvexHull(ConvexHull::new(hull, pose(0.0, 0.0, 0.05, 0.7)))],
    );
    Robot::panda(CollisionMode::Segments).with_link_bodies(bodies).unwrap()
}

/// Obstacles of every kind around the Panda's workspace.
fn every_obstacle() -> Vec<Obstacle> {
    let tetra = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(0.2, 0.0, 0.0),
        Point3::new(0.0, 0.2, 0.0),
        Point3::new(0.0, 0.0, 0.2),
    ];
    let faces = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    vec![
        Sphere::new([0.45, 0.1, 0.5], 0.1).into(),
        Capsule::new([0.3, -0.4, 0.2], [0.3, 0.4, 0.3], 0.05).into(),
        Cuboid::new([0.1, 0.15, 0.1], pose(-0.3, 0.3, 0.6, 0.3)).into(),
        Cylinder::new(0.08, 0.2, pose(0.1, -0.45, 0.5, 1.0)).into(),
        ConvexHull::new(tetra.clone(), pose(-0.4, -0.3, 0.3, 0.5)).into(),
        TriMesh::new(tetra, faces, pose(0.2, 0.35, 0.8, -0.4), true).into(),
        HalfSpace::new([0.0, 0.0, 0.05], [0.0, 0.0, 1.0]).into(),
    ]
}

#[test]
fn body_gradients_match_central_differences_for_every_shape_kind() {
    let robot = panda_with_every_kind();
    let problem = Problem::new(robot.clone(), every_obstacle(), 0.01)
        .unwrap()
        .with_self_collision(SelfCollision { margin: 0.0, ignore: vec![] })
        .unwrap();
    assert!(problem.has_link_bodies());
    let (mut eval, mut plus, mut minus) = (problem.evaluation(), problem.evaluation(), problem.evaluation());
    let target = rnnik::problem::Goal::from(&Target::from(Point3::new(0.4, 0.0, 0.5)));
    let mut rng = Rng::new(5);
    // parry's GJK on curved shapes (the cylinder) is exact to about 1e-9 m: a step of 1e-6 would
    // turn that into 1e-3 of slope noise.
    let h = 1e-4;
    let mut errors = Vec::new();
    let mut checked_pairs = vec![0usize; problem.constraint_count()];
    for _ in 0..1_000 {
        let q = rng.configuration(&robot);
        problem.evaluate(&mut eval, &q, &target, true);
        for j in 0..problem.constraint_count() {
            // Culled pairs report a bound with no gradient; touching pairs switch witnesses.
            let c = eval.clearances()[j];
            if !(c.is_finite() && c > 1e-4 && c < CULL_DISTANCE) {
                continue;
            }
            checked_pairs[j] += 1;
            for i in 0..robot.dof() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                problem.evaluate(&mut plus, &qp, &target, false);
                problem.evaluate(&mut minus, &qm, &target, false);
                let dg = (plus.constraints()[j] - minus.constraints()[j]) / (2.0 * h);
                let e = (dg - eval.constraint_gradients()[(i, j)]).abs();
                errors.push(e);
            }
        }
    }
    errors.sort_by(f64::total_cmp);
    let at = |p: f64| errors[((errors.len() as f64 * p) as usize).min(errors.len() - 1)];
    println!("{} derivative checks: median {:.1e}, p99 {:.1e}, max {:.1e}", errors.len(), at(0.5), at(0.99), at(1.0));
    // Every pair was checked somewhere (each body kind against each obstacle kind).
    let unchecked: Vec<_> = checked_pairs
        .iter()
        .zip(problem.pairs())
        .filter(|(n, _)| **n == 0)
        .map(|(_, p)| problem.pair_name(p))
        .collect();
    println!("pairs never within the culling distance: {unchecked:?}");
    assert!(errors.len() > 5_000, "{} checks", errors.len());
    // Measured: median 1.9e-11, p99 1.5e-4 (parry's witness points on boxes, cylinders and hulls
    // jump between features within +-h, and its GJK on a cylinder is exact to about 1e-9 m).
    assert!(at(0.5) < 1e-7, "median {}", at(0.5));
    assert!(at(0.99) < 5e-4, "p99 {}", at(0.99));
}

#[test]
fn capsule_bodies_agree_with_the_segment_query_of_each_obstacle() {
    // An independent path: a capsule body's clearance is the obstacle's own link query of the
    // capsule's axis and radius (closed forms and rnnik's segment code), shape by shape.
    let robot = Robot::panda(CollisionMode::Capsules);
    let obstacles = every_obstacle();
    let problem = Problem::new(robot.clone(), obstacles.clone(), 0.01).unwrap();
    let mut kin = KinematicsData::new(&robot);
    let mut clearances = nalgebra::DVector::zeros(problem.constraint_count());
    let mut rng = Rng::new(9);
    let mut worst: f64 = 0.0;
    for _ in 0..1_000 {
        let q = rng.configuration(&robot);
        problem.clearances(&mut kin, &q, &mut clearances);
        let placed = robot.link_bodies(&q).unwrap();
        for (j, pair) in problem.pairs().iter().enumerate() {
            let rnnik::Pair::LinkObstacle { link, obstacle } = *pair else { continue };
            let (name, _) = problem.pair_name(pair);
            let shapes = &placed.iter().find(|(n, _)| *n == name).unwrap().1;
            let expected = shapes
                .iter()
                .map(|s| match s {
                    Shape::Capsule(c) => obstacles[obstacle].proximity(&c.a, &c.b, c.radius).clearance,
                    Shape::Sphere(s) => obstacles[obstacle].proximity(&s.center, &s.center, s.radius).clearance,
                    other => panic!("a fitted body of {:?}", other.kind()),
                })
                .fold(f64::INFINITY, f64::min);
            let _ = link;
            // Apart: both exact; overlapping: EPA against the link query's depth (the deepest
            // axis point for cylinders and meshes, a lower bound there).
            if expected > 0.0 {
                worst = worst.max((clearances[j] - expected).abs());
                // parry's GJK on a curved shape (the cylinder) converges to about 1e-6 m.
                assert!(
                    (clearances[j] - expected).abs() < 1e-5,
                    "{name} / obstacle {obstacle}: {} vs {expected}",
                    clearances[j]
                );
            } else {
                assert!(
                    clearances[j] < 1e-9,
                    "{name} / obstacle {obstacle}: {} while the link query overlaps ({expected})",
                    clearances[j]
                );
            }
        }
    }
    println!("worst apart difference {worst:.2e} m");
}

#[test]
fn a_body_inside_a_solid_mesh_or_around_one_is_never_apart() {
    let cube: Vec<Point3<f64>> = (0..8)
        .map(|k| {
            Point3::new(
                if k & 1 == 0 { -0.5 } else { 0.5 },
                if k & 2 == 0 { -0.5 } else { 0.5 },
                if k & 4 == 0 { -0.5 } else { 0.5 },
            )
        })
        .collect();
    let faces = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let robot = panda_with_every_kind();
    let q: Vec<f64> = robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let mut kin = KinematicsData::new(&robot);
    forward_kinematics(&robot, &mut kin, &q);
    // A big solid cube around the whole arm, and a tiny one inside the sphere body of link 2.
    let placed = robot.link_bodies(&q).unwrap();
    let sphere = placed.iter().find(|(n, _)| n == "panda_link2").unwrap().1[0].clone();
    let Shape::Sphere(s) = sphere else { panic!() };
    let tiny: Vec<Point3<f64>> = cube.iter().map(|p| s.center + p.coords * 0.01).collect();
    for (mesh, which) in [
        (TriMesh::new(cube.clone(), faces.clone(), Isometry3::translation(0.0, 0.0, 0.5), true), "around the arm"),
        (TriMesh::new(tiny, faces.clone(), Isometry3::identity(), true), "inside a body"),
    ] {
        let problem = Problem::new(robot.clone(), vec![mesh.into()], 0.01).unwrap();
        let mut clearances = nalgebra::DVector::zeros(problem.constraint_count());
        problem.clearances(&mut kin, &q, &mut clearances);
        let smallest = clearances.iter().copied().fold(f64::INFINITY, f64::min);
        println!("{which}: smallest clearance {smallest}");
        assert!(smallest < 0.0, "{which}: {smallest}");
    }
}

/// The Panda over a table between two boxes: a straight pose path of the hand across the gap.
fn table_scene() -> Vec<Obstacle> {
    vec![
        Obstacle::new(Cuboid::new([0.4, 0.6, 0.02], Isometry3::translation(0.55, 0.0, -0.02))).with_name("table"),
        Obstacle::new(Cuboid::new([0.08, 0.08, 0.15], Isometry3::translation(0.5, 0.25, 0.15))).with_name("box_left"),
        Obstacle::new(Cuboid::new([0.08, 0.08, 0.15], Isometry3::translation(0.5, -0.25, 0.15))).with_name("box_right"),
    ]
}

#[test]
fn segments_call_clear_what_hull_bodies_see_touching() {
    // The hand of the Panda (its hull ~ 0.1 m across the fingers) passing 3 cm above a box:
    // the segment model (a thin axis from the flange to the grasp point) is clear of it, the
    // hull bodies are not.
    let hulls = Robot::panda(CollisionMode::Hulls);
    let segments = Robot::panda(CollisionMode::Segments);
    let obstacles = table_scene();
    let settings = SolverSettings { restarts: 16, safety_margin: 0.0, ..Default::default() };
    let free = Solver::new(segments.clone(), Vec::new(), settings.clone()).unwrap();
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let mid: Vec<f64> = segments.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let target = Isometry3::from_parts(Translation3::new(0.5, 0.25, 0.305), down);
    let solution = free.solve(Target::from(target), &mid).unwrap();
    assert_eq!(solution.status, Status::Converged);
    let q = solution.q.as_slice();
    let clearance = |robot: &Robot| {
        let problem = Problem::new(robot.clone(), obstacles.clone(), 0.0).unwrap();
        let mut kin = KinematicsData::new(robot);
        let mut c = nalgebra::DVector::zeros(problem.constraint_count());
        problem.clearances(&mut kin, q, &mut c);
        c.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (by_segments, by_hulls) = (clearance(&segments), clearance(&hulls));
    println!("segments {by_segments:.4} m, hulls {by_hulls:.4} m");
    assert!(by_segments > 0.0, "{by_segments}");
    assert!(by_hulls < 0.0, "{by_hulls}");
}

#[test]
fn a_panda_path_with_hull_bodies_keeps_the_margin_at_every_waypoint_and_motion() {
    let robot = Robot::panda(CollisionMode::Hulls);
    let settings = SolverSettings {
        restarts: 16,
        safety_margin: 0.01,
        self_collision: true,
        self_margin: 0.005,
        swept_check: true,
        ..Default::default()
    };
    let solver = Solver::new(robot.clone(), table_scene(), settings).unwrap();
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    // Across the gap between the boxes, low over the table.
    let path: Vec<Target> = (0..40)
        .map(|k| {
            let x = 0.35 + 0.3 * k as f64 / 39.0;
            Target::from(Isometry3::from_parts(Translation3::new(x, 0.0, 0.25), down))
        })
        .collect();
    let mid: Vec<f64> = robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let start = solver.solve(path[0], &mid).unwrap();
    assert_eq!(start.status, Status::Converged, "{start:?}");
    let track = solver.track(&path, start.q.as_slice(), None).unwrap();
    for (k, w) in track.waypoints.iter().enumerate() {
        assert_eq!(w.status, Status::Converged, "waypoint {k}: {w:?}");
        assert!(w.min_clearance >= 0.01 - 1e-9, "waypoint {k}: {}", w.min_clearance);
        assert!(w.min_self_clearance >= 0.005 - 1e-9, "waypoint {k}: {}", w.min_self_clearance);
        assert_eq!(w.swept_status, SweptStatus::Clear, "waypoint {k}: {w:?}");
    }
    println!("smallest clearance {:.4} m, self {:.4} m", track.min_clearance(), track.min_self_clearance());
    let _ = Vector3::<f64>::zeros();
}

/// The exact signed clearance of two boxes with the same orientation: apart, the norm of the
/// per-axis gaps; overlapping, minus the smallest per-axis overlap (the penetration depth).
fn aligned_boxes(ca: Vector3<f64>, ha: Vector3<f64>, cb: Vector3<f64>, hb: Vector3<f64>) -> f64 {
    let gap = (ca - cb).abs() - ha - hb;
    if gap.iter().any(|&g| g > 0.0) { gap.map(|g| g.max(0.0)).norm() } else { gap.max() }
}

#[test]
fn hull_and_box_bodies_against_a_box_are_exact_on_adversarial_placements() {
    // A body shape (a box, and the same box as the hull of its corners) placed by a frame, against
    // a box obstacle of the same orientation: through its centre, tangent to a face, along an
    // edge, a thin plate, just apart, random; against the exact aligned-box clearance.
    let mut rng = Rng::new(21);
    let half = Vector3::new(0.05, 0.03, 0.08);
    let corners: Vec<Point3<f64>> = (0..8)
        .map(|k| {
            Point3::new(
                if k & 1 == 0 { -half.x } else { half.x },
                if k & 2 == 0 { -half.y } else { half.y },
                if k & 4 == 0 { -half.z } else { half.z },
            )
        })
        .collect();
    let shapes = [
        Shape::from(Cuboid::new(half.into(), Isometry3::identity())).parry_shape().unwrap(),
        Shape::from(ConvexHull::new(corners, Isometry3::identity())).parry_shape().unwrap(),
    ];
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    for k in 0..3_000 {
        let rotation =
            UnitQuaternion::from_scaled_axis(Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 3.0);
        let hb = match k % 3 {
            0 => Vector3::new(0.2, 0.15, 0.001), // a 2 mm plate
            1 => Vector3::new(0.1, 0.1, 0.1),
            _ => Vector3::new(rng.range(0.01, 0.2), rng.range(0.01, 0.2), rng.range(0.01, 0.2)),
        };
        let cb = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(0.0, 0.8));
        // Offsets of the body from the obstacle, in their common frame.
        let offset = match k % 5 {
            0 => Vector3::zeros(),                                // centre on centre
            1 => Vector3::new(0.0, 0.0, hb.z + half.z),           // tangent to a face
            2 => Vector3::new(hb.x + half.x, hb.y + half.y, 0.0), // along an edge
            3 => Vector3::new(0.0, 0.0, hb.z + half.z + 1e-4),    // just apart
            _ => Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(-0.3, 0.3)),
        };
        let obstacle = Obstacle::new(Cuboid::new(hb.into(), Isometry3::from_parts(cb.into(), rotation)));
        let geometry = obstacle.shape().parry_shape().unwrap();
        let frame = Isometry3::from_parts((cb + rotation * offset).into(), rotation);
        let exact = aligned_boxes(offset, half, Vector3::zeros(), hb);
        for shape in &shapes {
            let p = rnnik::collision::body_obstacle_proximity(&frame, shape, &obstacle, &geometry).unwrap();
            // Never above the truth (beyond rounding), and close to it.
            assert!(p.clearance <= exact + 1e-9, "case {k}: {} > exact {exact}", p.clearance);
            worst = worst.max((p.clearance - exact).abs());
            assert!((p.clearance - exact).abs() <= 1e-6, "case {k} ({}): {} vs exact {exact}", shape.kind, p.clearance);
            cases += 1;
        }
    }
    println!("{cases} cases, worst |error| {worst:.2e} m");
}
