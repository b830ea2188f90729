//! One placed shape against another, through parry: the query a link body (a shape in a link's
//! frame) will make against an obstacle or another link body.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{self, ClosestPoints};

use super::obstacle::Obstacle;
use super::parry::{from_parry, pose_to_parry, to_parry};
use super::shapes::TriMesh;
use super::shapes::{ParryShape, ShapeProblem};
use crate::math::Real;

/// Where two shapes come closest, and how far apart they are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapePairProximity {
    /// Signed clearance (m): the distance between the surfaces, or minus the penetration depth
    /// (the shortest translation that separates them) when they overlap.
    pub clearance: Real,
    /// The witness point on the first shape's surface (m, world frame).
    pub point_a: Point3<Real>,
    /// The witness point on the second shape's surface (m, world frame).
    pub point_b: Point3<Real>,
    /// Unit direction from the second shape towards the first: moving the first along it
    /// increases the clearance at rate 1.
    pub normal: Vector3<Real>,
}

/// The proximity of shape `a` placed by `world_from_a` to shape `b` placed by `world_from_b`
/// (each [`ParryShape`] already holds its pose within the frame that places it).
///
/// Apart, the exact distance and closest points (parry's `closest_points`); touching or
/// overlapping, parry's contact (GJK/EPA for convex shapes), whose depth is the penetration
/// depth.
///
/// # Errors
/// A [`ShapeProblem`] naming both kinds when parry has no query for the pair (two half-spaces,
/// say).
pub fn shape_proximity(
    world_from_a: &Isometry3<Real>,
    a: &ParryShape,
    world_from_b: &Isometry3<Real>,
    b: &ParryShape,
) -> Result<ShapePairProximity, ShapeProblem> {
    let unsupported =
        |_| ShapeProblem::new("shape", format!("parry has no query of a {} against a {}", a.kind, b.kind));
    let (pose_a, pose_b) = (pose_to_parry(&(world_from_a * a.pose)), pose_to_parry(&(world_from_b * b.pose)));
    let (shape_a, shape_b) = (a.shape.as_ref(), b.shape.as_ref());
    if let ClosestPoints::WithinMargin(on_a, on_b) =
        query::closest_points(&pose_a, shape_a, &pose_b, shape_b, Real::MAX).map_err(unsupported)?
    {
        let (point_a, point_b) = (from_parry(on_a), from_parry(on_b));
        let offset = point_a - point_b;
        let distance = offset.norm();
        if distance > 0.0 {
            return Ok(ShapePairProximity { clearance: distance, point_a, point_b, normal: offset / distance });
        }
    }
    let contact = query::contact(&pose_a, shape_a, &pose_b, shape_b, 0.0).map_err(unsupported)?;
    let mut found = match contact {
        Some(contact) => ShapePairProximity {
            clearance: contact.dist,
            point_a: from_parry(contact.point1),
            point_b: from_parry(contact.point2),
            normal: -from_parry(contact.normal1).coords,
        },
        // EPA found no contact although the shapes overlap (it does for a box centred in a box):
        // the depth comes from the support functions below alone.
        None => {
            let point = from_parry(pose_a.translation);
            ShapePairProximity { clearance: Real::INFINITY, point_a: point, point_b: point, normal: Vector3::z() }
        }
    };
    // EPA may give no depth, or stop short of it (measured: 0 and 5e-18 m for a box 0.13 m deep
    // in a box). A point of one shape inside the other at depth `delta` proves a depth of at least
    // `delta`; when EPA's is shallower than that, the depth is taken from the support functions
    // (the shortest separating translation along the directions tried, never shallower than the
    // truth), so an overlap is never reported shallower than a point of it proves.
    let proven = inside_depth(&pose_a, shape_a, &pose_b, shape_b);
    // (EPA's depth equal to a proven one up to rounding is kept: it is exact there.)
    if (found.clearance.is_infinite() || -found.clearance < proven * (1.0 - 1e-9) - 1e-12)
        && let Some((depth, direction)) = support_depth(&pose_a, shape_a, &pose_b, shape_b)
    {
        found.clearance = -depth.max(proven);
        found.normal = direction;
    }
    if !found.clearance.is_finite() {
        // Neither shape has a support function (meshes): overlapping, by an unknown depth.
        found.clearance = -Real::EPSILON;
    }
    Ok(found)
}

/// The deepest either shape's origin (its centre, for the shapes bodies use) lies inside the
/// other (m; 0 when neither does). Every overlap is at least this deep, since moving the shapes
/// apart must carry that point out. Two point queries: more points (the support points along the
/// axes) made a hull body's cold solves 62 % dearer and found no case the origins miss.
fn inside_depth(
    pose_a: &parry3d_f64::math::Pose,
    a: &dyn parry3d_f64::shape::Shape,
    pose_b: &parry3d_f64::math::Pose,
    b: &dyn parry3d_f64::shape::Shape,
) -> Real {
    let depth =
        |point: parry3d_f64::math::Vector, pose: &parry3d_f64::math::Pose, shape: &dyn parry3d_f64::shape::Shape| {
            let projection = shape.project_point(pose, point, false);
            if projection.is_inside { (projection.point - point).length() } else { 0.0 }
        };
    depth(pose_a.translation, pose_b, b).max(depth(pose_b.translation, pose_a, a))
}

