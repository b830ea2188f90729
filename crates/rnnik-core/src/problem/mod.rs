//! The path-planning problem of one waypoint: cost, constraints, their derivatives and the box.

mod bounds;
mod evaluation;
mod planning;

pub use bounds::Bounds;
pub use evaluation::Evaluation;
pub use planning::Problem;
