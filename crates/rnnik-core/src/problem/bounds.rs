//! The box Omega: joint position limits, with speed limits folded in when waypoints are dt apart.

use nalgebra::DVector;

use crate::Real;
use crate::model::Robot;

/// Lower and upper bounds on every joint (rad or m).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower bounds, length `dof`.
    pub lower: DVector<Real>,
    /// Upper bounds, length `dof`.
    pub upper: DVector<Real>,
}

impl Bounds {
    /// The joint position limits of `robot`.
    pub fn joint_limits(robot: &Robot) -> Self {
        Self {
            lower: DVector::from_iterator(robot.dof(), robot.lower()),
            upper: DVector::from_iterator(robot.dof(), robot.upper()),
        }
    }

    /// Resets to the joint position limits, without allocating.
    pub fn set_joint_limits(&mut self, robot: &Robot) {
        for (i, joint) in robot.joints().iter().enumerate() {
            self.lower[i] = joint.lower;
            self.upper[i] = joint.upper;
        }
    }

    /// The position limits intersected with what the speed limits allow in `dt` seconds from
    /// `previous`: `l = max(lower, previous - v dt)`, `h = min(upper, previous + v dt)`.
    /// `previous` must lie inside the position limits, so the box is never empty.
    pub fn set_speed_box(&mut self, robot: &Robot, previous: &[Real], dt: Real) {
        for (i, (joint, &p)) in robot.joints().iter().zip(previous).enumerate() {
            let reach = joint.velocity * dt;
            self.lower[i] = joint.lower.max(p - reach);
            self.upper[i] = joint.upper.min(p + reach);
        }
    }

    /// Clips `x` into the box in place; returns whether anything moved.
    #[inline]
    pub fn clip(&self, x: &mut [Real]) -> bool {
        let mut moved = false;
        for ((xi, &lo), &hi) in x.iter_mut().zip(self.lower.as_slice()).zip(self.upper.as_slice()) {
            let clipped = xi.clamp(lo, hi);
            moved |= clipped != *xi;
            *xi = clipped;
        }
        moved
    }

    /// Largest distance of `x` outside the box (0 inside).
    pub fn violation(&self, x: &[Real]) -> Real {
        x.iter().enumerate().map(|(i, &xi)| (self.lower[i] - xi).max(xi - self.upper[i]).max(0.0)).fold(0.0, Real::max)
    }
}
