//! A half-space: everything on one side of a plane (a floor, a wall).

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_normal, check_point, display, normalised};
use crate::collision::parry::to_parry;
use crate::collision::scene::{Fields, MeshFolder};
use crate::collision::segment::Proximity;
use crate::math::Real;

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

impl ShapeKind for HalfSpace {
    const KIND: &'static str = "half_space";
    const FIELDS: &'static [&'static str] = &["point", "normal"];
    const CLOSED_FORM: bool = true;
    type Built = ();

    /// The normal made unit length.
    fn normalised(self) -> Self {
        Self { normal: normalised(self.normal), ..self }
    }

    fn check(&self) -> Result<(), ShapeProblem> {
        check_point("point", &self.point)?;
        check_normal(&self.normal)
    }

    fn build(&self) -> Result<(), ShapeProblem> {
        Ok(())
    }

    /// Unbounded: the radius is infinite (the bound is computed exactly instead).
    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        (self.point, Real::INFINITY)
    }

    /// The lower end point decides (exact, closed form).
    #[inline]
    fn proximity(&self, _: &(), a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        let height_a = (a - self.point).dot(&self.normal);
        let height_b = (b - self.point).dot(&self.normal);
        let (t, point, height) = if height_b < height_a { (1.0, *b, height_b) } else { (0.0, *a, height_a) };
        Proximity { clearance: height - link_radius, t, point, normal: self.normal }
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
        let point = fields.point("point")?;
        Ok(Self { point, normal: Vector3::from(fields.required::<[Real; 3]>("normal")?) })
    }

    fn write_json(&self) -> Value {
        json!({"point": self.point.coords.as_slice(), "normal": self.normal.as_slice()})
    }

    fn display_mesh(&self, _: usize, plane_half_size: Real) -> DisplayMesh {
        display::plane_patch(&self.point, &self.normal, plane_half_size)
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let pose = Isometry3::translation(self.point.x, self.point.y, self.point.z);
        Ok(ParryShape { kind: Self::KIND, shape: SharedShape::halfspace(to_parry(&self.normal)), pose })
    }
}
