//! The distance dispatch: a link capsule against any obstacle, by closed form where one is faster
//! (sphere, capsule, half-space) and through parry otherwise; and the cheap bound that culls far
//! pairs.

use nalgebra::{Point3, Vector3};

use super::obstacle::{Obstacle, link_in_scale};
use super::parry::{self, Geometry};
use super::segment::{Proximity, capsule_capsule, closest_point_on_segment, segment_sphere};
use super::shape::{HalfSpace, Shape};
use crate::math::Real;

/// Relative slack added to bounding radii, so rounding never lets a bound exceed the truth.
const BOUND_SLACK: Real = 1e-9;

impl Obstacle {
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
            return Proximity { clearance: Real::NAN, t: 0.0, point: *a, normal: Vector3::z() };
        }
        match (&self.geometry, self.shape()) {
            (Ok(_), Shape::Sphere(s)) => segment_sphere(a, b, link_radius, &s.center, s.radius),
            (Ok(_), Shape::Capsule(c)) => {
                let pair = capsule_capsule(a, b, link_radius, &c.a, &c.b, c.radius);
                Proximity { clearance: pair.clearance, t: pair.t_a, point: pair.point_a, normal: pair.normal }
            }
            (Ok(_), Shape::HalfSpace(h)) => half_space(a, b, link_radius, h),
            (Ok(Geometry::Cuboid(shape, pose)), _) => parry::convex_proximity(a, b, link_radius, shape, pose),
            (Ok(Geometry::Cylinder(shape, pose)), _) => parry::curved_proximity(a, b, link_radius, shape, pose),
            (Ok(Geometry::Hull(shape, pose)), _) => parry::convex_proximity(a, b, link_radius, shape.as_ref(), pose),
            (Ok(Geometry::Mesh(mesh, pose, solid)), _) => parry::mesh_proximity(a, b, link_radius, mesh, pose, *solid),
            _ => Proximity { clearance: Real::NAN, t: 0.0, point: *a, normal: Vector3::z() },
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
        if self.geometry.is_err() {
            return Real::NAN;
        }
        match self.shape() {
            Shape::Sphere(s) => segment_sphere(a, b, link_radius, &s.center, s.radius).clearance,
            Shape::HalfSpace(h) => half_space(a, b, link_radius, h).clearance,
            Shape::Box(cuboid) => {
                // The better of the bounding sphere and the box's own axes: along each of them
                // the link's projection is an interval, and its gap to [-h, h] is a separation
                // no point of the link can beat (a thin table under a link, say).
                let (center, radius) = self.bound;
                let (_, nearest) = closest_point_on_segment(a, b, &center);
                let sphere = (nearest - center).norm() - radius * (1.0 + BOUND_SLACK) - BOUND_SLACK;
                let (pa, pb) = (cuboid.pose.inverse_transform_point(a), cuboid.pose.inverse_transform_point(b));
                let mut slab: Real = Real::NEG_INFINITY;
                for k in 0..3 {
                    let (lo, hi) = (pa[k].min(pb[k]), pa[k].max(pb[k]));
                    let h = cuboid.half_extents[k];
                    slab = slab.max(lo - h).max(-h - hi);
                }
                let slab = slab - BOUND_SLACK * slab.abs() - BOUND_SLACK;
                sphere.max(slab) - link_radius
            }
            _ => {
                let (center, radius) = self.bound;
                let (_, nearest) = closest_point_on_segment(a, b, &center);
                (nearest - center).norm() - radius * (1.0 + BOUND_SLACK) - BOUND_SLACK - link_radius
            }
        }
    }
}

/// A capsule against a half-space: the lower end point decides (exact, closed form).
fn half_space(a: &Point3<Real>, b: &Point3<Real>, link_radius: Real, h: &HalfSpace) -> Proximity {
    let height_a = (a - h.point).dot(&h.normal);
    let height_b = (b - h.point).dot(&h.normal);
    let (t, point, height) = if height_b < height_a { (1.0, *b, height_b) } else { (0.0, *a, height_a) };
    Proximity { clearance: height - link_radius, t, point, normal: h.normal }
}
