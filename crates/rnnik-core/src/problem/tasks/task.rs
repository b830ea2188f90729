//! The task trait: what a term of the cost gives the problem that stacks it.

use nalgebra::{DMatrix, DMatrixViewMut, Point3, Rotation3};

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
}

/// Which stop tolerance a task's error is held to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A distance (m), held to `position_tol`.
    Position,
    /// An angle (rad), held to `orientation_tol`.
    Orientation,
}

/// A least-squares term of a waypoint's cost: `rows` entries of the residual `r(q)` and the
/// matching rows of its Jacobian, with `r(q + dq) = r(q) - J dq + O(|dq|^2)` (see [`super`]).
/// The problem stacks its tasks into one residual of any height, in registration order; the
/// cost is `1/2 |r|^2`, its gradient `-J^T r`, and a Gauss-Newton Hessian `J^T J`.
///
/// A new task is a type implementing this trait in a file of its own and one line in
/// [`super::stack`]; nothing else changes (the evaluation sizes its buffers from
/// [`Task::max_rows`]).
pub trait Task: std::fmt::Debug + Send + Sync {
    /// A short name (`"position"`), unique among a problem's tasks.
    fn name(&self) -> &'static str;

    /// The most rows [`Task::rows`] gives for any goal: sizes the stacked buffers once.
    fn max_rows(&self) -> usize;

    /// Rows of the residual for `goal`: 0 when the task does not apply to it (an orientation
    /// task for a position target).
    fn rows(&self, goal: &Goal) -> usize;

    /// Which tolerance the error of [`Task::evaluate`] is held to.
    fn error_kind(&self) -> ErrorKind;

    /// Writes the residual (`rows(goal)` values, m) and its Jacobian (`rows(goal) x dof`, rows
    /// in the order of the residual, columns in joint order) into the caller's buffers, and
    /// returns the error the stop test compares with the tolerance of [`Task::error_kind`].
    /// Both buffers hold stale values on entry; every entry must be written. Must not allocate.
    fn evaluate(&self, input: &TaskInput<'_>, residual: &mut [Real], jacobian: &mut DMatrixViewMut<'_, Real>) -> Real;

    /// Adds the task's curvature, `sum_k r_k d^2 r_k / dq^2`, to `hessian` (`dof x dof`), given
    /// the residual [`Task::evaluate`] wrote: the part of the cost's exact Hessian that
    /// Gauss-Newton's `J^T J` leaves out. The default leaves it out
    /// (the model only has to be good enough for step control, which accepts steps by merit).
    fn add_curvature(&self, input: &TaskInput<'_>, residual: &[Real], hessian: &mut DMatrix<Real>) {
        let _ = (input, residual, hessian);
    }
}
