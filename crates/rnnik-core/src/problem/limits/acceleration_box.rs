//! The acceleration box: no joint's second difference beyond its acceleration limit.

use super::limit::{Limit, PathSoFar};
use crate::problem::Bounds;

/// `|q_i - 2 previous_i + before_previous_i| <= a_i dt^2`, `a_i` the joint's acceleration limit
/// (rad/s^2 or m/s^2, from [`PathSoFar::acceleration`]): active when the path has both previous
/// configurations, a time step and acceleration limits; a joint whose limit is `inf` is free.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AccelerationBox;

impl Limit for AccelerationBox {
    fn name(&self) -> &'static str {
        "acceleration_box"
    }

    fn intersect(&self, path: &PathSoFar<'_>, bounds: &mut Bounds) {
        let (Some(p), Some(pp), Some(dt), Some(a)) = (path.previous, path.before_previous, path.dt, path.acceleration)
        else {
            return;
        };
        let dt2 = dt * dt;
        bounds.intersect_each(p.iter().zip(pp).zip(a).map(|((&p, &pp), &a)| {
            let (coast, reach) = (2.0 * p - pp, a * dt2);
            (coast - reach, coast + reach)
        }));
    }
}
