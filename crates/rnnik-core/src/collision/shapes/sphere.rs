//! A sphere: a centre and a radius.

use nalgebra::{Isometry3, Point3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_point, check_size, display, positive_zero};
use crate::collision::scene::{Fields, MeshFolder};
use crate::collision::segment::{Proximity, segment_sphere};
use crate::math::Real;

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

impl ShapeKind for Sphere {
    const KIND: &'static str = "sphere";
    const FIELDS: &'static [&'static str] = &["center", "radius"];
    const CLOSED_FORM: bool = true;
    type Built = ();

    /// A radius of -0.0 is a point, not a negative size.
    fn normalised(self) -> Self {
        Self { radius: positive_zero(self.radius), ..self }
    }

    fn check(&self) -> Result<(), ShapeProblem> {
        check_point("center", &self.center)?;
        check_size("radius", self.radius, false)
    }

    fn build(&self) -> Result<(), ShapeProblem> {
        Ok(())
    }

    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        (self.center, self.radius)
    }

    #[inline]
    fn proximity(&self, _: &(), a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        segment_sphere(a, b, link_radius, &self.center, self.radius)
    }

    /// Exact: the bound is the clearance itself.
    #[inline]
    fn clearance_lower_bound(
        &self,
        built: &(),
        _: &(Point3<Real>, Real),
        a: &Point3<Real>,
        b: &Point3<Real>,
        link_radius: Real,
    ) -> Real {
        self.proximity(built, a, b, link_radius).clearance
    }

    fn read_json(fields: &Fields<'_>, _: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        Ok(Self { center: fields.point("center")?, radius: fields.required("radius")? })
    }

    fn write_json(&self) -> Value {
        json!({"center": self.center.coords.as_slice(), "radius": self.radius})
    }

    fn display_mesh(&self, resolution: usize, _: Real) -> DisplayMesh {
        display::sphere(self.radius, resolution).transformed(&Isometry3::translation(
            self.center.x,
            self.center.y,
            self.center.z,
        ))
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let pose = Isometry3::translation(self.center.x, self.center.y, self.center.z);
        Ok(ParryShape { kind: Self::KIND, shape: SharedShape::ball(self.radius), pose })
    }
}
