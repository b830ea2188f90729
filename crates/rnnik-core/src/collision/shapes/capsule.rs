//! A capsule: the points within a radius of a segment.

use nalgebra::{Isometry3, Point3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_point, check_size, display, positive_zero};
use crate::collision::parry::to_parry;
use crate::collision::scene::{Fields, MeshFolder};
use crate::collision::segment::{Proximity, capsule_capsule};
use crate::math::Real;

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

impl ShapeKind for Capsule {
    const KIND: &'static str = "capsule";
    const FIELDS: &'static [&'static str] = &["a", "b", "radius"];
    const CLOSED_FORM: bool = true;
    type Built = ();

    /// A radius of -0.0 is a segment, not a negative size.
    fn normalised(self) -> Self {
        Self { radius: positive_zero(self.radius), ..self }
    }

    fn check(&self) -> Result<(), ShapeProblem> {
        check_point("a", &self.a)?;
        check_point("b", &self.b)?;
        check_size("radius", self.radius, false)
    }

    fn build(&self) -> Result<(), ShapeProblem> {
        Ok(())
    }

    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        (nalgebra::center(&self.a, &self.b), 0.5 * (self.b - self.a).norm() + self.radius)
    }

    #[inline]
    fn proximity(&self, _: &(), a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        let pair = capsule_capsule(a, b, link_radius, &self.a, &self.b, self.radius);
        Proximity { clearance: pair.clearance, t: pair.t_a, point: pair.point_a, normal: pair.normal }
    }

    fn read_json(fields: &Fields<'_>, _: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        Ok(Self { a: fields.point("a")?, b: fields.point("b")?, radius: fields.required("radius")? })
    }

    fn write_json(&self) -> Value {
        json!({"a": self.a.coords.as_slice(), "b": self.b.coords.as_slice(), "radius": self.radius})
    }

    fn display_mesh(&self, resolution: usize, _: Real) -> DisplayMesh {
        display::capsule(&self.a, &self.b, self.radius, resolution)
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let shape = SharedShape::capsule(to_parry(&self.a.coords), to_parry(&self.b.coords), self.radius);
        Ok(ParryShape { kind: Self::KIND, shape, pose: Isometry3::identity() })
    }
}
