//! Scaling benchmarks: tracking the paper's circle among 1, 10 and 100 spheres, and cold solves
//! on chains of 6, 7 and 12 joints.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rnnik::collision::Obstacle;
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::nalgebra::Point3;
use rnnik::scenarios::paper_circle;
use rnnik::{Robot, Solver, SolverSettings, Sphere, Trajectory};

/// The scene's sphere plus `count - 1` small ones scattered away from the arm's path.
fn obstacles(count: usize) -> Vec<Obstacle> {
    let mut out: Vec<Obstacle> = vec![Sphere::new([0.6, 0.0, 0.5], 0.10).into()];
    for k in 1..count {
        let angle = k as f64 * 2.399_963; // golden angle: spread around the base
        let height = 0.2 + 1.2 * (k as f64 / count as f64);
        out.push(Sphere::new([-1.1 * angle.cos().abs() - 0.3, 1.1 * angle.sin(), height], 0.03).into());
    }
    out
}

fn obstacle_count(c: &mut Criterion) {
    let scenario = paper_circle();
    let mut group = c.benchmark_group("track_circle_obstacles");
    group.throughput(Throughput::Elements(scenario.positions.len() as u64));
    for count in [1usize, 10, 100] {
        let solver = Solver::new(scenario.robot.clone(), obstacles(count), SolverSettings::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let mut workspace = solver.workspace();
        let mut trajectory = Trajectory::with_capacity(0, 0, 0);
        group.bench_function(BenchmarkId::from_parameter(count), |b| {
            b.iter(|| {
                solver
                    .track_with(&mut workspace, &scenario.positions, &scenario.q0, Some(scenario.dt), &mut trajectory)
                    .unwrap_or_else(|e| panic!("{e}"))
            })
        });
    }
    group.finish();
}

fn chain_length(c: &mut Criterion) {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/rnnik-core/data/");
    let robots = [
        Robot::from_urdf_file(format!("{data}ur5_like.urdf"), None, "tool0").unwrap_or_else(|e| panic!("{e}")),
        Robot::pa10(),
        Robot::from_urdf_file(format!("{data}snake12.urdf"), None, "tip").unwrap_or_else(|e| panic!("{e}")),
    ];
    let mut group = c.benchmark_group("cold_solve_chain");
    for robot in robots {
        let mut kin = KinematicsData::new(&robot);
        let mut state = 99u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        // Targets near a seed (within 0.3 rad per joint) so every chain length solves the same kind of work.
        let seed: Vec<f64> = robot.joints().iter().map(|j| (0.3f64).clamp(j.lower, j.upper)).collect();
        let targets: Vec<Point3<f64>> = (0..100)
            .map(|_| {
                let q: Vec<f64> = robot
                    .joints()
                    .iter()
                    .zip(&seed)
                    .map(|(j, s)| (s + 0.6 * (uniform() - 0.5)).clamp(j.lower, j.upper))
                    .collect();
                forward_kinematics(&robot, &mut kin, &q);
                Point3::from(kin.tip.translation.vector)
            })
            .collect();
        let solver =
            Solver::new(robot.clone(), Vec::new(), SolverSettings::default()).unwrap_or_else(|e| panic!("{e}"));
        let mut workspace = solver.workspace();
        let mut solution = solver.empty_solution();
        group.throughput(Throughput::Elements(targets.len() as u64));
        group.bench_function(BenchmarkId::from_parameter(format!("{}_{}dof", robot.name(), robot.dof())), |b| {
            b.iter(|| {
                for target in &targets {
                    solver.solve_with(&mut workspace, target, &seed, &mut solution).unwrap_or_else(|e| panic!("{e}"));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, obstacle_count, chain_length);
criterion_main!(benches);
