//! Solving one waypoint and tracking a path of them: the public solver.

mod parallel;
mod settings;
mod solution;
mod solver;
mod status;
mod trajectory;
mod workspace;

pub use parallel::{MAX_THREADS, thread_count};
pub use settings::SolverSettings;
pub use solution::Solution;
pub use solver::Solver;
pub use status::Status;
pub use trajectory::{Trajectory, WaypointReport};
pub use workspace::Workspace;
