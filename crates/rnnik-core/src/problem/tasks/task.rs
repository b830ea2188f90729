//! The task trait: what a term of the cost gives the problem that stacks it.

use nalgebra::{DMatrix, Point3, Rotation3, Vector3};

use crate::Real;
use crate::kinematics::KinematicsData;
use crate::model::Robot;
use crate::problem::Goal;

/// What a task reads at one configuration: the robot, the configuration with its joint frames
/// and tool frame (world frame), and the waypoint's goal.
#[derive(Debug, Clone, Copy)]
pub struct TaskInput<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// The configuration (rad or m, `dof` values).
    pub q: &'a [Real],
    /// Joint frames of the configuration.
    pub kinematics: &'a KinematicsData,
    /// Tool position (world frame, m).
    pub position: &'a Point3<Real>,
    /// Tool rotation (world frame).
    pub rotation: &'a Rotation3<Real>,
    /// The waypoint's target (world frame).
    pub goal: &'a Goal,
    /// The configuration the path is at (rad or m, `dof` values): the previous waypoint's
    /// solution when tracking, the start of a cold solve. Read by the least-motion objective.
    pub previous: &'a [Real],
}

/// Where a task writes its rows, in the problem's buffers: its entries of the stacked residual,
/// its rows of the stacked Jacobian (column `i` is joint `i`), and, as each column is written,
/// its share `-J_i^T r` of the cost's gradient. A task writes its residual first, then every
/// column once.
#[derive(Debug)]
pub struct TaskRows<'a> {
    residual: &'a mut [Real],
    /// The stacked Jacobian from the task's first row on, column-major.
    jacobian: &'a mut [Real],
    /// Distance between columns in `jacobian`.
    stride: usize,
    gradient: &'a mut [Real],
}

impl<'a> TaskRows<'a> {
    /// `residual` (the task's rows), rows `offset..offset + residual.len()` of the column-major
    /// `jacobian` with columns of `stride` entries, and the gradient it adds to.
    pub(crate) fn new(
        residual: &'a mut [Real],
        jacobian: &'a mut [Real],
        stride: usize,
        offset: usize,
        gradient: &'a mut [Real],
    ) -> Self {
        debug_assert!(offset + residual.len() <= stride && jacobian.len() >= stride * gradient.len());
        Self { residual, jacobian: &mut jacobian[offset..], stride, gradient }
    }

    /// The task's rows.
    pub fn rows(&self) -> usize {
        self.residual.len()
    }

    /// The columns (the robot's joints).
    pub fn columns(&self) -> usize {
        self.gradient.len()
    }

    /// Writes the residual (`rows` values, m).
    #[inline]
    pub fn set_residual(&mut self, residual: &[Real]) {
        self.residual.copy_from_slice(residual);
    }

    /// Writes column `i` of the task's Jacobian (`rows` values) and subtracts its product with
    /// the residual from the gradient's entry `i`.
    #[inline]
    pub fn set_column(&mut self, i: usize, column: &[Real]) {
        let start = i * self.stride;
        let slot = &mut self.jacobian[start..start + self.residual.len()];
        slot.copy_from_slice(column);
        let r = &*self.residual;
        // The first product starts the sum, as nalgebra's dot does (the bits of the fused loops
        // this replaced).
        let dot = match (column, r) {
            ([a0, a1, a2], [b0, b1, b2]) => a0 * b0 + a1 * b1 + a2 * b2,
            ([a0, a @ ..], [b0, b @ ..]) => a.iter().zip(b).fold(a0 * b0, |sum, (x, y)| sum + x * y),
            _ => 0.0,
        };
        self.gradient[i] -= dot;
    }

    /// Writes the residual (`rows` values, m) through `write`, which sees the stale buffer.
    #[inline]
    pub fn set_residual_with(&mut self, write: impl FnOnce(&mut [Real])) {
        write(self.residual);
    }

