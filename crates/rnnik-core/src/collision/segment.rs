//! Closed forms between segments: closest point to a point (a link and a sphere), closest points
//! of two segments (a link and a capsule, two links).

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

/// Where two capsules come closest, and how far apart they are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairProximity {
    /// Signed clearance (m): distance between the capsule surfaces, negative when they overlap.
    pub clearance: Real,
    /// Parameter of the witness point on the first segment, in [0, 1].
    pub t_a: Real,
    /// Parameter of the witness point on the second segment, in [0, 1].
    pub t_b: Real,
    /// The witness point on the first segment's axis (m).
    pub point_a: Point3<Real>,
    /// The witness point on the second segment's axis (m).
    pub point_b: Point3<Real>,
    /// Unit direction from the second capsule towards the first: moving `point_a` along it (or
    /// `point_b` against it) increases the clearance at rate 1.
    pub normal: Vector3<Real>,
}

/// Closest points of segments `a0 -> a1` and `b0 -> b1`: `(s, t)` with the points
/// `a0 + s (a1 - a0)` and `b0 + t (b1 - b0)`, both parameters in [0, 1].
///
/// The clamped closed form of Ericson (Real-Time Collision Detection, 5.1.9). Zero-length
/// segments are points; (nearly) parallel segments, whose closest points are not unique, take
/// the middle of the overlap of their projections, so the witness moves continuously.
pub fn closest_points_segment_segment(
    a0: &Point3<Real>,
    a1: &Point3<Real>,
    b0: &Point3<Real>,
    b1: &Point3<Real>,
) -> (Real, Real) {
    let d1 = a1 - a0;
    let d2 = b1 - b0;
    let r = a0 - b0;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    if a <= DEGENERATE_LENGTH_SQUARED && e <= DEGENERATE_LENGTH_SQUARED {
        return (0.0, 0.0);
    }
    if a <= DEGENERATE_LENGTH_SQUARED {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= DEGENERATE_LENGTH_SQUARED {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    // sin^2 of the angle between the segments below 1e-12: parallel for this purpose.
    if denom <= 1e-12 * a * e {
        // Project b's end points on a's line and take the middle of the overlap with [0, 1].
        let s0 = (-c / a).clamp(0.0, 1.0);
        let s1 = ((b - c) / a).clamp(0.0, 1.0);
        let s = 0.5 * (s0 + s1);
        let t = ((b * s + f) / e).clamp(0.0, 1.0);
        // Re-project from the clamped t so the pair is mutually closest.
        return (((t * b - c) / a).clamp(0.0, 1.0), t);
    }
    let mut s = ((b * f - c * e) / denom).clamp(0.0, 1.0);
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// Proximity of the capsule of radius `ra` around `a0 -> a1` to the capsule of radius `rb`
/// around `b0 -> b1` (m). The normal points from the second towards the first; when the axes
/// touch it is the common perpendicular of the segments (or any perpendicular of parallel ones).
pub fn capsule_capsule(
    a0: &Point3<Real>,
    a1: &Point3<Real>,
    ra: Real,
    b0: &Point3<Real>,
    b1: &Point3<Real>,
    rb: Real,
) -> PairProximity {
    let (t_a, t_b) = closest_points_segment_segment(a0, a1, b0, b1);
    let point_a = a0 + (a1 - a0) * t_a;
    let point_b = b0 + (b1 - b0) * t_b;
    let offset = point_a - point_b;
    let distance = offset.norm();
    let normal = if distance > 0.0 {
        offset / distance
    } else {
        let cross = (a1 - a0).cross(&(b1 - b0));
        let norm = cross.norm();
        if norm > 0.0 { cross / norm } else { perpendicular(&(a1 - a0)) }
    };
    PairProximity { clearance: distance - ra - rb, t_a, t_b, point_a, point_b, normal }
}

/// A unit vector perpendicular to `d` (any unit vector when `d` is zero).
pub(crate) fn perpendicular(d: &Vector3<Real>) -> Vector3<Real> {
    let helper = if d.x.abs() <= d.y.abs() && d.x.abs() <= d.z.abs() { Vector3::x() } else { Vector3::y() };
    let candidate = d.cross(&helper);
    let norm = candidate.norm();
    if norm > 0.0 { candidate / norm } else { Vector3::z() }
}
