//! Obstacle shapes as plain data: what each shape is, where it sits, and the checks of its numbers.
//!
//! Every position is in the world (base) frame in metres. A shape with a `pose` is defined in its
//! own frame and placed by that rigid transform (`world_from_shape`). Queries live elsewhere
//! (`distance`, `parry`); nothing here measures a distance.
//!
//! Scale: every coordinate and translation must satisfy `|x| <= MAX_COORDINATE` and every size
//! `<= MAX_SIZE` (both 1e6 m), so no distance computed from them can overflow to infinity.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::math::{QUATERNION_NORM_TOL, Real};

/// Largest absolute coordinate accepted anywhere in a shape (m).
pub const MAX_COORDINATE: Real = 1e6;
/// Largest size (radius, half extent, half height) accepted (m).
pub const MAX_SIZE: Real = 1e6;

/// A sphere: centre (m, world frame) and radius (m, >= 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Centre (m, world frame).
    pub center: Point3<Real>,
    /// Radius (m), >= 0.
    pub radius: Real,
}

impl Sphere {
    /// A sphere at `center` (m) with `radius` (m).
    pub fn new(center: [Real; 3], radius: Real) -> Self {
        Self { center: Point3::from(center), radius }
    }
}

/// A capsule: the points within `radius` of the segment `a -> b` (m, world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Capsule {
    /// First end of the axis (m).
    pub a: Point3<Real>,
    /// Second end of the axis (m).
    pub b: Point3<Real>,
    /// Radius (m), >= 0.
    pub radius: Real,
}

impl Capsule {
    /// A capsule around `a -> b` (m) of `radius` (m).
    pub fn new(a: [Real; 3], b: [Real; 3], radius: Real) -> Self {
        Self { a: Point3::from(a), b: Point3::from(b), radius }
    }
}

/// A half-space: the solid lies on the side of the plane through `point` opposite `normal`.
///
/// [`HalfSpace::new`] normalises the normal; a normal built by hand is normalised by
/// [`crate::Obstacle::new`] as well, so queries always see a unit normal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HalfSpace {
    /// A point on the boundary plane (m).
    pub point: Point3<Real>,
    /// Outward normal (pointing away from the solid), unit length once normalised.
    pub normal: Vector3<Real>,
}

impl HalfSpace {
    /// The half-space below the plane through `point` with outward `normal` (normalised when it
    /// is non-zero; a zero normal is kept and refused by validation).
    pub fn new(point: [Real; 3], normal: [Real; 3]) -> Self {
        Self { point: Point3::from(point), normal: normalised(Vector3::from(normal)) }
    }
}

/// A box (the Rust name avoids `std`'s `Box`; it is `Box` in Python and `"box"` in scenes):
/// `|x_i| <= half_extents_i` in its own frame, placed by `pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cuboid {
    /// Half the side lengths along the shape frame's x, y, z (m), each > 0.
    pub half_extents: Vector3<Real>,
    /// World from shape frame.
    pub pose: Isometry3<Real>,
}

impl Cuboid {
    /// A box of `half_extents` (m) placed by `pose`.
    pub fn new(half_extents: [Real; 3], pose: Isometry3<Real>) -> Self {
        Self { half_extents: Vector3::from(half_extents), pose }
    }
}

/// A solid cylinder whose axis is the z axis of its pose: `x^2 + y^2 <= radius^2`,
/// `|z| <= half_height` in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cylinder {
    /// Radius (m), > 0.
    pub radius: Real,
    /// Half the length along the axis (m), > 0.
    pub half_height: Real,
    /// World from shape frame (axis = the frame's z).
    pub pose: Isometry3<Real>,
}

impl Cylinder {
    /// A cylinder of `radius` and `half_height` (m) along the z axis of `pose`.
    pub fn new(radius: Real, half_height: Real, pose: Isometry3<Real>) -> Self {
        Self { radius, half_height, pose }
    }
}

/// The convex hull of at least four non-coplanar points (m, shape frame), placed by `pose`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvexHull {
    /// The points whose hull is the solid (m, shape frame); interior points are allowed.
    pub points: Arc<[Point3<Real>]>,
    /// World from shape frame.
    pub pose: Isometry3<Real>,
}

impl ConvexHull {
    /// The hull of `points` (m) placed by `pose`.
    pub fn new(points: Vec<Point3<Real>>, pose: Isometry3<Real>) -> Self {
        Self { points: points.into(), pose }
    }
}

