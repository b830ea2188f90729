//! The least-squares tasks a waypoint's cost is made of: each gives rows of a residual `r(q)` and
//! of its Jacobian, and the cost is `1/2 |r|^2` over the stacked rows (pink's and mink's tasks).
//!
//! Convention: a task's Jacobian `J` is the one with `r(q + dq) = r(q) - J dq + O(|dq|^2)`, so the
//! position task's `J` is the position Jacobian, the gradient of the cost is `-J^T r` and its
//! Gauss-Newton Hessian `J^T J`.

mod free_axis;
mod orientation;
mod position;
mod task;

use std::sync::Arc;

pub use free_axis::FreeAxis;
pub use orientation::{Orientation, OrientationWeights, inverse_left_jacobian, log_so3};
pub use position::Position;
pub use task::{ErrorKind, Task, TaskInput, TaskRows};

/// The tasks of a problem whose pose targets are weighed by `weights`, in stacking order: the
/// one place a task is registered.
pub(crate) fn stack(weights: &OrientationWeights) -> Tasks {
    let orientation: Arc<dyn Task> = match FreeAxis::new(weights) {
        Some(free) => Arc::new(free),
        None => Arc::new(Orientation::new(weights)),
    };
    Tasks(vec![Arc::new(Position), orientation])
}

/// A problem's tasks, in stacking order. Two stacks are equal when they list the same tasks by
/// name: their parameters come from the problem's own fields, which the problem compares.
#[derive(Debug, Clone)]
pub(crate) struct Tasks(pub(crate) Vec<Arc<dyn Task>>);

impl Tasks {
    /// The most rows the stack can give: the stacked buffers' height.
    pub(crate) fn max_rows(&self) -> usize {
        self.0.iter().map(|task| task.max_rows()).sum()
    }
}

impl PartialEq for Tasks {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len() && self.0.iter().zip(&other.0).all(|(a, b)| a.name() == b.name())
    }
}
