//! The position task: the tool point onto the target point, `r = p_d - p(q)` (m).

use nalgebra::{Point3, Vector3};

use crate::Real;

/// The position residual `p_d - p` (m) and the position error `|p_d - p|`. Its Jacobian is the
/// position (linear) block of the tool's geometric Jacobian.
#[inline]
pub(crate) fn position_task(goal: &Point3<Real>, position: &Point3<Real>) -> (Vector3<Real>, Real) {
    let residual = goal - position;
    (residual, residual.norm())
}
