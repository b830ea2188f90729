//! The box Omega: an interval per joint, the intersection of the problem's limits.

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

    /// Makes every interval the whole line, the start of an intersection, without allocating.
    pub fn unbounded(&mut self) {
        self.lower.fill(Real::NEG_INFINITY);
        self.upper.fill(Real::INFINITY);
    }

    /// Intersects joint `joint`'s interval with `[lower, upper]`. An interval disjoint from the
    /// box pins the joint at the box's end nearest to it, so the box is never empty (the limit
    /// that cannot be met is then broken least); a NaN end is ignored.
    #[inline]
    pub fn intersect(&mut self, joint: usize, lower: Real, upper: Real) {
        let (lo, hi) = (self.lower[joint].max(lower), self.upper[joint].min(upper));
        if lo <= hi {
            (self.lower[joint], self.upper[joint]) = (lo, hi);
        } else {
            let pin = if upper < self.lower[joint] { self.lower[joint] } else { self.upper[joint] };
            (self.lower[joint], self.upper[joint]) = (pin, pin);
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
