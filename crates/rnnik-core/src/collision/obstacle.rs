//! An obstacle: a shape, an optional name, and what is derived once from them (the parry
//! geometry, a bounding sphere for culling).

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::segment::Proximity;
use super::shapes::{Built, MAX_COORDINATE, MAX_SIZE, Shape, ShapeProblem};
use crate::error::InputError;
use crate::math::Real;

/// An obstacle in the world: any [`Shape`], optionally named.
///
/// Built with [`Obstacle::new`] (or `From` any shape). Construction never fails: a shape with
/// bad numbers is kept and reported by [`Obstacle::validate`], which every solver calls before
/// use; the queries of an invalid obstacle return NaN clearances rather than panic.
/// Cloning is cheap (meshes and hulls are shared). Decoding one (serde) refuses a shape that
/// [`Obstacle::check`] refuses, so decoded bytes never hold an invalid obstacle.
#[derive(Clone, Serialize, Deserialize)]
#[serde(try_from = "Record", into = "Record")]
pub struct Obstacle {
    shape: Shape,
    name: Option<String>,
    /// What the shape built once for its queries, or why it could not be built.
    pub(crate) geometry: Result<Built, ShapeProblem>,
    /// A sphere holding the whole shape (world frame): centre and radius (m); the radius is
    /// infinite for a half-space, whose bound is computed exactly instead.
    pub(crate) bound: (Point3<Real>, Real),
}

/// What an obstacle is made of, for serde (the derived parts are rebuilt on reading).
#[derive(Serialize, Deserialize)]
struct Record {
    shape: Shape,
    name: Option<String>,
}

impl TryFrom<Record> for Obstacle {
    type Error = InputError;

    fn try_from(record: Record) -> Result<Self, InputError> {
        let obstacle = Obstacle::new(record.shape);
        let obstacle = match record.name {
            Some(name) => obstacle.with_name(name),
            None => obstacle,
        };
        obstacle.check().map_err(|problem| crate::format::refuse(obstacle.error(None, problem)))?;
        Ok(obstacle)
    }
}

impl From<Obstacle> for Record {
    fn from(obstacle: Obstacle) -> Self {
        Record { shape: obstacle.shape, name: obstacle.name }
    }
}

impl PartialEq for Obstacle {
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape && self.name == other.name
    }
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle").field("shape", &self.shape).field("name", &self.name).finish()
    }
}

impl From<Shape> for Obstacle {
    fn from(shape: Shape) -> Self {
        Obstacle::new(shape)
    }
}

impl Obstacle {
    /// An unnamed obstacle of `shape` (a half-space normal is normalised here).
    pub fn new(shape: impl Into<Shape>) -> Self {
        let shape = shape.into().normalised();
        let geometry = shape.check().and_then(|()| shape.build());
        let bound = shape.bounding_sphere();
        Self { shape, name: None, geometry, bound }
    }

    /// The same obstacle named `name` (used in messages and scenes).
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// The shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The name given, if any (lists call an unnamed obstacle `obstacle<i>`).
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The shape's kind (`"sphere"`, `"box"`, ...).
    pub fn kind(&self) -> &'static str {
        self.shape.kind()
    }

    /// The bounding sphere used by [`Obstacle::clearance_lower_bound`]: centre (m, world frame)
    /// and radius (m); the radius is infinite for a half-space.
    pub fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        self.bound
    }

    /// Checks the obstacle's numbers; `index` is its place in the list, for the message.
    ///
    /// # Errors
    /// [`InputError::InvalidShape`] naming the obstacle (index, name, kind) and the field.
    pub fn validate(&self, index: usize) -> Result<(), InputError> {
        self.check().map_err(|problem| self.error(Some(index), problem))
    }

    /// The first problem with the obstacle's numbers, if any (no index known yet).
    ///
    /// # Errors
    /// The field found invalid and why.
    pub fn check(&self) -> Result<(), ShapeProblem> {
        match &self.geometry {
            Ok(_) => Ok(()),
            Err(problem) => Err(problem.clone()),
        }
    }

    /// [`Obstacle::proximity`] after checking the link capsule: its end points finite and within
    /// [`MAX_COORDINATE`], its radius finite, >= 0 and <= [`MAX_SIZE`].
    ///
    /// # Errors
    /// [`InputError::OutOfScale`] naming `a` or `b`, or [`InputError::OutOfRange`] naming
    /// `link_radius`; [`InputError::InvalidShape`] for an obstacle that fails validation.
    pub fn checked_proximity(
        &self,
        a: &Point3<Real>,
        b: &Point3<Real>,
        link_radius: Real,
    ) -> Result<Proximity, InputError> {
        check_link(a, b, link_radius)?;
        self.check().map_err(|problem| self.error(None, problem))?;
        Ok(self.proximity(a, b, link_radius))
    }

    /// The error naming this obstacle for `problem`.
    pub fn error(&self, index: Option<usize>, problem: ShapeProblem) -> InputError {
        InputError::InvalidShape {
            index,
            name: self.name.clone(),
            kind: self.kind(),
            field: problem.field,
            reason: problem.reason,
        }
    }
}