/// A triangle mesh (m, shape frame), placed by `pose`.
///
/// With `solid = true` the mesh must be closed and consistently oriented with outward normals
/// (every edge shared by exactly two faces that run it in opposite directions, positive enclosed
/// volume): it is then a solid and clearances are signed (negative inside). With `solid = false`
/// any mesh is accepted and the clearance is to its surface only, so a link wholly inside an open
/// mesh is not detected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Vertex positions (m, shape frame).
    pub vertices: Arc<[Point3<Real>]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub faces: Arc<[[u32; 3]]>,
    /// World from shape frame.
    pub pose: Isometry3<Real>,
    /// Whether the mesh bounds a solid (see the type's documentation).
    pub solid: bool,
}

impl TriMesh {
    /// A mesh of `vertices` (m) and `faces`, placed by `pose`, solid or surface only.
    pub fn new(vertices: Vec<Point3<Real>>, faces: Vec<[u32; 3]>, pose: Isometry3<Real>, solid: bool) -> Self {
        Self { vertices: vertices.into(), faces: faces.into(), pose, solid }
    }
}

/// Every obstacle shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Shape {
    /// A sphere.
    Sphere(Sphere),
    /// A capsule.
    Capsule(Capsule),
    /// A half-space (a floor, a wall).
    HalfSpace(HalfSpace),
    /// A box.
    Box(Cuboid),
    /// A cylinder.
    Cylinder(Cylinder),
    /// A convex hull of points.
    ConvexHull(ConvexHull),
    /// A triangle mesh.
    TriMesh(TriMesh),
}

impl Shape {
    /// The shape's kind as scenes and messages spell it (`"sphere"`, `"box"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere(_) => "sphere",
            Shape::Capsule(_) => "capsule",
            Shape::HalfSpace(_) => "half_space",
            Shape::Box(_) => "box",
            Shape::Cylinder(_) => "cylinder",
            Shape::ConvexHull(_) => "convex_hull",
            Shape::TriMesh(_) => "trimesh",
        }
    }

    /// The shape with a half-space normal made unit length and a zero sphere or capsule radius
    /// made +0 (a radius of -0.0 is a point, not a negative size; other shapes unchanged).
    pub(crate) fn normalised(self) -> Self {
        match self {
            Shape::HalfSpace(h) => Shape::HalfSpace(HalfSpace { normal: normalised(h.normal), ..h }),
            Shape::Sphere(s) => Shape::Sphere(Sphere { radius: positive_zero(s.radius), ..s }),
            Shape::Capsule(c) => Shape::Capsule(Capsule { radius: positive_zero(c.radius), ..c }),
            other => other,
        }
    }

    /// Checks every number of the shape.
    ///
    /// # Errors
    /// The first field found invalid and why.
    pub fn check(&self) -> Result<(), ShapeProblem> {
        match self {
            Shape::Sphere(s) => {
                check_point("center", &s.center)?;
                check_size("radius", s.radius, false)
            }
            Shape::Capsule(c) => {
                check_point("a", &c.a)?;
                check_point("b", &c.b)?;
                check_size("radius", c.radius, false)
            }
            Shape::HalfSpace(h) => {
                check_point("point", &h.point)?;
                check_normal(&h.normal)
            }
            Shape::Box(b) => {
                for v in b.half_extents.iter() {
                    check_size("half_extents", *v, true)?;
                }
                check_pose(&b.pose)
            }
            Shape::Cylinder(c) => {
                check_size("radius", c.radius, true)?;
                check_size("half_height", c.half_height, true)?;
                check_pose(&c.pose)
            }
            Shape::ConvexHull(h) => {
                check_points("points", &h.points)?;
                check_pose(&h.pose)?;
                check_not_coplanar(&h.points)
            }
            Shape::TriMesh(m) => {
                check_points("vertices", &m.vertices)?;
                check_pose(&m.pose)?;
                check_faces(m)?;
                if m.solid { check_closed(m) } else { Ok(()) }
            }
        }
    }
}

/// What is wrong with a shape: the field and the reason (turned into an
/// [`crate::InputError::InvalidShape`] naming the obstacle).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShapeProblem {
    /// The field (`radius`, `pose`, `faces`, ...).
    pub field: String,
    /// Why it is invalid.
    pub reason: String,
}

impl ShapeProblem {
    pub(crate) fn new(field: &str, reason: impl Into<String>) -> Self {
        Self { field: field.to_string(), reason: reason.into() }
    }
}

