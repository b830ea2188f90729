//! Geometric and point Jacobians in the world frame.

use nalgebra::{Matrix3xX, Point3, Vector3};

use super::data::KinematicsData;
use crate::Real;
use crate::model::{JointKind, Robot};

/// Linear velocity of point `p` per unit speed of joint `i`: `z_i x (p - o_i)` for a revolute
/// joint, `z_i` for a prismatic one.
#[inline]
fn linear_column(robot: &Robot, data: &KinematicsData, i: usize, p: &Point3<Real>) -> Vector3<Real> {
    let z = &data.joint_axes[i];
    match robot.joints[i].kind {
        JointKind::Revolute => z.cross(&(p - data.joint_origins[i])),
        JointKind::Prismatic => *z,
    }
}

/// Fills `data.jacobian` with the tip's geometric Jacobian (6 x dof, linear rows then angular,
/// world frame) from the frames of the last [`forward_kinematics`](super::forward_kinematics).
pub fn jacobian(robot: &Robot, data: &mut KinematicsData) {
    let p = Point3::from(data.tip.translation.vector);
    for i in 0..robot.dof() {
        let linear = linear_column(robot, data, i, &p);
        let angular = match robot.joints[i].kind {
            JointKind::Revolute => data.joint_axes[i],
            JointKind::Prismatic => Vector3::zeros(),
        };
        let mut column = data.jacobian.column_mut(i);
        column.fixed_rows_mut::<3>(0).copy_from(&linear);
        column.fixed_rows_mut::<3>(3).copy_from(&angular);
    }
}

/// Calls `f(i, column)` with each column `i < carried_by` of the position Jacobian (world frame)
/// of the point `p` carried by the first `carried_by` joints, so a caller can store or use the
/// columns where it wants them without an intermediate matrix.
#[inline]
pub fn for_each_linear_column(
    robot: &Robot,
    data: &KinematicsData,
    p: &Point3<Real>,
    carried_by: usize,
    mut f: impl FnMut(usize, Vector3<Real>),
) {
    for i in 0..carried_by {
        f(i, linear_column(robot, data, i, p));
    }
}

/// Position Jacobian (3 x dof, world frame) of a point `p` carried by the first `carried_by`
/// joints: columns after `carried_by` are zero. `out` must have `dof` columns.
pub fn point_jacobian(
    robot: &Robot,
    data: &KinematicsData,
    p: &Point3<Real>,
    carried_by: usize,
    out: &mut Matrix3xX<Real>,
) {
    for i in 0..robot.dof() {
        let column = if i < carried_by { linear_column(robot, data, i, p) } else { Vector3::zeros() };
        out.column_mut(i).copy_from(&column);
    }
}

/// Adds `scale * J_p^T u` to `out` (length `dof`), where `J_p` is the position Jacobian of the point
/// `p` carried by the first `carried_by` joints. This is the gradient contribution of a distance
/// along `u` without forming the Jacobian.
#[inline(always)]
pub fn add_point_jacobian_transpose(
    robot: &Robot,
    data: &KinematicsData,
    p: &Point3<Real>,
    carried_by: usize,
    u: &Vector3<Real>,
    scale: Real,
    out: &mut [Real],
) {
    for (i, slot) in out.iter_mut().enumerate().take(carried_by) {
        *slot += scale * linear_column(robot, data, i, p).dot(u);
    }
}

/// Adds `scale * sum_k u_k d^2 p_k / dq_i dq_j` to `out` (`dof x dof`): the second derivative of
/// `u . p` for the point `p` carried by the first `carried_by` joints, with `u` held fixed. For
/// `i <= j` and both revolute it is `u . (z_i x (z_j x (p - o_j)))`; a revolute `i` before a
/// prismatic `j` gives `u . (z_i x z_j)`; a prismatic `i` gives 0.
pub fn add_point_hessian_along(
    robot: &Robot,
    data: &KinematicsData,
    p: &Point3<Real>,
    carried_by: usize,
    u: &Vector3<Real>,
    scale: Real,
    out: &mut nalgebra::DMatrix<Real>,
) {
    for j in 0..carried_by {
        let zj = data.joint_axes[j];
        let along_j = match robot.joints[j].kind {
            JointKind::Revolute => zj.cross(&(p - data.joint_origins[j])),
            JointKind::Prismatic => zj,
        };
        for i in 0..=j {
            if robot.joints[i].kind == JointKind::Prismatic {
                continue;
            }
            let value = scale * u.dot(&data.joint_axes[i].cross(&along_j));
            out[(i, j)] += value;
            if i != j {
                out[(j, i)] += value;
            }
        }
    }
}
