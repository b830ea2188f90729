//! Profiling aid: cold pose IK on a URDF arm, targets from uniform random configurations.
//!
//! `cold_urdf <urdf> <tip_link> [n] [restarts]`: solves `n` (default 1000) reachable poses cold
//! from the mid-range configuration, and prints the median, p90, p99 and mean solve time, the
//! success count and the attempts.
use rnnik_core::kinematics::{KinematicsData, forward_kinematics};
use rnnik_core::{Robot, Solver, SolverSettings, Target};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(path), Some(tip)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: cold_urdf <urdf> <tip_link> [n] [restarts]");
        std::process::exit(2);
    };
    let n: usize = args.get(3).and_then(|v| v.parse().ok()).unwrap_or(1000);
    let restarts: usize = args.get(4).and_then(|v| v.parse().ok()).unwrap_or(16);
    let robot = Robot::from_urdf_file(std::path::Path::new(path), None, tip).unwrap_or_else(|e| panic!("{e}"));
    let mut state: u64 = 7;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut data = KinematicsData::new(&robot);
    let targets: Vec<Target> = (0..n)
        .map(|_| {
            let q: Vec<f64> = robot.joints().iter().map(|j| j.lower + uniform() * (j.upper - j.lower)).collect();
            forward_kinematics(&robot, &mut data, &q);
            Target::from(data.tip)
        })
        .collect();
    let q0: Vec<f64> = robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let settings = SolverSettings { restarts, ..Default::default() };
    let solver = Solver::new(robot, Vec::new(), settings).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = solver.workspace();
    let mut solution = solver.empty_solution();
    let mut times = Vec::with_capacity(targets.len() * 3);
    let (mut converged, mut attempts, mut steps) = (0, 0, 0);
    for pass in 0..3 {
        for target in &targets {
            solver.solve_with(&mut ws, *target, &q0, &mut solution).unwrap_or_else(|e| panic!("{e}"));
            times.push(solution.diagnostics.solve_time);
            if pass == 0 {
                converged += usize::from(solution.converged());
                attempts += solution.diagnostics.attempts;
                steps += solution.diagnostics.stats.steps + solution.diagnostics.stats.rejected;
            }
        }
    }
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    times.sort_by(f64::total_cmp);
    let at = |p: f64| times[((times.len() as f64 * p) as usize).min(times.len() - 1)] * 1e6;
    println!(
        "{converged} of {n} converged; {:.2} attempts, {:.1} steps per solve; solve_time median {:.2} us, p90 {:.2}, \
         p99 {:.1}, mean {:.2} us",
        attempts as f64 / n as f64,
        steps as f64 / n as f64,
        at(0.5),
        at(0.9),
        at(0.99),
        mean * 1e6
    );
}
