//! Convex hulls of mesh vertices and the capsules fitted around them.
//!
//! The capsule fit searches axis directions: the principal axes of the points and a fixed
//! Fibonacci spiral over the half sphere (a direction and its opposite give the same capsule),
//! then refines around the best one. For each direction the axis line goes through the centre of
//! the smallest circle holding the points projected across it (Welzl's algorithm), and the ends
//! are placed so the hemispherical caps hold the points beyond them. The capsule of least volume
//! wins; its radius is finally raised to the largest distance of any point from its axis segment,
//! so it contains every point whatever rounding did.

use nalgebra::{Matrix3, Point2, Point3, SymmetricEigen, Vector2, Vector3};

use crate::Real;
use crate::collision::Capsule;

/// Directions of the Fibonacci spiral over the half sphere.
const SPIRAL_DIRECTIONS: usize = 240;
/// Rounds of the local refinement around the best direction (each halves the step).
const REFINE_ROUNDS: usize = 24;

/// A convex hull's vertices and outward triangles.
pub(crate) type Hull = (Vec<Point3<Real>>, Vec<[u32; 3]>);

/// The convex hull of `points`: its vertices and its triangles (outward, counter-clockwise).
///
/// # Errors
/// Why no hull exists (fewer than 4 points, all on a plane), as a sentence fragment.
pub(crate) fn convex_hull(points: &[Point3<Real>]) -> Result<Hull, String> {
    use parry3d_f64::math::Vector;
    let input: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let (vertices, faces) = parry3d_f64::transformation::try_convex_hull(&input)
        .map_err(|e| format!("its {} vertices have no convex hull ({e:?})", points.len()))?;
    let vertices: Vec<Point3<Real>> = vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect();
    if vertices.len() < 4 || hull_volume(&vertices, &faces) <= 0.0 {
        return Err(format!("its {} vertices lie on a plane: they bound no volume", points.len()));
    }
    Ok((vertices, faces))
}

/// The volume (m^3) enclosed by outward triangles (divergence theorem).
pub(crate) fn hull_volume(vertices: &[Point3<Real>], faces: &[[u32; 3]]) -> Real {
    let six_volume: Real = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| vertices[i as usize].coords);
            a.dot(&b.cross(&c))
        })
        .sum();
    six_volume / 6.0
}

/// The volume of a capsule (m^3).
pub(crate) fn capsule_volume(c: &Capsule) -> Real {
    let pi = std::f64::consts::PI;
    let r = c.radius;
    pi * r * r * (c.b - c.a).norm() + 4.0 / 3.0 * pi * r * r * r
}

/// The capsule of (nearly) least volume that contains every point of `points` (at least one).
pub(crate) fn fit_capsule(points: &[Point3<Real>]) -> Capsule {
    let Some(first) = points.first() else {
        return Capsule { a: Point3::origin(), b: Point3::origin(), radius: 0.0 };
    };
    // Points shuffled once, deterministically, keep Welzl's expected linear time.
    let mut order: Vec<Point3<Real>> = points.to_vec();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    for i in (1..order.len()).rev() {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        order.swap(i, (state >> 33) as usize % (i + 1));
    }

    let mut best = (Real::INFINITY, Capsule { a: *first, b: *first, radius: 0.0 }, Vector3::z());
    let consider = |d: Vector3<Real>, best: &mut (Real, Capsule, Vector3<Real>)| {
        let capsule = capsule_along(&order, &d);
        let volume = capsule_volume(&capsule);
        if volume < best.0 {
            *best = (volume, capsule, d);
        }
    };
    for d in principal_axes(&order).into_iter().chain(spiral()) {
        consider(d, &mut best);
    }
    // Refinement: try tilting the best axis both ways about two perpendicular directions.
    let mut step: Real = 0.05;
    for _ in 0..REFINE_ROUNDS {
        let d = best.2;
        let u = perpendicular(&d);
        let v = d.cross(&u);
        let before = best.0;
        for tilt in [u, -u, v, -v] {
            consider((d + tilt * step).normalize(), &mut best);
        }
        if best.0 >= before {
            step *= 0.5;
        }
    }
    contain(best.1, points)
}

