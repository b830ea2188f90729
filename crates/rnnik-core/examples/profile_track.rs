//! Profiling aid: tracks the paper's circle (optionally without the obstacle) many times.
//!
//! Options: `--free` drops the obstacle; `--pose` tracks the pose circle (`circle_pose`) instead;
//! `--posture` turns the posture objective on (weight 0.1 m^2/rad^2, or `--weight W`, towards
//! mid-range) and also prints the mean distance of the joints from mid-range;
//! `--cold-pose` instead solves 200 random reachable poses cold from one seed with 16 restarts,
//! 50 times over, and prints the median solve time, the attempts and how many converged;
//! `--acceleration A` gives every joint the acceleration limit `A` (rad/s^2).
use rnnik_core::kinematics::{KinematicsData, forward_kinematics};
use rnnik_core::scenarios::{paper_circle, paper_circle_pose};
use rnnik_core::{Robot, Solver, SolverSettings, Target, Trajectory};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    if has("--cold-pose") {
        cold_pose();
        return;
    }
    let free = has("--free");
    let sc = if has("--pose") { paper_circle_pose() } else { paper_circle() };
    let targets = sc.targets();
    let obstacles = if free { vec![] } else { sc.obstacles.clone() };
    let acceleration =
        args.iter().position(|a| a == "--acceleration").and_then(|i| args.get(i + 1)?.parse::<f64>().ok());
    let weight = args
        .iter()
        .position(|a| a == "--weight")
        .and_then(|i| args.get(i + 1))
        .map_or(0.1, |w| w.parse().unwrap_or_else(|e| panic!("--weight: {e}")));
    let mut settings = SolverSettings { acceleration_limits: acceleration.map(|a| vec![a; 7]), ..Default::default() };
    if has("--posture") {
        settings.objectives.posture_weight = weight;
    }
    let solver = Solver::new(sc.robot.clone(), obstacles, settings).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = solver.workspace();
    let mut t = Trajectory::with_capacity(0, 0, 0);
    for _ in 0..50 {
        solver.track_with(&mut ws, &targets, &sc.q0, Some(sc.dt), &mut t).unwrap_or_else(|e| panic!("{e}"));
    }
    let mut times: Vec<f64> = t.waypoints.iter().map(|w| w.solve_time).collect();
    times.sort_by(f64::total_cmp);
    let rhs: usize = t.waypoints.iter().map(|w| w.stats.rhs_evals).sum();
    println!(
        "{}: {} of {} converged, median solve_time {:.2} us, {:.1} rhs evaluations per waypoint",
        sc.name,
        t.converged_count(),
        t.len(),
        times.get(times.len() / 2).copied().unwrap_or(f64::NAN) * 1e6,
        rhs as f64 / t.len().max(1) as f64
    );
    {
        let mid: Vec<f64> = sc.robot.joints().iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
        let off: f64 = t.q.row_iter().map(|q| q.iter().zip(&mid).map(|(a, b)| (a - b).abs()).sum::<f64>()).sum();
        let weight = if has("--posture") { weight } else { 0.0 };
        println!("posture weight {weight}: mean |q - q_mid| {:.6} rad per joint", off / (t.len() * mid.len()) as f64);
    }
}

/// 200 reachable poses (the flange at seeded random configurations, the benches' generator),
/// solved cold from q = (0, 30, 0, 60, 0, 45, 0) deg with 16 restarts.
fn cold_pose() {
    let robot = Robot::pa10();
    let mut state: u64 = 7;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut data = KinematicsData::new(&robot);
    let targets: Vec<Target> = (0..200)
        .map(|_| {
            let q: Vec<f64> = robot.joints().iter().map(|j| j.lower + uniform() * (j.upper - j.lower)).collect();
            forward_kinematics(&robot, &mut data, &q);
            Target::from(data.tip)
        })
        .collect();
    let q0: Vec<f64> = [0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0].iter().map(|v: &f64| v.to_radians()).collect();
    let settings = SolverSettings { restarts: 16, ..Default::default() };
    let solver = Solver::new(robot, Vec::new(), settings).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = solver.workspace();
    let mut solution = solver.empty_solution();
    let mut times = Vec::with_capacity(targets.len() * 50);
    let (mut converged, mut attempts, mut restarted, mut rhs) = (0, 0, 0, 0);
    for pass in 0..50 {
        for target in &targets {
            solver.solve_with(&mut ws, *target, &q0, &mut solution).unwrap_or_else(|e| panic!("{e}"));
            times.push(solution.diagnostics.solve_time);
            if pass == 0 {
                converged += usize::from(solution.converged());
                attempts += solution.diagnostics.attempts;
                restarted += usize::from(solution.diagnostics.attempts > 1);
                rhs += solution.diagnostics.stats.rhs_evals;
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let n = targets.len() as f64;
    println!(
        "cold poses (restarts 16): {converged} of {} converged, {restarted} restarted, {:.2} attempts and {:.1} rhs \
         evaluations per solve, solve_time median {:.2} us, p90 {:.2} us, mean {:.2} us",
        targets.len(),
        attempts as f64 / n,
        rhs as f64 / n,
        times[times.len() / 2] * 1e6,
        times[times.len() * 9 / 10] * 1e6,
        times.iter().sum::<f64>() / times.len() as f64 * 1e6
    );
}
