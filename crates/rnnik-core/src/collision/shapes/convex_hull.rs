//! The convex hull of a point cloud, placed by a pose.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::{ConvexPolyhedron, SharedShape};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_points, check_pose, sphere_around};
use crate::collision::parry::{convex_proximity, from_parry, pose_to_parry, to_parry};
use crate::collision::scene::{Fields, MeshFolder, points_json, pose_json};
use crate::collision::segment::Proximity;
use crate::math::Real;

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

    fn parry_points(&self) -> Vec<Vector> {
        self.points.iter().map(|p| to_parry(&p.coords)).collect()
    }
}

impl ShapeKind for ConvexHull {
    const KIND: &'static str = "convex_hull";
    const FIELDS: &'static [&'static str] = &["points", "pose"];
    type Built = (Arc<ConvexPolyhedron>, Pose);

    fn check(&self) -> Result<(), ShapeProblem> {
        check_points("points", &self.points)?;
        check_pose(&self.pose)?;
        check_not_coplanar(&self.points)
    }

    fn build(&self) -> Result<Self::Built, ShapeProblem> {
        let hull = ConvexPolyhedron::from_convex_hull(&self.parry_points()).ok_or_else(degenerate)?;
        Ok((Arc::new(hull), pose_to_parry(&self.pose)))
    }

    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        sphere_around(self.points.iter().map(|p| self.pose * p))
    }

    #[inline]
    fn proximity(&self, built: &Self::Built, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        convex_proximity(a, b, link_radius, built.0.as_ref(), &built.1)
    }

    fn read_json(fields: &Fields<'_>, _: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        Ok(Self::new(fields.points("points")?, fields.pose()?))
    }

    fn write_json(&self) -> Value {
        json!({"points": points_json(&self.points), "pose": pose_json(&self.pose)})
    }

    /// The hull's own vertices (points inside it left out) and triangles; empty when the
    /// points span no volume.
    fn display_mesh(&self, _: usize, _: Real) -> DisplayMesh {
        let Ok((vertices, faces)) = parry3d_f64::transformation::try_convex_hull(&self.parry_points()) else {
            return DisplayMesh::default();
        };
        let vertices = vertices.into_iter().map(|v| self.pose * from_parry(v)).collect();
        DisplayMesh { vertices, faces }
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let shape = SharedShape::convex_hull(&self.parry_points()).ok_or_else(degenerate)?;
        Ok(ParryShape { kind: Self::KIND, shape, pose: self.pose })
    }
}

fn degenerate() -> ShapeProblem {
    ShapeProblem::new("points", "parry could not build their convex hull (degenerate)")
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