/// The capsule with axis direction `d` (unit) around `points`: the smallest circle of the
/// projections across `d`, then the shortest axis whose caps hold every point.
fn capsule_along(points: &[Point3<Real>], d: &Vector3<Real>) -> Capsule {
    let u = perpendicular(d);
    let v = d.cross(&u);
    let (centre, r) = enclosing_circle(points.iter().map(|p| Point2::new(p.coords.dot(&u), p.coords.dot(&v))));
    let (mut low, mut high) = (Real::INFINITY, Real::NEG_INFINITY);
    for p in points {
        let t = p.coords.dot(d);
        let across = Vector2::new(p.coords.dot(&u), p.coords.dot(&v)) - centre.coords;
        let reach = (r * r - across.norm_squared()).max(0.0).sqrt();
        // The axis must reach within `reach` of `t` along d: it starts by t + reach at the
        // latest and ends at t - reach at the earliest.
        low = low.min(t + reach);
        high = high.max(t - reach);
    }
    if low > high {
        // Every point fits in one sphere on the axis: the capsule is that sphere.
        let mid = 0.5 * (low + high);
        (low, high) = (mid, mid);
    }
    let on_axis = u * centre.x + v * centre.y;
    Capsule { a: Point3::from(on_axis + d * low), b: Point3::from(on_axis + d * high), radius: r }
}

/// The capsule's radius raised to the largest distance of a point from its axis segment.
fn contain(capsule: Capsule, points: &[Point3<Real>]) -> Capsule {
    let radius = points
        .iter()
        .map(|p| (p - closest_on_segment(&capsule.a, &capsule.b, p)).norm())
        .fold(capsule.radius, Real::max);
    Capsule { radius, ..capsule }
}

/// The point of the segment `a -> b` closest to `p`.
pub(crate) fn closest_on_segment(a: &Point3<Real>, b: &Point3<Real>, p: &Point3<Real>) -> Point3<Real> {
    let ab = b - a;
    let length2 = ab.norm_squared();
    let t = if length2 > 0.0 { ((p - a).dot(&ab) / length2).clamp(0.0, 1.0) } else { 0.0 };
    a + ab * t
}

/// A unit vector perpendicular to the unit vector `d`.
fn perpendicular(d: &Vector3<Real>) -> Vector3<Real> {
    let helper = if d.x.abs() < 0.6 { Vector3::x() } else { Vector3::y() };
    d.cross(&helper).normalize()
}

/// The eigenvectors of the points' covariance.
fn principal_axes(points: &[Point3<Real>]) -> Vec<Vector3<Real>> {
    let n = points.len() as Real;
    let mean = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
    let covariance = points.iter().fold(Matrix3::zeros(), |s, p| {
        let e = p.coords - mean;
        s + e * e.transpose()
    }) / n;
    let eigen = SymmetricEigen::new(covariance);
    (0..3)
        .map(|k| eigen.eigenvectors.column(k).into_owned())
        .filter(|v| v.norm() > 0.5 && v.iter().all(|c| c.is_finite()))
        .map(|v| v.normalize())
        .collect()
}

/// [`SPIRAL_DIRECTIONS`] unit vectors spread evenly over the half sphere z >= 0.
fn spiral() -> impl Iterator<Item = Vector3<Real>> {
    let golden = std::f64::consts::PI * (3.0 - (5.0 as Real).sqrt());
    (0..SPIRAL_DIRECTIONS).map(move |i| {
        let z = 1.0 - (i as Real + 0.5) / SPIRAL_DIRECTIONS as Real;
        let ring = (1.0 - z * z).max(0.0).sqrt();
        let angle = golden * i as Real;
        Vector3::new(ring * angle.cos(), ring * angle.sin(), z)
    })
}

