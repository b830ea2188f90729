//! The position task: the tool point onto the target point, `r = p_d - p(q)` (m).

use nalgebra::Vector3;

use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::kinematics::add_point_hessian_along;
use crate::model::JointKind;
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
        // The linear columns straight into place, `z_i x (p - o_i)` for a revolute joint and
        // `z_i` for a prismatic one: every position waypoint's hot path.
        let kin = input.kinematics;
        let joints = input.robot.joints().iter().zip(&kin.joint_axes).zip(&kin.joint_origins);
        rows.set_columns3(joints.map(|((joint, z), o)| match joint.kind {
            JointKind::Revolute => z.cross(&(input.position - o)),
            JointKind::Prismatic => *z,
        }));
        r.norm()
    }

    /// `sum_k r_k d^2 r_k / dq^2 = -sum_k r_k d^2 p_k / dq^2`, as `r = p_d - p`.
    fn add_curvature(&self, input: &TaskInput<'_>, residual: &[Real], hessian: &mut nalgebra::DMatrix<Real>) {
        let r = Vector3::new(residual[0], residual[1], residual[2]);
        let n = input.robot.dof();
        add_point_hessian_along(input.robot, input.kinematics, input.position, n, &r, -1.0, hessian);
    }
}