/// Directions the support depth tries: the three axes of each shape's frame (both ways) and a
/// Fibonacci sphere of this many.
const DEPTH_DIRECTIONS: usize = 64;

/// For two overlapping convex shapes, the shortest translation of `a` along the directions tried
/// (each direction `d` both ways: the overlap of the shapes' projections on it) that separates
/// them, and that direction (moving `a` along it increases the clearance): no shallower than the
/// penetration depth, the shortest over every direction. `None` when a shape has no support
/// function.
fn support_depth(
    pose_a: &parry3d_f64::math::Pose,
    a: &dyn parry3d_f64::shape::Shape,
    pose_b: &parry3d_f64::math::Pose,
    b: &dyn parry3d_f64::shape::Shape,
) -> Option<(Real, Vector3<Real>)> {
    let (sa, sb) = (a.as_support_map()?, b.as_support_map()?);
    let mut best: Option<(Real, Vector3<Real>)> = None;
    let mut consider = |d: parry3d_f64::math::Vector| {
        let (plus, minus) = (
            {
                let a_min = sa.support_point(pose_a, -d).dot(d);
                let b_max = sb.support_point(pose_b, d).dot(d);
                b_max - a_min
            },
            {
                let a_max = sa.support_point(pose_a, d).dot(d);
                let b_min = sb.support_point(pose_b, -d).dot(d);
                a_max - b_min
            },
        );
        // Separating by moving A along +d takes `plus`; along -d takes `minus`.
        let (depth, direction) = if plus <= minus { (plus, d) } else { (minus, -d) };
        if best.is_none_or(|(b, _)| depth < b) {
            best = Some((depth, Vector3::new(direction.x, direction.y, direction.z)));
        }
    };
    for pose in [pose_a, pose_b] {
        for axis in [parry3d_f64::math::Vector::X, parry3d_f64::math::Vector::Y, parry3d_f64::math::Vector::Z] {
            consider(pose.rotation * axis);
        }
    }
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    for i in 0..DEPTH_DIRECTIONS {
        let z = 1.0 - 2.0 * (i as Real + 0.5) / DEPTH_DIRECTIONS as Real;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as Real;
        consider(parry3d_f64::math::Vector::new(r * phi.cos(), r * phi.sin(), z));
    }
    best
}