/// `-0.0` as `+0.0`, every other value unchanged.
fn positive_zero(value: Real) -> Real {
    if value == 0.0 { 0.0 } else { value }
}

/// `v / |v|` for any finite non-zero `v`, however large or small (a zero or non-finite `v` is
/// kept, for validation to refuse).
fn normalised(v: Vector3<Real>) -> Vector3<Real> {
    // Already unit (to rounding): left alone, so normalising is idempotent bit for bit.
    if (v.norm() - 1.0).abs() <= 4.0 * Real::EPSILON {
        return v;
    }
    // Divided by its largest component first, the vector's norm lies in [1, sqrt 3]: |v|^2
    // neither overflows (1e300) nor underflows to zero (1e-200, subnormals).
    let largest = v.amax();
    if !(largest > 0.0 && largest.is_finite()) {
        return v;
    }
    let scaled = v / largest;
    scaled / scaled.norm()
}

fn check_coordinate(field: &str, value: Real) -> Result<(), ShapeProblem> {
    if !value.is_finite() {
        return Err(ShapeProblem::new(field, format!("has a non-finite value {value}")));
    }
    if value.abs() > MAX_COORDINATE {
        return Err(ShapeProblem::new(field, format!("has the coordinate {value:e}, beyond +-{MAX_COORDINATE:e} m")));
    }
    Ok(())
}

fn check_point(field: &str, p: &Point3<Real>) -> Result<(), ShapeProblem> {
    p.iter().try_for_each(|v| check_coordinate(field, *v))
}

fn check_points(field: &str, points: &[Point3<Real>]) -> Result<(), ShapeProblem> {
    for (i, p) in points.iter().enumerate() {
        check_point(field, p).map_err(|e| ShapeProblem::new(field, format!("point {i} {}", e.reason)))?;
    }
    Ok(())
}

fn check_size(field: &str, value: Real, positive: bool) -> Result<(), ShapeProblem> {
    let ok = value.is_finite() && value <= MAX_SIZE && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        return Ok(());
    }
    let bound = if positive { "> 0" } else { ">= 0" };
    Err(ShapeProblem::new(field, format!("must be finite, {bound} and <= {MAX_SIZE:e} m, got {value}")))
}

fn check_normal(n: &Vector3<Real>) -> Result<(), ShapeProblem> {
    if !n.iter().all(|v| v.is_finite()) {
        return Err(ShapeProblem::new("normal", format!("has a non-finite value {:?}", n.as_slice())));
    }
    if (n.norm() - 1.0).abs() > 1e-9 {
        return Err(ShapeProblem::new("normal", "must be non-zero"));
    }
    Ok(())
}

fn check_pose(pose: &Isometry3<Real>) -> Result<(), ShapeProblem> {
    pose.translation.vector.iter().try_for_each(|v| check_coordinate("pose", *v))?;
    let q = pose.rotation.quaternion();
    if !q.coords.iter().all(|v| v.is_finite()) {
        return Err(ShapeProblem::new("pose", "has a non-finite rotation"));
    }
    let norm = q.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOL {
        return Err(ShapeProblem::new("pose", format!("has a rotation quaternion of norm {norm}, not 1")));
    }
    Ok(())
}

/// At least four points, not all on one plane (relative to the points' spread).
fn check_not_coplanar(points: &[Point3<Real>]) -> Result<(), ShapeProblem> {
    let problem = || {
        ShapeProblem::new(
            "points",
            format!("{} points do not span a volume: a convex hull needs at least 4 non-coplanar points", points.len()),
        )
    };
    let (Some(p0), true) = (points.first(), points.len() >= 4) else {
        return Err(problem());
    };
    let farthest = |score: &dyn Fn(&Point3<Real>) -> Real| -> (Real, Point3<Real>) {
        points
            .iter()
            .map(|p| (score(p), *p))
            .fold((Real::NEG_INFINITY, *p0), |best, c| if c.0 > best.0 { c } else { best })
    };
    let (spread, p1) = farthest(&|p| (p - p0).norm());
    if spread <= 0.0 {
        return Err(problem());
    }
    let axis = (p1 - p0) / spread;
    let (_, p2) = farthest(&|p| (p - p0).cross(&axis).norm());
    let plane = (p1 - p0).cross(&(p2 - p0));
    let plane_norm = plane.norm();
    if plane_norm <= 1e-9 * spread * spread {
        return Err(problem());
    }
    let plane = plane / plane_norm;
    let (height, _) = farthest(&|p| (p - p0).dot(&plane).abs());
    if height <= 1e-9 * spread { Err(problem()) } else { Ok(()) }
}

