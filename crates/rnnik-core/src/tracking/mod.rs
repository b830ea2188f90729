//! Solving one waypoint and tracking a path of them: the public solver.

mod diagnostics;
mod objectives;
mod parallel;
mod plan;
mod restarts;
mod settings;
mod solution;
mod solver;
mod status;
mod swept;
mod trajectory;
mod workspace;

pub use diagnostics::{DIAGNOSTIC_FIELDS, DiagnosticField, DiagnosticKind, DiagnosticValue, Diagnostics};
pub use parallel::{MAX_THREADS, thread_count};
pub use plan::{BranchOrigin, BranchReport, Plan, PlanReport, PlanSettings};
pub use restarts::restart_start;
pub use settings::{MAX_RESTARTS, SolverSettings};
pub use solution::Solution;
pub use solver::Solver;
pub use status::Status;
pub use swept::{MAX_SWEPT_SAMPLES, SweptReport, SweptStatus};
pub use trajectory::Trajectory;
pub use workspace::Workspace;