/// The proximity of a convex link-body shape `a` placed by `world_from_a` to `obstacle`, whose
/// parry geometry `b` (its [`Shape::parry_shape`](super::Shape::parry_shape), built once) sits
/// in the world frame: [`shape_proximity`], with the one case parry's surface query cannot see
/// made honest. Against a triangle mesh parry measures to the surface, so a shape wholly inside
/// a solid mesh, or a mesh wholly inside the shape, would come out apart: when the surfaces do
/// not meet, a witness point of the shape inside the solid mesh, or the mesh's first vertex inside
/// the shape, turns the clearance negative (minus the distance between the surfaces: a depth no
/// deeper than the true one, so the pair is reported violated, never held).
///
/// # Errors
/// As [`shape_proximity`].
pub fn body_obstacle_proximity(
    world_from_a: &Isometry3<Real>,
    a: &ParryShape,
    obstacle: &Obstacle,
    b: &ParryShape,
) -> Result<ShapePairProximity, ShapeProblem> {
    let identity = Isometry3::identity();
    let mut p = shape_proximity(world_from_a, a, &identity, b)?;
    if p.clearance > 0.0
        && let Some(mesh) = obstacle.shape().get::<TriMesh>()
    {
        let inside_mesh = mesh.solid && obstacle.proximity(&p.point_a, &p.point_a, 0.0).clearance < 0.0;
        let vertex = mesh.faces.first().and_then(|f| mesh.vertices.get(f[0] as usize)).map(|v| mesh.pose * v);
        let pose = pose_to_parry(&(world_from_a * a.pose));
        let mesh_inside = vertex.is_some_and(|v| a.shape.as_ref().contains_point(&pose, to_parry(&v.coords)));
        if inside_mesh || mesh_inside {
            p.clearance = -p.clearance;
            p.normal = -p.normal;
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use nalgebra::{Translation3, UnitQuaternion};

    use super::*;
    use crate::collision::{Cuboid, Shape, Sphere};

    /// A deterministic stream of numbers in [0, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> Real {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as Real / (1u64 << 53) as Real
        }

        fn pose(&mut self, spread: Real) -> Isometry3<Real> {
            let t = Translation3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5);
            let axis = Vector3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5);
            let rotation = UnitQuaternion::from_scaled_axis(axis * 6.0);
            Isometry3::from_parts(Translation3::from(t.vector * spread), rotation)
        }
    }

    #[test]
    fn sphere_against_sphere_matches_the_closed_form_at_random_poses() {
        let mut rng = Lcg(11);
        for _ in 0..2000 {
            let (ra, rb) = (0.05 + 0.3 * rng.next(), 0.05 + 0.3 * rng.next());
            let (ca, cb) = ([rng.next() - 0.5, rng.next(), 0.0], [0.0, rng.next() - 0.5, rng.next()]);
            let a = Shape::from(Sphere::new(ca, ra)).parry_shape().unwrap();
            let b = Shape::from(Sphere::new(cb, rb)).parry_shape().unwrap();
            let (pa, pb) = (rng.pose(1.0), rng.pose(1.0));
            let (wa, wb) = (pa * Point3::from(ca), pb * Point3::from(cb));
            let p = shape_proximity(&pa, &a, &pb, &b).unwrap();
            let exact = (wa - wb).norm() - ra - rb;
            assert!((p.clearance - exact).abs() < 1e-9, "{} vs {exact}", p.clearance);
            let direction = (wa - wb).normalize();
            assert!((p.normal - direction).norm() < 1e-9, "{:?} vs {direction:?}", p.normal);
            assert!(((p.point_a - wa).norm() - ra).abs() < 1e-9 && ((p.point_b - wb).norm() - rb).abs() < 1e-9);
        }
    }

    #[test]
    fn box_against_sphere_matches_the_closed_form_at_random_poses() {
        let mut rng = Lcg(5);
        let (mut apart, mut overlapping) = (0, 0);
        for _ in 0..3000 {
            let half = Vector3::new(0.05 + 0.3 * rng.next(), 0.05 + 0.3 * rng.next(), 0.05 + 0.3 * rng.next());
            let radius = 0.02 + 0.2 * rng.next();
            let box_pose = rng.pose(0.5);
            let cuboid = Shape::from(Cuboid::new(half.into(), box_pose)).parry_shape().unwrap();
            let ball = Shape::from(Sphere::new([0.0; 3], radius)).parry_shape().unwrap();
            let (place_box, place_ball) = (rng.pose(0.5), rng.pose(1.0));
            let p = shape_proximity(&place_box, &cuboid, &place_ball, &ball).unwrap();
            // The closed form, in the box's frame: the nearest point of the box, or the shallowest
            // way out of it.
            let centre = (place_box * box_pose).inverse_transform_point(&(place_ball * Point3::origin()));
            let nearest = centre.coords.zip_map(&half, |c, h| c.clamp(-h, h));
            let outside = (centre.coords - nearest).norm();
            let exact = if outside > 0.0 {
                apart += 1;
                outside - radius
            } else {
                overlapping += 1;
                -(half - centre.coords.abs()).min() - radius
            };
            assert!((p.clearance - exact).abs() < 1e-9, "{} vs {exact}", p.clearance);
            // The witnesses are as far apart as the clearance says, along the normal.
            let gap = (p.point_a - p.point_b).dot(&p.normal);
            assert!((gap - p.clearance).abs() < 1e-9, "{gap} vs {}", p.clearance);
        }
        assert!(apart > 500 && overlapping > 100, "{apart} apart, {overlapping} overlapping");
    }

    #[test]
    fn every_shape_has_a_parry_shape_and_two_half_spaces_are_refused() {
        use crate::collision::{Capsule, ConvexHull, Cylinder, HalfSpace, TriMesh};
        let tetrahedron =
            vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
        let lift = Isometry3::translation(0.0, 0.0, 3.0);
        let shapes: Vec<Shape> = vec![
            Sphere::new([0.0; 3], 0.1).into(),
            Capsule::new([0.0; 3], [1.0, 0.0, 0.0], 0.1).into(),
            HalfSpace::new([0.0; 3], [0.0, 0.0, 1.0]).into(),
            Cuboid::new([0.1; 3], lift).into(),
            Cylinder::new(0.1, 0.2, lift).into(),
            ConvexHull::new(tetrahedron.clone(), lift).into(),
            TriMesh::new(tetrahedron, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], lift, true).into(),
        ];
        // Each against a unit ball 10 m up: the clearance is the ball's height above the shape.
        let ball = Shape::from(Sphere::new([0.0; 3], 1.0)).parry_shape().unwrap();
        let up = Isometry3::translation(0.0, 0.0, 10.0);
        for (shape, top) in shapes.iter().zip([0.1, 0.1, 0.0, 3.1, 3.2, 4.0, 4.0]) {
            let placed = shape.parry_shape().unwrap();
            let p = shape_proximity(&Isometry3::identity(), &placed, &up, &ball).unwrap();
            assert!((p.clearance - (10.0 - 1.0 - top)).abs() < 1e-6, "{}: {}", shape.kind(), p.clearance);
        }
        let floor = shapes[2].parry_shape().unwrap();
        let e = shape_proximity(&Isometry3::identity(), &floor, &up, &floor).unwrap_err();
        assert!(e.reason.contains("half_space against a half_space"), "{e:?}");
    }
}
