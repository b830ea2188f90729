//! Profiling aid: tracks the paper's circle (optionally without the obstacle) many times.
use rnnik_core::scenarios::paper_circle;
use rnnik_core::{Solver, SolverSettings, Trajectory};
fn main() {
    let free = std::env::args().any(|a| a == "--free");
    let sc = paper_circle();
    let obstacles = if free { vec![] } else { sc.obstacles.clone() };
    let solver = Solver::new(sc.robot.clone(), obstacles, SolverSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = solver.workspace();
    let mut t = Trajectory::with_capacity(0, 0, 0);
    for _ in 0..50 {
        solver.track_with(&mut ws, &sc.waypoints, &sc.q0, Some(sc.dt), &mut t).unwrap_or_else(|e| panic!("{e}"));
    }
    println!("{}", t.converged_count());
}
