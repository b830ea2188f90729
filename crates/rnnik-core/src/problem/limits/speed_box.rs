//! The speed box: no joint faster than its velocity limit between waypoints `dt` apart.

use super::limit::{Limit, PathSoFar};
use crate::problem::Bounds;

/// `|q_i - previous_i| <= v_i dt`, `v_i` the joint's velocity limit (rad/s or m/s): active when
/// the path has a previous configuration and a time step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpeedBox;

impl Limit for SpeedBox {
    fn name(&self) -> &'static str {
        "speed_box"
    }

    fn intersect(&self, path: &PathSoFar<'_>, bounds: &mut Bounds) {
        let (Some(previous), Some(dt)) = (path.previous, path.dt) else { return };
        bounds.intersect_each(path.robot.joints().iter().zip(previous).map(|(joint, &p)| {
            let reach = joint.velocity * dt;
            (p - reach, p + reach)
        }));
    }
}
