//! Solver benchmarks: a cold solve (positions, and poses with restarts), per-waypoint tracking of
//! the paper's paths (with and without the obstacle) and of the pose circle, each integrator as its
//! own id, and batch throughput on 1 and 2 threads.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::nalgebra::Point3;
use rnnik::scenarios::{Scenario, paper_circle, paper_circle_pose, paper_rectangle};
use rnnik::{IntegratorKind, IntegratorSettings, Robot, Solver, SolverSettings, Target, Trajectory};

const KINDS: [IntegratorKind; 2] = [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5];

fn solver(robot: &Robot, obstacles: Vec<rnnik::collision::Obstacle>, kind: IntegratorKind) -> Solver {
    let settings =
        SolverSettings { integrator: IntegratorSettings { kind, ..Default::default() }, ..Default::default() };
    Solver::new(robot.clone(), obstacles, settings).unwrap_or_else(|e| panic!("{e}"))
}

/// Reachable targets: the flange at seeded random configurations.
pub fn random_targets(robot: &Robot, count: usize, seed: u64) -> Vec<Point3<f64>> {
    random_poses(robot, count, seed).iter().map(|t| t.position()).collect()
}

/// Reachable poses: the flange pose at seeded random configurations.
pub fn random_poses(robot: &Robot, count: usize, seed: u64) -> Vec<Target> {
    let mut state = seed;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut data = KinematicsData::new(robot);
    (0..count)
        .map(|_| {
            let q: Vec<f64> = robot.joints().iter().map(|j| j.lower + uniform() * (j.upper - j.lower)).collect();
            forward_kinematics(robot, &mut data, &q);
            Target::from(data.tip)
        })
        .collect()
}

fn seed() -> Vec<f64> {
    [0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0].iter().map(|v: &f64| v.to_radians()).collect()
}

fn cold_solve(c: &mut Criterion) {
    let robot = Robot::pa10();
    let targets = random_targets(&robot, 200, 7);
    let q0 = seed();
    let mut group = c.benchmark_group("cold_solve");
    group.throughput(Throughput::Elements(targets.len() as u64));
    for kind in KINDS {
        let solver = solver(&robot, Vec::new(), kind);
        let mut workspace = solver.workspace();
        let mut solution = solver.empty_solution();
        if kind == IntegratorKind::Dopri5 {
            group.sample_size(10);
        }
        group.bench_function(BenchmarkId::from_parameter(kind.as_str()), |b| {
            b.iter(|| {
                for target in &targets {
                    solver.solve_with(&mut workspace, target, &q0, &mut solution).unwrap_or_else(|e| panic!("{e}"));
                }
            })
        });
    }
    group.finish();
}

fn cold_pose_solve(c: &mut Criterion) {
    let robot = Robot::pa10();
    let targets = random_poses(&robot, 200, 7);
    let q0 = seed();
    let mut group = c.benchmark_group("cold_pose_solve");
    group.throughput(Throughput::Elements(targets.len() as u64));
    for restarts in [0usize, 16] {
        let settings = SolverSettings { restarts, ..Default::default() };
        let solver = Solver::new(robot.clone(), Vec::new(), settings).unwrap_or_else(|e| panic!("{e}"));
        let mut workspace = solver.workspace();
        let mut solution = solver.empty_solution();
        group.bench_function(BenchmarkId::new("restarts", restarts), |b| {
            b.iter(|| {
                for target in &targets {
                    solver.solve_with(&mut workspace, *target, &q0, &mut solution).unwrap_or_else(|e| panic!("{e}"));
                }
            })
        });
    }
    group.finish();
}

fn track_group(c: &mut Criterion, name: &str, scenario: &Scenario, with_obstacles: bool) {
    let targets = scenario.targets();
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(scenario.positions.len() as u64));
    for kind in KINDS {
        let obstacles = if with_obstacles { scenario.obstacles.clone() } else { Vec::new() };
        let solver = solver(&scenario.robot, obstacles, kind);
        let mut workspace = solver.workspace();
        let mut trajectory = Trajectory::with_capacity(0, 0, 0);
        if kind == IntegratorKind::Dopri5 {
            group.sample_size(10);
        }
        group.bench_function(BenchmarkId::from_parameter(kind.as_str()), |b| {
            b.iter(|| {
                solver
                    .track_with(&mut workspace, black_box(&targets), &scenario.q0, Some(scenario.dt), &mut trajectory)
                    .unwrap_or_else(|e| panic!("{e}"))
            })
        });
    }
    group.finish();
}

fn tracking(c: &mut Criterion) {
    track_group(c, "track_circle_free", &paper_circle(), false);
    track_group(c, "track_circle", &paper_circle(), true);
    track_group(c, "track_rectangle", &paper_rectangle(), true);
    track_group(c, "track_circle_pose_free", &paper_circle_pose(), false);
    track_group(c, "track_circle_pose", &paper_circle_pose(), true);
}

fn batch(c: &mut Criterion) {
    let robot = Robot::pa10();
    let targets = random_targets(&robot, 2000, 11);
    let q0 = seed();
    let solver = solver(&robot, Vec::new(), IntegratorKind::Rosenbrock);
    let mut group = c.benchmark_group("solve_many");
    group.throughput(Throughput::Elements(targets.len() as u64));
    group.sample_size(20);
    for threads in [1usize, 2] {
        group.bench_function(BenchmarkId::new("threads", threads), |b| {
            b.iter(|| solver.solve_many(&targets, &q0, Some(threads)).unwrap_or_else(|e| panic!("{e}")))
        });
    }
    group.finish();
}

/// The workcell scenario with its own settings (free tool axis, self-collision), with and without
/// the swept check, and among 95 more boxes far from the arm (culled by their bounding spheres).
fn workcell(c: &mut Criterion) {
    let scenario = rnnik::scenarios::workcell();
    let targets = scenario.targets();
    let mut group = c.benchmark_group("track_workcell");
    group.throughput(Throughput::Elements(targets.len() as u64));
    let base = scenario.settings().unwrap_or_else(|e| panic!("{e}"));
    let near_box = rnnik::Obstacle::new(rnnik::Cuboid::new(
        [0.05, 0.05, 0.05],
        rnnik::nalgebra::Isometry3::translation(0.2, -0.45, 0.5),
    ));
    let mut five = scenario.obstacles.clone();
    five.push(near_box);
    let mut hundred = five.clone();
    for k in 0..95 {
        let angle = k as f64 * 0.0661;
        let at = rnnik::nalgebra::Isometry3::translation(3.0 * angle.cos(), 3.0 * angle.sin(), 0.2 + 0.01 * k as f64);
        hundred.push(rnnik::Obstacle::new(rnnik::Cuboid::new([0.1, 0.1, 0.1], at)));
    }
    let cases = [
        ("self_collision", scenario.obstacles.clone(), false),
        ("self_collision_swept", scenario.obstacles.clone(), true),
        ("shapes_5", five, false),
        ("shapes_100", hundred, false),
    ];
    for (id, obstacles, swept_check) in cases {
        let settings = SolverSettings { swept_check, ..base.clone() };
        let solver = Solver::new(scenario.robot.clone(), obstacles, settings).unwrap_or_else(|e| panic!("{e}"));
        let mut workspace = solver.workspace();
        let mut trajectory = Trajectory::with_capacity(0, 0, 0);
        group.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                solver
                    .track_with(&mut workspace, black_box(&targets), &scenario.q0, Some(scenario.dt), &mut trajectory)
                    .unwrap_or_else(|e| panic!("{e}"))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cold_solve, cold_pose_solve, tracking, batch, workcell);
criterion_main!(benches);
