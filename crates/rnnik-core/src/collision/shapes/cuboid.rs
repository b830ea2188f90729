//! A box, placed by a pose.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::{Cuboid as ParryCuboid, SharedShape};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{BOUND_SLACK, DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_pose, check_size, display};
use crate::collision::parry::{convex_proximity, pose_to_parry, to_parry};
use crate::collision::scene::{Fields, MeshFolder, pose_json};
use crate::collision::segment::Proximity;
use crate::math::Real;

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

impl ShapeKind for Cuboid {
    const KIND: &'static str = "box";
    const FIELDS: &'static [&'static str] = &["half_extents", "pose"];
    type Built = (ParryCuboid, Pose);

    fn check(&self) -> Result<(), ShapeProblem> {
        for v in self.half_extents.iter() {
            check_size("half_extents", *v, true)?;
        }
        check_pose(&self.pose)
    }

    fn build(&self) -> Result<Self::Built, ShapeProblem> {
        Ok((ParryCuboid::new(to_parry(&self.half_extents)), pose_to_parry(&self.pose)))
    }

    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        (Point3::from(self.pose.translation.vector), self.half_extents.norm())
    }

    #[inline]
    fn proximity(&self, built: &Self::Built, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        convex_proximity(a, b, link_radius, &built.0, &built.1)
    }

    /// The better of the bounding sphere and the box's own axes: along each of them the link's
    /// projection is an interval, and its gap to [-h, h] is a separation no point of the link
    /// can beat (a thin table under a link, say).
    #[inline]
    fn clearance_lower_bound(
        &self,
        _: &Self::Built,
        bound: &(Point3<Real>, Real),
        a: &Point3<Real>,
        b: &Point3<Real>,
        link_radius: Real,
    ) -> Real {
        let sphere = super::sphere_bound(bound, a, b);
        let (pa, pb) = (self.pose.inverse_transform_point(a), self.pose.inverse_transform_point(b));
        let mut slab: Real = Real::NEG_INFINITY;
        for k in 0..3 {
            let (lo, hi) = (pa[k].min(pb[k]), pa[k].max(pb[k]));
            let h = self.half_extents[k];
            slab = slab.max(lo - h).max(-h - hi);
        }
        let slab = slab - BOUND_SLACK * slab.abs() - BOUND_SLACK;
        sphere.max(slab) - link_radius
    }

    fn read_json(fields: &Fields<'_>, _: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        let half_extents = Vector3::from(fields.required::<[Real; 3]>("half_extents")?);
        Ok(Self { half_extents, pose: fields.pose()? })
    }

    fn write_json(&self) -> Value {
        json!({"half_extents": self.half_extents.as_slice(), "pose": pose_json(&self.pose)})
    }

    fn display_mesh(&self, _: usize, _: Real) -> DisplayMesh {
        display::cuboid(&self.half_extents).transformed(&self.pose)
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let h = self.half_extents;
        Ok(ParryShape { kind: Self::KIND, shape: SharedShape::cuboid(h.x, h.y, h.z), pose: self.pose })
    }
}
