//! The position task: the tool point onto the target point, `r = p_d - p(q)` (m).

use nalgebra::Vector3;

use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::kinematics::{add_point_hessian_along, for_each_linear_column};
use crate::problem::Goal;

/// `r = p_d - p(q)` (3 rows, m); its Jacobian is the position (linear) block of the tool's
/// geometric Jacobian, and its error the distance `|p_d - p|`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Position;

impl Task for Position {
    fn name(&self) -> &'static str {
        "position"
    }

    fn max_rows(&self) -> usize {
        3
    }

    fn rows(&self, _goal: &Goal) -> usize {
        3
    }

    fn error_kind(&self) -> ErrorKind {
        ErrorKind::Position
    }

    #[inline]
    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
        let r = input.goal.position - input.position;
        rows.set_residual(r.as_slice());
        let n = input.robot.dof();
        // The linear columns straight into place: every position waypoint's hot path.
        for_each_linear_column(input.robot, input.kinematics, input.position, n, |i, linear| {
            rows.set_column3(i, &linear);
        });
        r.norm()
    }

    /// `sum_k r_k d^2 r_k / dq^2 = -sum_k r_k d^2 p_k / dq^2`, as `r = p_d - p`.
    fn add_curvature(&self, input: &TaskInput<'_>, residual: &[Real], hessian: &mut nalgebra::DMatrix<Real>) {
        let r = Vector3::new(residual[0], residual[1], residual[2]);
        let n = input.robot.dof();
        add_point_hessian_along(input.robot, input.kinematics, input.position, n, &r, -1.0, hessian);
    }
}
