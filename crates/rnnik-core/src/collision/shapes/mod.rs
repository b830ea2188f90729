//! Obstacle shapes: one file per shape behind [`ShapeKind`], and the table that registers them.
//!
//! A shape's file holds everything about it: the plain data (positions in the world frame in
//! metres, or in the frame of whatever places it; a shape with a `pose` is defined in its own
//! frame and placed by that rigid transform), its kind name, its normalisation and checks, what
//! is built once from it, its proximity to a link capsule and the cheap bound that culls far
//! pairs, its scene JSON and its display mesh. The [`shapes!`] table below lists each shape
//! once and generates the [`Shape`] enum and every dispatch over it (plain `match`es, no dynamic
//! dispatch on the query path).
//!
//! Scale: every coordinate and translation must satisfy `|x| <= MAX_COORDINATE` and every size
//! `<= MAX_SIZE` (both 1e6 m), so no distance computed from them can overflow to infinity.

mod capsule;
mod convex_hull;
mod cuboid;
mod cylinder;
mod display;
mod half_space;
mod sphere;
mod trimesh;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use serde_json::Value;

pub use capsule::Capsule;
pub use convex_hull::ConvexHull;
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use display::DisplayMesh;
pub use half_space::HalfSpace;
pub use sphere::Sphere;
pub use trimesh::TriMesh;

use super::obstacle::Obstacle;
use super::scene::{Fields, MeshFolder};
use super::segment::{Proximity, closest_point_on_segment};
use crate::math::{QUATERNION_NORM_TOL, Real};

/// Largest absolute coordinate accepted anywhere in a shape (m).
pub const MAX_COORDINATE: Real = 1e6;
/// Largest size (radius, half extent, half height) accepted (m).
pub const MAX_SIZE: Real = 1e6;

/// Relative slack added to bounding radii, so rounding never lets a bound exceed the truth.
pub(crate) const BOUND_SLACK: Real = 1e-9;

/// Everything the rest of the crate asks of one shape. Implemented once per shape file and
/// dispatched through the [`Shape`] enum that [`shapes!`] generates.
pub(crate) trait ShapeKind: Sized + Into<Shape> {
    /// The kind as scenes and messages spell it (`"sphere"`, `"box"`, ...).
    const KIND: &'static str;
    /// The scene JSON fields of the shape, besides `type` and `name`.
    const FIELDS: &'static [&'static str];
    /// Whether [`ShapeKind::proximity`] is an exact closed form costing about what
    /// [`ShapeKind::clearance_lower_bound`] does, so that culling by the bound gains nothing.
    const CLOSED_FORM: bool = false;
    /// What is built once from a valid shape for its queries (a parry shape and its placement,
    /// say; `()` for a closed form).
    type Built: Clone + Send + Sync;

    /// The shape with its numbers in canonical form (a unit normal, a `+0` radius); the default
    /// keeps it as it is.
    fn normalised(self) -> Self {
        self
    }

    /// Checks every number of the shape.
    ///
    /// # Errors
    /// The first field found invalid and why.
    fn check(&self) -> Result<(), ShapeProblem>;

    /// Builds what the queries need, from a shape that passed [`ShapeKind::check`].
    ///
    /// # Errors
    /// When parry refuses the data (a hull it cannot build, a mesh topology it rejects).
    fn build(&self) -> Result<Self::Built, ShapeProblem>;

    /// A sphere holding the whole shape: centre (m) and radius (m; infinite when unbounded).
    fn bounding_sphere(&self) -> (Point3<Real>, Real);

    /// Proximity of the capsule of `link_radius` (m) around `a -> b` to the shape, for a link
    /// within the scale of shapes (checked by the caller); see [`Obstacle::proximity`].
    fn proximity(&self, built: &Self::Built, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity;

    /// A lower bound (m) of [`ShapeKind::proximity`]'s clearance; `bound` is
    /// [`ShapeKind::bounding_sphere`], computed once. The default is the clearance to that sphere.
    fn clearance_lower_bound(
        &self,
        _built: &Self::Built,
        bound: &(Point3<Real>, Real),
        a: &Point3<Real>,
        b: &Point3<Real>,
        link_radius: Real,
    ) -> Real {
        sphere_bound(bound, a, b) - link_radius
    }

    /// Reads the shape from its scene JSON fields (unknown fields are refused before).
    ///
    /// # Errors
    /// The field missing or invalid and why.
    fn read_json(fields: &Fields<'_>, files: &MeshFolder<'_>) -> Result<Self, ShapeProblem>;

    /// The shape's scene JSON fields (an object, without `type` and `name`).
    fn write_json(&self) -> Value;

    /// A triangle mesh of the surface for drawing, in the shape's placing frame, counter-clockwise
    /// seen from outside; curved surfaces with `resolution` segments around (inscribed), an
    /// unbounded one as a square patch of half side `plane_half_size` (m).
    fn display_mesh(&self, resolution: usize, plane_half_size: Real) -> DisplayMesh;

    /// The shape as a parry shape and its pose in the shape's placing frame, for queries of one
    /// shape against another ([`super::shape_proximity`]). Allocates: build it once.
    ///
    /// # Errors
    /// When parry refuses the data.
    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem>;
}

