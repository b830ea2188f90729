//! Profiling aid: cold collision-free pose IK on the Panda with link bodies, the way GPU
//! libraries measure it: targets from random collision-free configurations, restarts on.
//!
//! `cold_panda [hulls|capsules] [n] [restarts]`: a table and three boxes, self-collision on,
//! margin 0; `n` (default 1000) targets, solved cold from mid-range. Prints the median, p90 and
//! mean solve time, the success rate, and the false claims: converged solutions that an
//! independent check (parry on the placed bodies against every obstacle) finds in collision.
use nalgebra::Isometry3;
use rnnik_core::collision::{Cuboid, Obstacle, shape_proximity};
use rnnik_core::kinematics::{KinematicsData, forward_kinematics};
use rnnik_core::{CollisionMode, Robot, Solver, SolverSettings, Target};

fn scene() -> Vec<Obstacle> {
    vec![
        Obstacle::new(Cuboid::new([0.5, 0.7, 0.02], Isometry3::translation(0.6, 0.0, -0.03))).with_name("table"),
        Obstacle::new(Cuboid::new([0.06, 0.06, 0.12], Isometry3::translation(0.55, 0.3, 0.12))).with_name("box_a"),
        Obstacle::new(Cuboid::new([0.06, 0.06, 0.12], Isometry3::translation(0.55, -0.3, 0.12))).with_name("box_b"),
        Obstacle::new(Cuboid::new([0.05, 0.2, 0.05], Isometry3::translation(0.75, 0.0, 0.6))).with_name("bar"),
    ]
}

/// The smallest clearance of the placed bodies of `robot` at `q` to `obstacles`, by parry
/// directly (not through the solver's pairs).
fn independent_clearance(robot: &Robot, obstacles: &[Obstacle], q: &[f64]) -> f64 {
    let identity = Isometry3::identity();
    let mut smallest = f64::INFINITY;
    for (_, shapes) in robot.link_bodies(q).unwrap_or_else(|e| panic!("{e}")) {
        for shape in shapes {
            let a = shape.parry_shape().unwrap_or_else(|e| panic!("{e:?}"));
            for obstacle in obstacles {
                let b = obstacle.shape().parry_shape().unwrap_or_else(|e| panic!("{e:?}"));
                let p = shape_proximity(&identity, &a, &identity, &b).unwrap_or_else(|e| panic!("{e:?}"));
                smallest = smallest.min(p.clearance);
            }
        }
    }
    smallest
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = match args.get(1).map(String::as_str) {
        Some("capsules") => CollisionMode::Capsules,
        _ => CollisionMode::Hulls,
    };
    let n: usize = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(1000);
    let restarts: usize = args.get(3).and_then(|v| v.parse().ok()).unwrap_or(16);
    let robot = Robot::panda(mode);
    let obstacles = scene();
    let settings =
        SolverSettings { restarts, safety_margin: 0.0, self_collision: true, self_margin: 0.0, ..Default::default() };
    let solver = Solver::new(robot.clone(), obstacles.clone(), settings).unwrap_or_else(|e| panic!("{e}"));
    let mut state: u64 = 7;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut data = KinematicsData::new(&robot);
    let mut kin = KinematicsData::new(&robot);
    let mut clearances = nalgebra::DVector::zeros(solver.problem().constraint_count());
    let mut targets = Vec::with_capacity(n);
    let mut drawn = 0;
    while targets.len() < n && drawn < 100 * n {
        drawn += 1;
        let q: Vec<f64> = robot.joints().iter().map(|j| j.lower + uniform() * (j.upper - j.lower)).collect();
        solver.problem().clearances(&mut kin, &q, &mut clearances);
        if clearances.iter().all(|&c| c > 0.0) {
            forward_kinematics(&robot, &mut data, &q);
            targets.push(Target::from(data.tip));
        }
    }
    let q0: Vec<f64> = robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let mut ws = solver.workspace();
    let mut solution = solver.empty_solution();
    let (mut converged, mut false_claims, mut attempts) = (0, 0, 0);
    let mut times = Vec::with_capacity(targets.len());
    for target in &targets {
        solver.solve_with(&mut ws, *target, &q0, &mut solution).unwrap_or_else(|e| panic!("{e}"));
        times.push(solution.diagnostics.solve_time);
        attempts += solution.diagnostics.attempts;
        if solution.converged() {
            converged += 1;
            if independent_clearance(&robot, &obstacles, solution.q.as_slice()) < -1e-9 {
                false_claims += 1;
            }
        }
    }
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    times.sort_by(f64::total_cmp);
    let at = |p: f64| times[((times.len() as f64 * p) as usize).min(times.len() - 1)] * 1e6;
    println!(
        "{mode:?}: {} collision-free targets of {drawn} drawn; {converged} converged ({:.1} %), {false_claims} false \
         claims; {:.2} attempts; solve_time median {:.1} us, p90 {:.1}, mean {:.1} us; {} pairs",
        targets.len(),
        100.0 * converged as f64 / targets.len() as f64,
        attempts as f64 / targets.len() as f64,
        at(0.5),
        at(0.9),
        mean * 1e6,
        solver.problem().constraint_count()
    );
}
