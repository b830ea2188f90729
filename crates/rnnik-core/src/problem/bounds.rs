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
    /// The first joint where an interval missed the box since [`Bounds::unbounded`]: its limits
    /// admit no value there, and the joint was pinned at the nearest end.
    pub missed: Option<usize>,
}

impl Bounds {
    /// The joint position limits of `robot`.
    pub fn joint_limits(robot: &Robot) -> Self {
        Self {
            lower: DVector::from_iterator(robot.dof(), robot.lower()),
            upper: DVector::from_iterator(robot.dof(), robot.upper()),
            missed: None,
        }
    }

    /// Makes every interval the whole line, the start of an intersection, without allocating.
    pub fn unbounded(&mut self) {
        self.lower.as_mut_slice().fill(Real::NEG_INFINITY);
        self.upper.as_mut_slice().fill(Real::INFINITY);
        self.missed = None;
    }

    /// Intersects joint `joint`'s interval with `[lower, upper]`. An interval disjoint from the
    /// box pins the joint at the box's end nearest to it, so the box is never empty (the limit
    /// that cannot be met is then broken least) and is recorded in [`Bounds::missed`]; a NaN
    /// end is ignored.
    #[inline]
    pub fn intersect(&mut self, joint: usize, lower: Real, upper: Real) {
        if !meet(&mut self.lower[joint], &mut self.upper[joint], lower, upper) {
            self.missed.get_or_insert(joint);
        }
    }

    /// [`Bounds::intersect`] for every joint in order, with the intervals `[lower, upper]` of
    /// `intervals` (extra intervals are ignored, missing ones leave their joints alone).
    #[inline]
    pub fn intersect_each(&mut self, intervals: impl IntoIterator<Item = (Real, Real)>) {
        let slots = self.lower.as_mut_slice().iter_mut().zip(self.upper.as_mut_slice());
        for (i, ((lo, hi), (lower, upper))) in slots.zip(intervals).enumerate() {
            if !meet(lo, hi, lower, upper) {
                self.missed.get_or_insert(i);
            }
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

/// `[lo, hi] <- [lo, hi] & [lower, upper]`, pinned at the nearest end when they are disjoint;
/// returns whether they met.
#[inline(always)]
pub(super) fn meet(lo: &mut Real, hi: &mut Real, lower: Real, upper: Real) -> bool {
    // Comparisons rather than `max` and `min`: the same values (the box's ends are never NaN)
    // and a NaN end loses both comparisons, so it is ignored.
    let a = if lower > *lo { lower } else { *lo };
    let b = if upper < *hi { upper } else { *hi };
    if a <= b {
        (*lo, *hi) = (a, b);
        return true;
    }
    if upper < *lo {
        *hi = *lo;
    } else {
        *lo = *hi;
    }
    false
}