/// A shape as parry sees it, placed in the frame its data is given in (the world for an
/// obstacle, a link's frame for a link body).
#[derive(Clone)]
pub struct ParryShape {
    /// The shape's kind (`"sphere"`, ...), for messages.
    pub kind: &'static str,
    /// The parry geometry, in its own local frame.
    pub shape: SharedShape,
    /// Placing frame from parry's local frame.
    pub pose: Isometry3<Real>,
}

impl std::fmt::Debug for ParryShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParryShape").field("kind", &self.kind).field("pose", &self.pose).finish()
    }
}

/// Access to one shape's data inside a [`Shape`], by type: `shape.get::<Sphere>()`.
pub trait ShapeVariant: Sized {
    /// The data when `shape` is of this type.
    fn of(shape: &Shape) -> Option<&Self>;
}

/// The registration table: each shape once, as `Variant(Type)`, in the order of serialisation
/// (appending keeps old bytes readable). Generates [`Shape`], the built-data enum, every
/// dispatch and the `From` conversions.
macro_rules! shapes {
    ($($(#[$doc:meta])* $variant:ident($ty:ty),)+) => {
        /// Every obstacle shape.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[non_exhaustive]
        pub enum Shape {
            $($(#[$doc])* $variant($ty),)+
        }

        /// What each shape builds once ([`ShapeKind::Built`]), kept by its obstacle.
        #[derive(Clone)]
        pub(crate) enum Built {
            $($variant(<$ty as ShapeKind>::Built),)+
        }

        $(
            impl From<$ty> for Shape {
                fn from(shape: $ty) -> Self {
                    Shape::$variant(shape)
                }
            }

            impl From<$ty> for Obstacle {
                fn from(shape: $ty) -> Self {
                    Obstacle::new(Shape::$variant(shape))
                }
            }

            impl ShapeVariant for $ty {
                fn of(shape: &Shape) -> Option<&Self> {
                    match shape {
                        Shape::$variant(s) => Some(s),
                        _ => None,
                    }
                }
            }
        )+

        impl Shape {
            /// Every kind, in the order of the table (`"sphere"`, `"capsule"`, ...).
            pub const KINDS: &'static [&'static str] = &[$(<$ty as ShapeKind>::KIND),+];

            /// The shape's kind as scenes and messages spell it (`"sphere"`, `"box"`, ...).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Shape::$variant(_) => <$ty as ShapeKind>::KIND,)+
                }
            }

            /// Whether the shape's proximity is a cheap exact closed form (nothing to gain by
            /// culling with [`Obstacle::clearance_lower_bound`] first).
            pub fn has_closed_form(&self) -> bool {
                match self {
                    $(Shape::$variant(_) => <$ty as ShapeKind>::CLOSED_FORM,)+
                }
            }

            /// Checks every number of the shape.
            ///
            /// # Errors
            /// The first field found invalid and why.
            pub fn check(&self) -> Result<(), ShapeProblem> {
                match self {
                    $(Shape::$variant(s) => s.check(),)+
                }
            }

            /// A triangle mesh of the shape for drawing, in its placing frame (the world for an
            /// obstacle), each face counter-clockwise seen from outside: curved surfaces with
            /// `resolution` (at least 3) segments around, inscribed in the true surface; a
            /// half-space as a square patch of half side `plane_half_size` (m) centred on its
            /// point, facing along its normal.
            pub fn display_mesh(&self, resolution: usize, plane_half_size: Real) -> DisplayMesh {
                let resolution = resolution.max(3);
                match self {
                    $(Shape::$variant(s) => s.display_mesh(resolution, plane_half_size),)+
                }
            }

            /// The shape as a parry shape placed in its frame, for shape-against-shape queries
            /// ([`super::shape_proximity`]). Allocates: build it once per shape.
            ///
            /// # Errors
            /// The field parry refuses (a degenerate hull, a mesh topology).
            pub fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
                self.check()?;
                match self {
                    $(Shape::$variant(s) => s.parry_shape(),)+
                }
            }

            /// The shape's data if it is an `S` (`shape.get::<Sphere>()`).
            pub fn get<S: ShapeVariant>(&self) -> Option<&S> {
                S::of(self)
            }

            pub(crate) fn normalised(self) -> Self {
                match self {
                    $(Shape::$variant(s) => Shape::$variant(s.normalised()),)+
                }
            }

            pub(crate) fn build(&self) -> Result<Built, ShapeProblem> {
                match self {
                    $(Shape::$variant(s) => s.build().map(Built::$variant),)+
                }
            }

            pub(crate) fn bounding_sphere(&self) -> (Point3<Real>, Real) {
                match self {
                    $(Shape::$variant(s) => s.bounding_sphere(),)+
                }
            }

            #[inline]
            pub(crate) fn proximity(
                &self,
                built: &Built,
                a: &Point3<Real>,
                b: &Point3<Real>,
                link_radius: Real,
            ) -> Proximity {
                match (self, built) {
                    $((Shape::$variant(s), Built::$variant(g)) => s.proximity(g, a, b, link_radius),)+
                    _ => nan_proximity(a),
                }
            }

            /// The proximity when the shape's is a closed form ([`ShapeKind::CLOSED_FORM`]).
            #[inline(always)]
            pub(crate) fn closed_form_proximity(
                &self,
                built: &Built,
                a: &Point3<Real>,
                b: &Point3<Real>,
                link_radius: Real,
            ) -> Option<Proximity> {
                match (self, built) {
                    $((Shape::$variant(s), Built::$variant(g)) if <$ty as ShapeKind>::CLOSED_FORM => {
                        Some(s.proximity(g, a, b, link_radius))
                    })+
                    _ => None,
                }
            }

            #[inline]
            pub(crate) fn clearance_lower_bound(
                &self,
                built: &Built,
                bound: &(Point3<Real>, Real),
                a: &Point3<Real>,
                b: &Point3<Real>,
                link_radius: Real,
            ) -> Real {
                match (self, built) {
                    $((Shape::$variant(s), Built::$variant(g)) => {
                        s.clearance_lower_bound(g, bound, a, b, link_radius)
                    })+
                    _ => Real::NAN,
                }
            }

            /// The kind (as the table spells it) and scene fields of the type a scene names.
            pub(crate) fn scene_fields(kind: &str) -> Option<(&'static str, &'static [&'static str])> {
                $(if kind == <$ty as ShapeKind>::KIND {
                    return Some((<$ty as ShapeKind>::KIND, <$ty as ShapeKind>::FIELDS));
                })+
                None
            }

            /// Reads a shape of `kind` (one [`Shape::scene_fields`] knows) from its fields.
            pub(crate) fn read_json(
                kind: &str,
                fields: &Fields<'_>,
                files: &MeshFolder<'_>,
            ) -> Result<Shape, ShapeProblem> {
                $(if kind == <$ty as ShapeKind>::KIND {
                    return <$ty as ShapeKind>::read_json(fields, files).map(Shape::$variant);
                })+
                Err(ShapeProblem::new("type", format!("`{kind}` is not an obstacle type")))
            }

            pub(crate) fn write_json(&self) -> Value {
                match self {
                    $(Shape::$variant(s) => s.write_json(),)+
                }
            }
        }
    };
}

shapes! {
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

/// The answer for a query that cannot be made (an invalid shape).
#[inline]
pub(crate) fn nan_proximity(a: &Point3<Real>) -> Proximity {
    Proximity { clearance: Real::NAN, t: 0.0, point: *a, normal: Vector3::z() }
}

/// The clearance (m) of the segment `a -> b` to a bounding sphere, made a little smaller so that
/// rounding never lets it exceed the truth.
#[inline]
pub(crate) fn sphere_bound(bound: &(Point3<Real>, Real), a: &Point3<Real>, b: &Point3<Real>) -> Real {
    let (center, radius) = bound;
    let (_, nearest) = closest_point_on_segment(a, b, center);
    (nearest - center).norm() - radius * (1.0 + BOUND_SLACK) - BOUND_SLACK
}

/// The centre of the box around `points` and the largest distance of a point from it.
pub(crate) fn sphere_around(points: impl Iterator<Item = Point3<Real>>) -> (Point3<Real>, Real) {
    let points: Vec<Point3<Real>> = points.collect();
    let Some(first) = points.first() else { return (Point3::origin(), 0.0) };
    let (lo, hi) = points.iter().fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let center = nalgebra::center(&lo, &hi);
    let radius = points.iter().map(|p| (p - center).norm()).fold(0.0, Real::max);
    (center, radius)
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
pub(crate) fn positive_zero(value: Real) -> Real {
    if value == 0.0 { 0.0 } else { value }
}

/// `v / |v|` for any finite non-zero `v`, however large or small (a zero or non-finite `v` is
/// kept, for validation to refuse).
pub(crate) fn normalised(v: Vector3<Real>) -> Vector3<Real> {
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

pub(crate) fn check_point(field: &str, p: &Point3<Real>) -> Result<(), ShapeProblem> {
    p.iter().try_for_each(|v| check_coordinate(field, *v))
}

pub(crate) fn check_points(field: &str, points: &[Point3<Real>]) -> Result<(), ShapeProblem> {
    for (i, p) in points.iter().enumerate() {
        check_point(field, p).map_err(|e| ShapeProblem::new(field, format!("point {i} {}", e.reason)))?;
    }
    Ok(())
}

/// A size finite, `<= MAX_SIZE` and `> 0` (`positive`) or `>= 0`.
pub(crate) fn check_size(field: &str, value: Real, positive: bool) -> Result<(), ShapeProblem> {
    let ok = value.is_finite() && value <= MAX_SIZE && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        return Ok(());
    }
    let bound = if positive { "> 0" } else { ">= 0" };
    Err(ShapeProblem::new(field, format!("must be finite, {bound} and <= {MAX_SIZE:e} m, got {value}")))
}

pub(crate) fn check_normal(n: &Vector3<Real>) -> Result<(), ShapeProblem> {
    if !n.iter().all(|v| v.is_finite()) {
        return Err(ShapeProblem::new("normal", format!("has a non-finite value {:?}", n.as_slice())));
    }
    if (n.norm() - 1.0).abs() > 1e-9 {
        return Err(ShapeProblem::new("normal", "must be non-zero"));
    }
    Ok(())
}

pub(crate) fn check_pose(pose: &Isometry3<Real>) -> Result<(), ShapeProblem> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_lists_every_kind_once_in_serialisation_order() {
        assert_eq!(Shape::KINDS, ["sphere", "capsule", "half_space", "box", "cylinder", "convex_hull", "trimesh"]);
        for kind in Shape::KINDS {
            assert_eq!(Shape::scene_fields(kind).map(|(k, _)| k), Some(*kind));
        }
        assert_eq!(Shape::scene_fields("torus"), None);
        let sphere = Shape::from(Sphere::new([0.0; 3], 1.0));
        assert_eq!(sphere.get::<Sphere>().map(|s| s.radius), Some(1.0));
        assert!(sphere.get::<Capsule>().is_none());
        assert!(sphere.has_closed_form());
        assert!(!Shape::from(Cuboid::new([0.1; 3], Isometry3::identity())).has_closed_form());
    }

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
