//! The posture objective as rows of a task: `r = sqrt(w) (q_ref - q)`, joint centering.

use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::problem::Goal;

/// `r = sqrt(w) (q_ref - q)` (`dof` rows; cost `1/2 w |q - q_ref|^2`), Jacobian `sqrt(w) I`.
/// A secondary objective: its error is held to no tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    /// `sqrt(w)` of the weight `w` (m/rad).
    pub scale: Real,
    /// `q_ref` (rad or m, one value per joint).
    pub reference: Vec<Real>,
}

impl Task for Posture {
    fn name(&self) -> &'static str {
        "posture"
    }

    fn max_rows(&self) -> usize {
        self.reference.len()
    }

    fn rows(&self, _goal: &Goal) -> usize {
        self.reference.len()
    }

    fn error_kind(&self) -> ErrorKind {
        ErrorKind::Objective
    }

    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
        joint_rows(self.scale, &self.reference, input.q, rows)
    }
}

/// Writes the rows `scale (reference - q)` with Jacobian `scale I`; returns `|reference - q|`.
pub(super) fn joint_rows(scale: Real, reference: &[Real], q: &[Real], rows: &mut TaskRows<'_>) -> Real {
    let mut squares = 0.0;
    rows.set_residual_with(|r| {
        for ((r, &target), &value) in r.iter_mut().zip(reference).zip(q) {
            *r = scale * (target - value);
            squares += (target - value) * (target - value);
        }
    });
    rows.set_diagonal(scale);
    squares.sqrt()
}