fn check_faces(mesh: &TriMesh) -> Result<(), ShapeProblem> {
    if mesh.faces.is_empty() {
        return Err(ShapeProblem::new("faces", "is empty: a mesh needs at least one triangle"));
    }
    let n = mesh.vertices.len();
    for (i, face) in mesh.faces.iter().enumerate() {
        if let Some(&v) = face.iter().find(|&&v| v as usize >= n) {
            return Err(ShapeProblem::new(
                "faces",
                format!("face {i} {face:?} indexes vertex {v}, but there are {n} vertices"),
            ));
        }
        if face[0] == face[1] || face[1] == face[2] || face[0] == face[2] {
            return Err(ShapeProblem::new("faces", format!("face {i} {face:?} repeats a vertex")));
        }
    }
    Ok(())
}

/// Closed and consistently oriented with outward normals, vertices at equal coordinates merged.
fn check_closed(mesh: &TriMesh) -> Result<(), ShapeProblem> {
    // Vertices at the same coordinates (seams of OBJ files, unindexed STL) are one vertex.
    let mut canonical: HashMap<[u64; 3], u32> = HashMap::new();
    let ids: Vec<u32> = mesh
        .vertices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = [p.x, p.y, p.z].map(|v| if v == 0.0 { 0 } else { v.to_bits() });
            *canonical.entry(key).or_insert(i as u32)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for face in mesh.faces.iter() {
        let f = face.map(|v| ids[v as usize]);
        for k in 0..3 {
            *edges.entry((f[k], f[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    let open = "the mesh is not closed and consistently oriented (pass solid=false to use it as a surface)";
    for (&(i, j), &count) in &edges {
        if count > 1 {
            return Err(ShapeProblem::new(
                "faces",
                format!("edge {i}-{j} is run in the same direction by {count} faces: {open}"),
            ));
        }
        if !edges.contains_key(&(j, i)) {
            return Err(ShapeProblem::new("faces", format!("edge {i}-{j} has no face on its other side: {open}")));
        }
    }
    // Divergence theorem: six times the enclosed volume, positive for outward normals.
    let volume6: Real = mesh
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| mesh.vertices[v as usize].coords);
            a.dot(&b.cross(&c))
        })
        .sum();
    if volume6.is_nan() || volume6 <= 0.0 {
        return Err(ShapeProblem::new(
            "faces",
            format!(
                "enclose a signed volume of {} m^3: the faces must wind counter-clockwise seen from outside",
                volume6 / 6.0
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_any_finite_scale_are_normalised() {
        // 1e300 and 1e-200 used to be refused as zero (their squares overflow or underflow).
        for scale in [1e300, 1e-200, 5e-324, 1.0, 3.0, Real::MAX] {
            let normal = HalfSpace::new([0.0, 0.0, 0.0], [scale, 0.0, -scale]).normal;
            let expected = Vector3::new(1.0, 0.0, -1.0) / 2.0_f64.sqrt();
            assert!((normal - expected).norm() <= 4.0 * Real::EPSILON, "{scale:e}: {normal:?}");
            assert_eq!(Shape::HalfSpace(HalfSpace::new([0.0; 3], [scale, 0.0, -scale])).check(), Ok(()));
        }
        let unit = Vector3::new(0.6, 0.0, 0.8);
        assert_eq!(normalised(normalised(unit)), normalised(unit));
        for zero_or_bad in [Vector3::zeros(), Vector3::new(Real::NAN, 0.0, 1.0), Vector3::new(Real::INFINITY, 0.0, 0.0)]
        {
            assert!(Shape::HalfSpace(HalfSpace::new([0.0; 3], zero_or_bad.into())).check().is_err());
        }
    }

    #[test]
    fn a_negative_zero_radius_is_a_zero_radius() {
        let sphere = Shape::Sphere(Sphere::new([0.0; 3], -0.0)).normalised();
        let Shape::Sphere(s) = sphere else { unreachable!() };
        assert!(s.radius == 0.0 && s.radius.is_sign_positive());
        let Shape::Capsule(c) = Shape::Capsule(Capsule::new([0.0; 3], [1.0, 0.0, 0.0], -0.0)).normalised() else {
            unreachable!()
        };
        assert!(c.radius.is_sign_positive());
        assert!(Shape::Sphere(Sphere::new([0.0; 3], -1e-300)).check().is_err());
    }
}