/// Checks a link capsule against the scale every shape is held to: end points finite and within
/// [`MAX_COORDINATE`], radius finite, >= 0 and <= [`MAX_SIZE`] (beyond it parry's queries
/// overflow, and some of them index out of bounds).
///
/// # Errors
/// [`InputError::OutOfScale`] naming `a` or `b`, or [`InputError::OutOfRange`] naming
/// `link_radius`.
pub fn check_link(a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Result<(), InputError> {
    for (name, point) in [("a", a), ("b", b)] {
        if let Some(&value) = point.iter().find(|v| !in_scale(**v)) {
            return Err(InputError::OutOfScale { name, row: None, what: "has the coordinate".into(), value });
        }
    }
    if !(link_radius.is_finite() && (0.0..=MAX_SIZE).contains(&link_radius)) {
        return Err(InputError::OutOfRange {
            name: "link_radius",
            value: link_radius,
            requirement: "must be finite, >= 0 and <= 1e6 (m)",
        });
    }
    Ok(())
}

/// Whether a coordinate is finite and within [`MAX_COORDINATE`] (the test queries rely on).
#[inline]
pub(crate) fn in_scale(value: Real) -> bool {
    value.abs() <= MAX_COORDINATE
}

/// Whether a link capsule is within the scale queries are defined for (NaN fails).
#[inline]
pub(crate) fn link_in_scale(a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> bool {
    a.iter().chain(b.iter()).all(|v| in_scale(*v)) && link_radius <= MAX_SIZE
}

/// Checks that no obstacle takes the name of a robot body, which would make pair names such as
/// `("hand", "forearm")` ambiguous; `bodies` are the link segments' names and the base column's.
///
/// # Errors
/// [`InputError::NameClash`] naming the obstacle and the body.
pub fn check_obstacle_names<'a>(
    obstacles: &[Obstacle],
    bodies: impl IntoIterator<Item = &'a str> + Clone,
) -> Result<(), InputError> {
    for (index, obstacle) in obstacles.iter().enumerate() {
        let Some(name) = obstacle.name() else { continue };
        if let Some(body) = bodies.clone().into_iter().find(|body| *body == name) {
            return Err(InputError::NameClash { index, kind: obstacle.kind(), name: body.to_string() });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use nalgebra::Isometry3;

    use super::*;
    use crate::collision::{Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, Sphere, TriMesh};

    fn every_shape() -> Vec<Obstacle> {
        let tetrahedron =
            vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
        let faces = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        vec![
            Sphere::new([0.0; 3], 0.1).into(),
            Capsule::new([0.0; 3], [1.0, 0.0, 0.0], 0.1).into(),
            HalfSpace::new([0.0; 3], [0.0, 0.0, 1.0]).into(),
            Cuboid::new([0.1; 3], Isometry3::identity()).into(),
            Cylinder::new(0.1, 0.2, Isometry3::identity()).into(),
            ConvexHull::new(tetrahedron.clone(), Isometry3::identity()).into(),
            TriMesh::new(tetrahedron, faces, Isometry3::identity(), true).into(),
        ]
    }

    #[test]
    fn links_beyond_the_scale_of_shapes_give_nan_and_a_typed_error_not_a_panic() {
        // A link end at 1e300 used to index out of bounds in parry's EPA (boxes, hulls).
        let near = Point3::new(0.0, 0.0, 1.0);
        for obstacle in every_shape() {
            for far in [1e300, -2e6, Real::NAN] {
                let a = Point3::new(far, 0.0, 0.0);
                assert!(obstacle.proximity(&a, &near, 0.0).clearance.is_nan(), "{}", obstacle.kind());
                let e = obstacle.checked_proximity(&near, &a, 0.0).unwrap_err();
                assert!(matches!(e, InputError::OutOfScale { name: "b", row: None, .. }), "{e:?}");
                assert!(e.to_string().contains("beyond +-1e6 m"), "{e}");
            }
            let e = obstacle.checked_proximity(&near, &near, 1e300).unwrap_err();
            assert!(matches!(e, InputError::OutOfRange { name: "link_radius", .. }), "{e:?}");
            let edge = Point3::new(MAX_COORDINATE, 0.0, 0.0);
            let clearance = obstacle.checked_proximity(&edge, &near, MAX_SIZE).map(|p| p.clearance);
            assert!(clearance.as_ref().is_ok_and(|c| !c.is_nan()), "{}: {clearance:?}", obstacle.kind());
        }
    }

    #[test]
    fn an_obstacle_named_like_a_body_is_refused_naming_both() {
        let bodies = ["upper_arm", "hand", "base"];
        let named = |name: &str| Obstacle::new(Sphere::new([1.0; 3], 0.1)).with_name(name);
        assert_eq!(check_obstacle_names(&[named("table"), Obstacle::new(Sphere::new([0.0; 3], 0.1))], bodies), Ok(()));
        for body in bodies {
            let e = check_obstacle_names(&[named("table"), named(body)], bodies).unwrap_err();
            assert_eq!(e, InputError::NameClash { index: 1, kind: "sphere", name: body.into() });
            assert!(e.to_string().contains(&format!("obstacle 1 (sphere) is named `{body}`")), "{e}");
        }
    }
}
