//! Solving one waypoint and tracking a path of them: the public solver.

mod settings;
mod solution;
mod solver;
mod status;
mod trajectory;
mod workspace;

pub use settings::SolverSettings;
pub use solution::Solution;
pub use solver::Solver;
pub use status::Status;
pub use trajectory::{Trajectory, WaypointReport};
pub use workspace::Workspace;
