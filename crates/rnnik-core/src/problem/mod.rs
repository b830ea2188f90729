//! The path-planning problem of one waypoint: its tasks, its limits (whose intersection is the
//! box), the clearance pairs, and their evaluation.

mod bodies;
mod bounds;
mod evaluation;
pub mod limits;
mod objectives;
mod pairs;
mod planning;
mod target;
pub mod tasks;

pub use bounds::Bounds;
pub use evaluation::Evaluation;
pub use limits::{Limit, PathSoFar};
pub use objectives::Objectives;
pub use pairs::{Exclusion, Pair, SELF_COLLISION_SAMPLES, SelfCollision};
pub use planning::{CULL_DISTANCE, Problem};
pub use target::{Goal, Target};
pub use tasks::{OrientationWeights, Task};
