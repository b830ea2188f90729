//! Kinematics and distance micro-benchmarks: FK, Jacobian, both, link-sphere proximity, and a
//! link against a box and against solid meshes of one and of two shells.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rnnik::collision::segment_sphere;
use rnnik::kinematics::{KinematicsData, forward_kinematics, jacobian, point_position};
mod common;

use common::meshes::{Mesh, box_shell, uv_sphere};
use rnnik::nalgebra::Isometry3;
use rnnik::nalgebra::Point3;
use rnnik::problem::{Goal, Problem};
use rnnik::{Cuboid, Obstacle, Robot, Shape, Sphere, TriMesh};

fn q_test() -> Vec<f64> {
    [10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0].iter().map(|v: &f64| v.to_radians()).collect()
}

fn kinematics(c: &mut Criterion) {
    let robot = Robot::pa10();
    let mut data = KinematicsData::new(&robot);
    let q = q_test();
    let mut group = c.benchmark_group("kinematics_pa10");
    group.bench_function("fk", |b| b.iter(|| forward_kinematics(&robot, &mut data, black_box(&q))));
    forward_kinematics(&robot, &mut data, &q);
    group.bench_function("jacobian", |b| b.iter(|| jacobian(&robot, black_box(&mut data))));
    group.bench_function("fk_jacobian", |b| {
        b.iter(|| {
            forward_kinematics(&robot, &mut data, black_box(&q));
            jacobian(&robot, &mut data);
        })
    });
    group.finish();
}

fn distance(c: &mut Criterion) {
    let robot = Robot::pa10();
    let mut data = KinematicsData::new(&robot);
    forward_kinematics(&robot, &mut data, &q_test());
    let segment = &robot.segments()[1];
    let (a, b_) = (point_position(&data, &segment.start), point_position(&data, &segment.end));
    let center = Point3::new(0.6, 0.0, 0.5);
    let mut group = c.benchmark_group("distance");
    group.bench_function("segment_sphere", |b| {
        b.iter(|| segment_sphere(black_box(&a), black_box(&b_), 0.0, black_box(&center), 0.1))
    });
    // Everything a network step needs from the problem: FK, cost, gradient, 3 constraints and their gradients.
    let problem = Problem::new(robot.clone(), vec![Sphere::new([0.6, 0.0, 0.5], 0.1).into()], 0.01)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut eval = problem.evaluation();
    // Two configurations in turn, so every call evaluates afresh (the same one twice is cached).
    let q = q_test();
    let mut q_other = q.clone();
    q_other[2] += 1e-3;
    let target = Point3::new(0.6, 0.2, 0.5);
    let mut flip = false;
    group.bench_function("problem_evaluate_1_sphere", |b| {
        b.iter(|| {
            flip = !flip;
            problem.evaluate(&mut eval, black_box(if flip { &q } else { &q_other }), &Goal::from(target), true)
        })
    });
    group.finish();
}

fn shapes(c: &mut Criterion) {
    let solid = |(v, f): Mesh| -> Obstacle { Shape::TriMesh(TriMesh::new(v, f, Isometry3::identity(), true)).into() };
    let cube: Obstacle = Shape::Box(Cuboid::new([0.6, 0.6, 0.6], Isometry3::identity())).into();
    let ball = solid(uv_sphere(0.5, 12));
    // A block with a post through it, one file of two overlapping closed shells.
    let (mut v, mut f) = box_shell([-0.5, -0.5, -0.1], [0.5, 0.5, 0.1], 0);
    let (pv, pf) = box_shell([-0.05, -0.05, -0.6], [0.05, 0.05, 0.6], 8);
    v.extend(pv);
    f.extend(pf);
    let assembly = solid((v, f));
    let (near_a, near_b) = (Point3::new(-0.5, 0.2, 0.9), Point3::new(0.5, 0.1, 0.8));
    let (across_a, across_b) = (Point3::new(-0.9, 0.13, 0.05), Point3::new(0.9, -0.11, 0.02));
    let (centre_a, centre_b) = (Point3::new(-1.0, -0.7, -0.4), Point3::new(1.0, 0.7, 0.4));
    let mut group = c.benchmark_group("shapes");
    let cases: [(&str, &Obstacle, &Point3<f64>, &Point3<f64>); 6] = [
        ("box_apart", &cube, &near_a, &near_b),
        ("box_through_centre", &cube, &centre_a, &centre_b),
        ("mesh_one_shell_apart", &ball, &near_a, &near_b),
        ("mesh_one_shell_across", &ball, &across_a, &across_b),
        ("mesh_two_shells_apart", &assembly, &near_a, &near_b),
        ("mesh_two_shells_across", &assembly, &across_a, &across_b),
    ];
    for (name, obstacle, a, b_) in cases {
        // A case measures what its name says: apart is positive, through and across negative.
        let clearance = obstacle.proximity(a, b_, 0.02).clearance;
        assert!(clearance.is_finite() && (clearance > 0.0) == name.ends_with("apart"), "{name}: {clearance}");
        group.bench_function(name, |b| b.iter(|| obstacle.proximity(black_box(a), black_box(b_), 0.02)));
    }
    group.finish();
}

criterion_group!(benches, kinematics, distance, shapes);
criterion_main!(benches);
