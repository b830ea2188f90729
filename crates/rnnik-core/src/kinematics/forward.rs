//! Forward kinematics: every joint frame and the tip pose.

use nalgebra::Point3;

use super::data::KinematicsData;
use crate::Real;
use crate::model::{LinkPoint, Robot};

/// Computes every joint frame and the tip pose for configuration `q` (length `dof`, rad or m)
/// into `data`. Does not allocate. `q` must have `robot.dof()` entries (checked in debug builds;
/// the solvers check user input before calling this).
pub fn forward_kinematics(robot: &Robot, data: &mut KinematicsData, q: &[Real]) {
    debug_assert_eq!(q.len(), robot.dof());
    let mut current = nalgebra::IsometryMatrix3::identity();
    for (i, (joint, &qi)) in robot.joints.iter().zip(q).enumerate() {
        let frame = current * joint.origin;
        data.joint_origins[i] = Point3::from(frame.translation.vector);
        data.joint_axes[i] = frame.rotation * joint.axis.into_inner();
        current = frame * joint.motion(qi);
        data.moving_frames[i] = current;
    }
    data.tip = current * robot.tip;
}

/// Position of a link point (base frame, m) after [`forward_kinematics`].
#[inline]
pub fn point_position(data: &KinematicsData, point: &LinkPoint) -> Point3<Real> {
    let local = Point3::from(point.offset);
    match point.carried_by {
        0 => local,
        k => data.moving_frames[k - 1] * local,
    }
}