/// The smallest circle holding `points` (Welzl's algorithm, iterative; the points should come in
/// random order for its expected linear time): centre and radius.
fn enclosing_circle(points: impl Iterator<Item = Point2<Real>>) -> (Point2<Real>, Real) {
    let points: Vec<Point2<Real>> = points.collect();
    let Some(&first) = points.first() else { return (Point2::origin(), 0.0) };
    let outside = |c: &Point2<Real>, r: Real, p: &Point2<Real>| (p - c).norm() > r * (1.0 + 1e-12) + 1e-15;
    let (mut c, mut r) = (first, 0.0);
    for i in 1..points.len() {
        if !outside(&c, r, &points[i]) {
            continue;
        }
        (c, r) = (points[i], 0.0);
        for j in 0..i {
            if !outside(&c, r, &points[j]) {
                continue;
            }
            c = nalgebra::center(&points[i], &points[j]);
            r = (points[i] - c).norm();
            for k in 0..j {
                if outside(&c, r, &points[k]) {
                    (c, r) = circumcircle(&points[i], &points[j], &points[k]);
                }
            }
        }
    }
    let r = points.iter().map(|p| (p - c).norm()).fold(r, Real::max);
    (c, r)
}

/// The circle through three points; for (nearly) collinear ones, the circle on the farthest pair.
fn circumcircle(a: &Point2<Real>, b: &Point2<Real>, c: &Point2<Real>) -> (Point2<Real>, Real) {
    let (ab, ac) = (b - a, c - a);
    let det = 2.0 * (ab.x * ac.y - ab.y * ac.x);
    let scale = ab.norm_squared().max(ac.norm_squared());
    if det.abs() <= 1e-14 * scale {
        let pairs = [(a, b), (a, c), (b, c)];
        let (p, q) =
            pairs.iter().fold(pairs[0], |m, &(p, q)| if (p - q).norm() > (m.0 - m.1).norm() { (p, q) } else { m });
        let centre = nalgebra::center(p, q);
        return (centre, (p - centre).norm());
    }
    let (ab2, ac2) = (ab.norm_squared(), ac.norm_squared());
    let offset = Vector2::new(ac.y * ab2 - ab.y * ac2, ab.x * ac2 - ac.x * ab2) / det;
    let centre = a + offset;
    (centre, offset.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance_to_axis(c: &Capsule, p: &Point3<Real>) -> Real {
        (p - closest_on_segment(&c.a, &c.b, p)).norm()
    }

    #[test]
    fn a_long_box_gets_a_capsule_along_its_length_holding_every_corner() {
        let corners: Vec<Point3<Real>> = (0..8)
            .map(|k| {
                let s = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
                Point3::new(0.5 * s(1), 0.05 * s(2), 0.05 * s(4))
            })
            .collect();
        let c = fit_capsule(&corners);
        assert!(corners.iter().all(|p| distance_to_axis(&c, p) <= c.radius + 1e-12));
        // The tightest capsule around the box: radius = the corner circle of the 0.1 x 0.1
        // section, axis along x.
        assert!((c.radius - 0.05 * 2.0_f64.sqrt()).abs() < 1e-6, "{c:?}");
        assert!((c.b - c.a).normalize().x.abs() > 1.0 - 1e-6, "{c:?}");
    }

    #[test]
    fn points_in_a_ball_give_a_sphere() {
        let points: Vec<Point3<Real>> =
            spiral().map(|d| Point3::from(d * 0.3)).chain(spiral().map(|d| Point3::from(-d * 0.3))).collect();
        let c = fit_capsule(&points);
        assert!((c.b - c.a).norm() < 0.02 && (c.radius - 0.3).abs() < 0.01, "{c:?}");
        assert!(points.iter().all(|p| distance_to_axis(&c, p) <= c.radius + 1e-12));
    }

    #[test]
    fn the_enclosing_circle_of_a_triangle_is_its_circumcircle_when_acute() {
        let pts = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(1.0, 1.5)];
        let (c, r) = enclosing_circle(pts.into_iter());
        for p in pts {
            assert!(((p - c).norm() - r).abs() < 1e-12);
        }
    }
}
