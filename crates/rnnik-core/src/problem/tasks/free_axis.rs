//! The free-axis task: a pose target whose orientation leaves one tool axis free (a drill, a
//! nozzle, a suction cup).
//!
//! A zero weight on a component of `log(R^T R_d)` does not free the axis (the other components
//! still change when the tool turns about it), so the residual is the chordal axis error
//! `r = w (M a - a)` with `M = R^T R_d`, `a` the free tool axis and `w` the mean of the other two
//! weights: zero exactly when the tool axis and the target axis align. Jacobian (in the sense of
//! [`super`]) `-w [M a]x R^T J_w`, `J_w` the angular rows of the geometric Jacobian; the error is
//! the angle between `R a` and `R_d a`.

use nalgebra::Vector3;

use super::orientation::{Angular, OrientationWeights, angular_rows, skew};
use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::problem::Goal;

/// The orientation task with tool axis `axis` (0, 1, 2: x, y, z) free; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeAxis {
    axis: usize,
    /// The mean of the two non-zero weights (m/rad).
    weight: Real,
}

impl FreeAxis {
    /// The task for `weights` with exactly one zero weight, the free axis; `None` otherwise.
    pub fn new(weights: &OrientationWeights) -> Option<Self> {
        let axis = weights.free_axis()?;
        let [w0, w1, w2] = weights.weights();
        Some(Self { axis, weight: (w0 + w1 + w2) / 2.0 })
    }

    /// The rows for a pose target (`None` for a position target), before the columns.
    #[inline]
    pub(crate) fn angular(&self, input: &TaskInput<'_>) -> Option<Angular> {
        let goal = input.goal.rotation.as_ref()?;
        let m = input.rotation.inverse() * goal;
        let (w, axis) = (self.weight, Vector3::ith(self.axis, 1.0));
        let c = m.matrix().column(self.axis).into_owned();
        let matrix = skew(&c) * input.rotation.matrix().transpose() * (-w);
        Some(Angular { residual: (c - axis) * w, matrix, error: axis.cross(&c).norm().atan2(axis.dot(&c)) })
    }
}

impl Task for FreeAxis {
    fn name(&self) -> &'static str {
        "free_axis"
    }

    fn max_rows(&self) -> usize {
        3
    }

    fn rows(&self, goal: &Goal) -> usize {
        if goal.rotation.is_some() { 3 } else { 0 }
    }

    fn error_kind(&self) -> ErrorKind {
        ErrorKind::Orientation
    }

    #[inline]
    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
        let Some(Angular { residual, matrix, error }) = self.angular(input) else { return 0.0 };
        rows.set_residual(residual.as_slice());
        angular_rows(input, &matrix, rows);
        error
    }
}
