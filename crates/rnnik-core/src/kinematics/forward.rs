//! Forward kinematics: every joint frame and the tip pose.

use nalgebra::{IsometryMatrix3, Matrix3, Point3, Rotation3, Vector3};

use super::data::KinematicsData;
use crate::Real;
use crate::model::{JointKind, LinkBody, LinkPoint, Robot};

/// Computes every joint frame and the tip (tool) pose for configuration `q` (length `dof`, rad or
/// m) into `data`, in the world frame (the base frame unless the robot was placed with
/// [`Robot::with_base`]). Does not allocate. `data` must have been made for `robot`
/// ([`KinematicsData::new`]), whose placement it keeps. `q` must have `robot.dof()` entries (checked in debug builds;
/// the solvers check user input before calling this).
pub fn forward_kinematics(robot: &Robot, data: &mut KinematicsData, q: &[Real]) {
    debug_assert_eq!(q.len(), robot.dof());
    let mut current = IsometryMatrix3::identity();
    for (i, (joint, &qi)) in robot.joints.iter().zip(q).enumerate() {
        let frame = match i {
            0 if robot.placed => compose(&robot.base, &joint.origin),
            0 => joint.origin,
            _ => compose(&current, &joint.origin),
        };
        data.joint_origins[i] = Point3::from(frame.translation.vector);
        let axis = joint.axis.into_inner();
        current = if joint.kind == JointKind::Revolute && axis == Vector3::z() {
            // The common case (every DH joint): turning about the frame's own z mixes two columns.
            let r = frame.rotation.matrix();
            // libm's (musl's) sincos: within an ulp, the same bits on every platform, and about
            // two thirds of the instructions of glibc's.
            let (s, c) = libm::sincos(qi);
            let (x, y, z) = (r.column(0), r.column(1), r.column(2));
            data.joint_axes[i] = z.into_owned();
            let rotated = Matrix3::from_columns(&[x * c + y * s, y * c - x * s, z.into_owned()]);
            IsometryMatrix3::from_parts(frame.translation, Rotation3::from_matrix_unchecked(rotated))
        } else {
            data.joint_axes[i] = frame.rotation * axis;
            frame * joint.motion(qi)
        };
        data.moving_frames[i] = current;
    }
    data.tip = current * robot.tcp;
}

/// `a * b`, with a shortcut when `b`'s rotation is about x alone (every DH row's `Rx(alpha)`, many
/// URDF origins): two columns mix instead of a full 3 x 3 product.
#[inline(always)]
fn compose(a: &IsometryMatrix3<Real>, b: &IsometryMatrix3<Real>) -> IsometryMatrix3<Real> {
    let rb = b.rotation.matrix();
    let about_x = rb[(0, 0)] == 1.0 && rb[(1, 0)] == 0.0 && rb[(2, 0)] == 0.0 && rb[(0, 1)] == 0.0 && rb[(0, 2)] == 0.0;
    if !about_x {
        return a * b;
    }
    let (c, s) = (rb[(1, 1)], rb[(2, 1)]);
    let ra = a.rotation.matrix();
    let (x, y, z) = (ra.column(0), ra.column(1), ra.column(2));
    let rotation = Matrix3::from_columns(&[x.into_owned(), y * c + z * s, z * c - y * s]);
    let translation = a.translation.vector + ra * b.translation.vector;
    IsometryMatrix3::from_parts(translation.into(), Rotation3::from_matrix_unchecked(rotation))
}

/// Position of a link point (world frame, m) after [`forward_kinematics`].
#[inline]
pub fn point_position(data: &KinematicsData, point: &LinkPoint) -> Point3<Real> {
    let local = Point3::from(point.offset);
    match point.carried_by {
        0 => data.base * local,
        k => data.moving_frames[k - 1] * local,
    }
}

/// The frame (world from link) of a link body after [`forward_kinematics`]: its carrying
/// joint's moving frame (the base for a fixed body) composed with the body's offset.
#[inline]
pub fn body_frame(data: &KinematicsData, body: &LinkBody) -> IsometryMatrix3<Real> {
    match body.carried_by {
        0 => data.base * body.offset,
        k => data.moving_frames[k - 1] * body.offset,
    }
}
