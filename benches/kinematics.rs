//! Kinematics and distance micro-benchmarks: FK, Jacobian, both, and link-sphere proximity.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rnnik::collision::segment_sphere;
use rnnik::kinematics::{KinematicsData, forward_kinematics, jacobian, point_position};
use rnnik::nalgebra::Point3;
use rnnik::problem::{Goal, Problem};
use rnnik::{Robot, Sphere};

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

criterion_group!(benches, kinematics, distance);
criterion_main!(benches);
