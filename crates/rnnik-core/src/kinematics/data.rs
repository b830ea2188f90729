//! The kinematics workspace: joint frames of the last configuration, allocated once per robot.

use nalgebra::{IsometryMatrix3, Matrix6xX, Point3, Vector3};

use crate::Real;
use crate::model::Robot;

/// Joint frames and the tip pose of one configuration (Pinocchio's `Data`): create it once per
/// robot and thread with [`KinematicsData::new`], then [`forward_kinematics`](super::forward_kinematics)
/// refills it without allocating.
#[derive(Debug, Clone)]
pub struct KinematicsData {
    /// Origin of each joint's frame, world frame (m): `o_{i-1}` of the DH notation.
    pub joint_origins: Vec<Point3<Real>>,
    /// Each joint's unit axis, world frame: `z_{i-1}` of the DH notation.
    pub joint_axes: Vec<Vector3<Real>>,
    /// Each joint's frame after its motion, world frame.
    pub moving_frames: Vec<IsometryMatrix3<Real>>,
    /// The tip pose (the tool frame, the flange without a tool), world frame.
    pub tip: IsometryMatrix3<Real>,
    /// Where the base stands in the world (the robot's placement, copied here so that link
    /// points fixed to the base need nothing but this workspace).
    pub base: IsometryMatrix3<Real>,
    /// The geometric Jacobian of the tip (6 x dof): rows 0..3 linear (m per unit joint value),
    /// rows 3..6 angular (rad per unit joint value), world frame. Filled by
    /// [`jacobian`](super::jacobian).
    pub jacobian: Matrix6xX<Real>,
}

impl KinematicsData {
    /// A workspace sized for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        Self {
            joint_origins: vec![Point3::origin(); n],
            joint_axes: vec![Vector3::z(); n],
            moving_frames: vec![IsometryMatrix3::identity(); n],
            tip: IsometryMatrix3::identity(),
            base: robot.base,
            jacobian: Matrix6xX::zeros(n),
        }
    }
}
