//! The joint box: every joint within its position limits.

use super::limit::{Limit, PathSoFar};
use crate::problem::Bounds;

/// `lower_i <= q_i <= upper_i`, the robot's joint position limits (rad or m).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointBox;

impl Limit for JointBox {
    fn name(&self) -> &'static str {
        "joint_box"
    }

    fn intersect(&self, path: &PathSoFar<'_>, bounds: &mut Bounds) {
        bounds.intersect_each(path.robot.joints().iter().map(|joint| (joint.lower, joint.upper)));
    }
}
