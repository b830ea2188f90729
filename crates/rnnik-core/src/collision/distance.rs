//! The distance dispatch: a link capsule against any obstacle, each shape by its own query (a
//! closed form for spheres, capsules and half-spaces, parry otherwise); and the cheap bound that
//! culls far pairs.

use nalgebra::Point3;

use super::obstacle::{Obstacle, link_in_scale};
use super::segment::Proximity;
use super::shapes::nan_proximity;
use crate::math::Real;

impl Obstacle {
    /// Whether the obstacle's proximity is a cheap exact closed form (a sphere, a capsule, a
    /// half-space), costing what [`Obstacle::clearance_lower_bound`] does: culling gains nothing.
    #[inline]
    pub fn has_closed_form(&self) -> bool {
        self.shape().has_closed_form()
    }

    /// Proximity of the capsule of radius `link_radius` (m) around segment `a -> b` (world frame)
    /// to this obstacle.
    ///
    /// The clearance is signed where the shape has an inside (negative when the capsule
    /// overlaps it): for spheres, capsules, half-spaces, boxes and hulls it is minus the
    /// penetration depth (the shortest translation of the link that separates them, parry's
    /// EPA); for a cylinder and a solid mesh it is the signed distance of the link's deepest axis
    /// point to the surface (for a point-like link the two agree); for
    /// an open mesh (`solid = false`) it is the distance to the surface (>= `-link_radius`).
    /// `t` and `point` give the witness on the link's axis and `normal` the direction in which
    /// moving that point increases the clearance at rate 1, so that
    /// `d clearance / d a = (1 - t) normal` and `d clearance / d b = t normal` wherever the
    /// clearance is differentiable. An obstacle that fails [`Obstacle::validate`], or a link
    /// beyond the scale of shapes (a coordinate beyond [`super::MAX_COORDINATE`], a radius beyond
    /// [`super::MAX_SIZE`]; see [`Obstacle::checked_proximity`]), gives NaN.
    #[inline]
    pub fn proximity(&self, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        // Beyond the scale parry's queries overflow, and its EPA then indexes out of bounds.
        if !link_in_scale(a, b, link_radius) {
            return nan_proximity(a);
        }
        match &self.geometry {
            Ok(built) => self.shape().proximity(built, a, b, link_radius),
            Err(_) => nan_proximity(a),
        }
    }

    /// The proximity when the obstacle's is a cheap exact closed form (a sphere, a capsule, a
    /// half-space: [`Obstacle::has_closed_form`]), inlined at the caller and without
    /// [`Obstacle::proximity`]'s scale check, which guards parry's queries only; `None` for
    /// every other shape. The same numbers as [`Obstacle::proximity`] for every link within the
    /// scale of shapes (beyond it a closed form gives its finite value rather than NaN).
    #[inline(always)]
    pub fn closed_form_proximity(&self, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Option<Proximity> {
        match &self.geometry {
            Ok(built) => self.shape().closed_form_proximity(built, a, b, link_radius),
            Err(_) => None,
        }
    }

    /// A lower bound (m) of the clearance [`Obstacle::proximity`] gives for the same capsule,
    /// costing one point-segment distance: the signed clearance to the obstacle's bounding
    /// sphere (computed once at construction), for a box the better of that and its separation
    /// along the box's own axes, exact for spheres and half-spaces. Never larger
    /// than the true clearance, so a pair whose bound exceeds a culling distance is at least that
    /// far apart. NaN for an invalid obstacle.
    #[inline]
    pub fn clearance_lower_bound(&self, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Real {
        match &self.geometry {
            Ok(built) => self.shape().clearance_lower_bound(built, &self.bound, a, b, link_radius),
            Err(_) => Real::NAN,
        }
    }
}
