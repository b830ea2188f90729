//! The least-motion objective as rows of a task: `r = sqrt(w) (q_prev - q)`.

use super::posture::joint_rows;
use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::problem::Goal;

/// `r = sqrt(w) (q_prev - q)` (`dof` rows; cost `1/2 w |q - q_prev|^2`), Jacobian `sqrt(w) I`,
/// `q_prev` the configuration the path is at ([`TaskInput::previous`]). A secondary objective:
/// its error is held to no tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeastMotion {
    /// `sqrt(w)` of the weight `w` (m/rad).
    pub scale: Real,
    /// The robot's joints: the task's rows.
    pub dof: usize,
}

impl Task for LeastMotion {
    fn name(&self) -> &'static str {
        "least_motion"
    }

    fn max_rows(&self) -> usize {
        self.dof
    }

    fn rows(&self, _goal: &Goal) -> usize {
        self.dof
    }

    fn error_kind(&self) -> ErrorKind {
        ErrorKind::Objective
    }

    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
        joint_rows(self.scale, input.previous, input.q, rows)
    }
}
