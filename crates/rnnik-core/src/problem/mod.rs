//! The path-planning problem of one waypoint: its tasks, the box, the clearance pairs, and their
//! evaluation.

mod bounds;
mod evaluation;
mod pairs;
mod planning;
mod target;
pub mod tasks;

pub use bounds::Bounds;
pub use evaluation::Evaluation;
pub use pairs::{Exclusion, Pair, SELF_COLLISION_SAMPLES, SelfCollision};
pub use planning::{CULL_DISTANCE, Problem};
pub use target::{Goal, Target};
pub use tasks::OrientationWeights;
