//! Closed-form closest point between a link segment (or capsule) and a sphere (DESIGN §2).

use nalgebra::{Point3, Vector3};

use crate::Real;

/// Squared length (m^2) below which a segment counts as a point.
const DEGENERATE_LENGTH_SQUARED: Real = 1e-24;

/// Where a link segment comes closest to an obstacle, and how far it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed clearance (m): distance between the surfaces, negative when they overlap.
    pub clearance: Real,
    /// Parameter of the closest point on the segment, in [0, 1] from start to end.
    pub t: Real,
    /// The closest point on the segment's axis (base frame, m).
    pub point: Point3<Real>,
    /// Unit direction from the obstacle towards the closest point: moving the link point along it
    /// increases the clearance at rate 1.
    pub normal: Vector3<Real>,
}

/// Closest point of segment `a -> b` to `c`: `(t*, m*)` with `t* = clip((c - a)·(b - a) / |b - a|^2, 0, 1)`.
/// A zero-length segment gives `t* = 0`, the point itself.
#[inline]
pub fn closest_point_on_segment(a: &Point3<Real>, b: &Point3<Real>, c: &Point3<Real>) -> (Real, Point3<Real>) {
    let d = b - a;
    let length_squared = d.norm_squared();
    if length_squared <= DEGENERATE_LENGTH_SQUARED {
        return (0.0, *a);
    }
    let t = ((c - a).dot(&d) / length_squared).clamp(0.0, 1.0);
    (t, a + d * t)
}

/// Proximity of the capsule of radius `link_radius` around `a -> b` to the sphere (`center`, `radius`).
///
/// When the centre lies exactly on the segment the direction is undefined; a fixed unit vector
/// perpendicular to the segment is used, so the result stays finite and deterministic.
#[inline]
pub fn segment_sphere(
    a: &Point3<Real>,
    b: &Point3<Real>,
    link_radius: Real,
    center: &Point3<Real>,
    radius: Real,
) -> Proximity {
    let (t, point) = closest_point_on_segment(a, b, center);
    let offset = point - center;
    let distance = offset.norm();
    let normal = if distance > 0.0 { offset / distance } else { perpendicular(&(b - a)) };
    Proximity { clearance: distance - radius - link_radius, t, point, normal }
}

/// A unit vector perpendicular to `d` (any unit vector when `d` is zero).
fn perpendicular(d: &Vector3<Real>) -> Vector3<Real> {
    let helper = if d.x.abs() <= d.y.abs() && d.x.abs() <= d.z.abs() { Vector3::x() } else { Vector3::y() };
    let candidate = d.cross(&helper);
    let norm = candidate.norm();
    if norm > 0.0 { candidate / norm } else { Vector3::z() }
}