    /// Writes every column of a Jacobian `scale I` (a task of one row per joint) and its share
    /// `-scale r_i` of each gradient entry.
    #[inline]
    pub fn set_diagonal(&mut self, scale: Real) {
        let rows = self.residual.len();
        debug_assert!(rows == self.gradient.len());
        let slots = self.jacobian.chunks_mut(self.stride).zip(self.gradient.iter_mut());
        for (i, ((slot, gradient), &r)) in slots.zip(self.residual.iter()).enumerate() {
            slot[..rows].fill(0.0);
            slot[i] = scale;
            *gradient -= scale * r;
        }
    }

    /// [`TaskRows::set_column`] for a task of 3 rows.
    #[inline]
    pub fn set_column3(&mut self, i: usize, column: &Vector3<Real>) {
        self.set_column(i, column.as_slice());
    }

    /// [`TaskRows::set_column3`] for columns `0, 1, ...` in order, as many as `columns` gives
    /// (at most [`TaskRows::columns`]): one pass over the buffers, the built-in tasks' hot path.
    #[inline]
    pub fn set_columns3(&mut self, columns: impl IntoIterator<Item = Vector3<Real>>) {
        let &mut [r0, r1, r2] = &mut *self.residual else {
            // Not 3 rows: column by column, which rejects the mismatch.
            for (i, column) in columns.into_iter().enumerate().take(self.gradient.len()) {
                self.set_column(i, column.as_slice());
            }
            return;
        };
        // The task's rows of column i start at `i * stride` (`jacobian` starts at its first row).
        let slots = self.jacobian.chunks_mut(self.stride).zip(self.gradient.iter_mut());
        for ((slot, gradient), column) in slots.zip(columns) {
            slot[..3].copy_from_slice(column.as_slice());
            // The sum in set_column's order: the same bits.
            *gradient -= column.x * r0 + column.y * r1 + column.z * r2;
        }
    }
}

/// Which stop tolerance a task's error is held to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A distance (m), held to `position_tol`.
    Position,
    /// An angle (rad), held to `orientation_tol`.
    Orientation,
    /// A secondary objective's distance from its optimum (rad or m), held to no tolerance: it
    /// chooses among the configurations that meet the others.
    Objective,
}

/// A least-squares term of a waypoint's cost: `rows` entries of the residual `r(q)` and the
/// matching rows of its Jacobian, with `r(q + dq) = r(q) - J dq + O(|dq|^2)` (see [`super`]).
/// The problem stacks its tasks into one residual of any height, in registration order; the
/// cost is `1/2 |r|^2`, its gradient `-J^T r`, and a Gauss-Newton Hessian `J^T J`.
///
/// A new task is a type implementing this trait in a file of its own and one line in
/// `problem::tasks::stack`; nothing else changes (the evaluation sizes its buffers from
/// [`Task::max_rows`]).
pub trait Task: std::any::Any + std::fmt::Debug + Send + Sync {
    /// A short name (`"position"`), unique among a problem's tasks.
    fn name(&self) -> &'static str;

    /// The most rows [`Task::rows`] gives for any goal: sizes the stacked buffers once.
    fn max_rows(&self) -> usize;

    /// Rows of the residual for `goal`: 0 when the task does not apply to it (an orientation
    /// task for a position target).
    fn rows(&self, goal: &Goal) -> usize;

    /// Which tolerance the error of [`Task::evaluate`] is held to.
    fn error_kind(&self) -> ErrorKind;

    /// Writes the residual (`rows(goal)` values, m) and then every column of its Jacobian
    /// (`rows(goal) x dof`, rows in the order of the residual) into `rows`, and returns the error
    /// the stop test compares with the tolerance of [`Task::error_kind`]. The buffers hold stale
    /// values on entry. Must not allocate.
    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real;

    /// Adds the task's curvature, `sum_k r_k d^2 r_k / dq^2`, to `hessian` (`dof x dof`), given
    /// the residual [`Task::evaluate`] wrote: the part of the cost's exact Hessian that
    /// Gauss-Newton's `J^T J` leaves out. The default leaves it out
    /// (the model only has to be good enough for step control, which accepts steps by merit).
    fn add_curvature(&self, input: &TaskInput<'_>, residual: &[Real], hessian: &mut DMatrix<Real>) {
        let _ = (input, residual, hessian);
    }
}
