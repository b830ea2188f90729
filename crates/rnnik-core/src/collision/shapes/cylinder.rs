//! A solid cylinder along the z axis of its pose.

use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::{Cylinder as ParryCylinder, SharedShape};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_pose, check_size, display};
use crate::collision::parry::{curved_proximity, cylinder_axis_fix, pose_to_parry};
use crate::collision::scene::{Fields, MeshFolder, pose_json};
use crate::collision::segment::Proximity;
use crate::math::Real;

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

impl ShapeKind for Cylinder {
    const KIND: &'static str = "cylinder";
    const FIELDS: &'static [&'static str] = &["radius", "half_height", "pose"];
    /// parry's cylinder, already turned so that parry's y is the pose's z.
    type Built = (ParryCylinder, Pose);

    fn check(&self) -> Result<(), ShapeProblem> {
        check_size("radius", self.radius, true)?;
        check_size("half_height", self.half_height, true)?;
        check_pose(&self.pose)
    }

    fn build(&self) -> Result<Self::Built, ShapeProblem> {
        let cylinder = ParryCylinder::new(self.half_height, self.radius);
        Ok((cylinder, pose_to_parry(&(self.pose * cylinder_axis_fix()))))
    }

    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        (Point3::from(self.pose.translation.vector), self.radius.hypot(self.half_height))
    }

    /// By a line search on parry's exact point distance (GJK and EPA are imprecise on it).
    #[inline]
    fn proximity(&self, built: &Self::Built, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        curved_proximity(a, b, link_radius, &built.0, &built.1)
    }

    fn read_json(fields: &Fields<'_>, _: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        let radius = fields.required("radius")?;
        Ok(Self { radius, half_height: fields.required("half_height")?, pose: fields.pose()? })
    }

    fn write_json(&self) -> Value {
        json!({"radius": self.radius, "half_height": self.half_height, "pose": pose_json(&self.pose)})
    }

    fn display_mesh(&self, resolution: usize, _: Real) -> DisplayMesh {
        display::cylinder(self.radius, self.half_height, resolution).transformed(&self.pose)
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let shape = SharedShape::cylinder(self.half_height, self.radius);
        Ok(ParryShape { kind: Self::KIND, shape, pose: self.pose * cylinder_axis_fix() })
    }
}
