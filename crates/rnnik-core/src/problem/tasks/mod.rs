//! The least-squares tasks a waypoint's cost is made of: each gives rows of a residual `r(q)` and
//! of its Jacobian, and the cost is `1/2 |r|^2` over the stacked rows (pink's and mink's tasks).
//!
//! Convention: a task's Jacobian `J` is the one with `r(q + dq) = r(q) - J dq + O(|dq|^2)`, so the
//! position task's `J` is the position Jacobian, the gradient of the cost is `-J^T r` and its
//! Gauss-Newton Hessian `J^T J`.

mod free_axis;
mod least_motion;
mod orientation;
mod position;
mod posture;
mod task;

use std::sync::Arc;

use crate::model::Robot;
use crate::problem::Objectives;

pub use free_axis::FreeAxis;
pub use least_motion::LeastMotion;
pub(crate) use orientation::Angular;
pub use orientation::{Orientation, OrientationWeights, inverse_left_jacobian, log_so3};
pub use position::Position;
pub use posture::Posture;
pub use task::{ErrorKind, Task, TaskInput, TaskRows};

/// The tasks of a problem whose pose targets are weighed by `weights`, in stacking order, and
/// after them the secondary objectives of `objectives` that are on (for `robot`): the one place
/// a task is registered.
pub(crate) fn stack(weights: &OrientationWeights, objectives: &Objectives, robot: &Robot) -> Tasks {
    let orientation: Arc<dyn Task> = match FreeAxis::new(weights) {
        Some(free) => Arc::new(free),
        None => Arc::new(Orientation::new(weights)),
    };
    let mut list: Vec<Arc<dyn Task>> = vec![Arc::new(Position), orientation];
    if objectives.posture_weight > 0.0 {
        let reference = objectives.posture_reference(robot);
        list.push(Arc::new(Posture { scale: objectives.posture_weight.sqrt(), reference }));
    }
    if objectives.least_motion_weight > 0.0 {
        list.push(Arc::new(LeastMotion { scale: objectives.least_motion_weight.sqrt(), dof: robot.dof() }));
    }
    Tasks::new(list)
}

/// A problem's tasks, in stacking order. Two stacks are equal when they list the same tasks by
/// name: their parameters come from the problem's own fields, which the problem compares.
#[derive(Debug, Clone)]
pub(crate) struct Tasks {
    list: Vec<Arc<dyn Task>>,
    /// The built-in stack `list` is, if it is one.
    built_in: BuiltIn,
}

/// The built-in stacks by value, recognised once when the stack is made: the problem evaluates
/// them with every call inlined and every height fixed (most evaluations of a track are of one
/// of these), any other stack through `dyn Task`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum BuiltIn {
    Pose(Position, Orientation),
    FreeAxis(Position, FreeAxis),
    /// Not a built-in stack: the list, task by task.
    None,
}

impl Tasks {
    /// The stack of `list`, in this order.
    pub(crate) fn new(list: Vec<Arc<dyn Task>>) -> Self {
        let built_in = match list.as_slice() {
            [first, second] => match (as_a::<Position>(first), as_a::<Orientation>(second), as_a::<FreeAxis>(second)) {
                (Some(&p), Some(&o), _) => BuiltIn::Pose(p, o),
                (Some(&p), _, Some(&f)) => BuiltIn::FreeAxis(p, f),
                _ => BuiltIn::None,
            },
            _ => BuiltIn::None,
        };
        Self { list, built_in }
    }

    /// The tasks, in stacking order.
    pub(crate) fn list(&self) -> &[Arc<dyn Task>] {
        &self.list
    }

    /// The built-in stack this is, if it is one.
    pub(crate) fn built_in(&self) -> BuiltIn {
        self.built_in
    }

    /// The most rows the stack can give: the stacked buffers' height.
    pub(crate) fn max_rows(&self) -> usize {
        self.list.iter().map(|task| task.max_rows()).sum()
    }
}

/// `task` as a `T`, if it is one.
fn as_a<T: Task>(task: &Arc<dyn Task>) -> Option<&T> {
    let any: &dyn std::any::Any = &**task;
    any.downcast_ref::<T>()
}

impl PartialEq for Tasks {
    fn eq(&self, other: &Self) -> bool {
        self.list.len() == other.list.len() && self.list.iter().zip(&other.list).all(|(a, b)| a.name() == b.name())
    }
}
