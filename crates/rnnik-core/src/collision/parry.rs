//! The one boundary with parry3d-f64: nalgebra <-> glam conversion, parry shapes built once per
//! obstacle, and the link-segment queries that parry answers (convex shapes, meshes).

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::query::details::contact_support_map_support_map;
use parry3d_f64::query::{self, ClosestPoints, PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::{
    ConvexPolyhedron, Cuboid as ParryCuboid, Cylinder as ParryCylinder, Segment, SupportMap, TriMesh as ParryTriMesh,
    TriMeshFlags,
};

use super::segment::{Proximity, closest_point_on_segment};
use super::shape::{Shape, ShapeProblem};
use crate::math::Real;

/// Samples along a link for the penetration search in a mesh (before refinement).
const MESH_SAMPLES: usize = 65;
/// How many local minima of the samples are refined.
const MESH_REFINED_MINIMA: usize = 4;
/// Cap on the iterations of the line search along a link.
const LINE_ITERATIONS: usize = 100;
/// Width of the parameter bracket at which the line search stops.
const LINE_TOLERANCE: Real = 1e-14;

/// A point or vector from nalgebra to parry.
#[inline]
pub(crate) fn to_parry(p: &Vector3<Real>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// A point from parry to nalgebra.
#[inline]
pub(crate) fn from_parry(v: Vector) -> Point3<Real> {
    Point3::new(v.x, v.y, v.z)
}

/// A rigid transform from nalgebra to parry.
pub(crate) fn pose_to_parry(iso: &Isometry3<Real>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(to_parry(&iso.translation.vector), Rot3::from_xyzw(q.i, q.j, q.k, q.w).normalize())
}

/// parry's cylinder lies along its local y; rnnik's along its pose's z. This is the fixed
/// rotation that takes parry's y onto z: shape pose = rnnik pose * this.
pub(crate) fn cylinder_axis_fix() -> Isometry3<Real> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

/// The parry side of an obstacle, built once from its shape.
#[derive(Clone)]
pub(crate) enum Geometry {
    /// Answered by a closed form (sphere, capsule, half-space): nothing to build.
    ClosedForm,
    /// A box.
    Cuboid(ParryCuboid, Pose),
    /// A cylinder, already turned so that parry's y is the pose's z.
    Cylinder(ParryCylinder, Pose),
    /// A convex hull.
    Hull(Arc<ConvexPolyhedron>, Pose),
    /// A triangle mesh with its pseudo-normals when solid.
    Mesh(Arc<ParryTriMesh>, Pose, bool),
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            Geometry::ClosedForm => "ClosedForm",
            Geometry::Cuboid(..) => "Cuboid",
            Geometry::Cylinder(..) => "Cylinder",
            Geometry::Hull(..) => "Hull",
            Geometry::Mesh(..) => "Mesh",
        };
        f.write_str(name)
    }
}

/// Builds the parry geometry of a shape whose numbers passed [`Shape::check`].
///
/// # Errors
/// When parry refuses the data (a hull it cannot build, a mesh topology it rejects).
pub(crate) fn build(shape: &Shape) -> Result<Geometry, ShapeProblem> {
    Ok(match shape {
        Shape::Sphere(_) | Shape::Capsule(_) | Shape::HalfSpace(_) => Geometry::ClosedForm,
        Shape::Box(b) => Geometry::Cuboid(ParryCuboid::new(to_parry(&b.half_extents)), pose_to_parry(&b.pose)),
        Shape::Cylinder(c) => Geometry::Cylinder(
            ParryCylinder::new(c.half_height, c.radius),
            pose_to_parry(&(c.pose * cylinder_axis_fix())),
        ),
        Shape::ConvexHull(h) => {
            let points: Vec<Vector> = h.points.iter().map(|p| to_parry(&p.coords)).collect();
            let hull = ConvexPolyhedron::from_convex_hull(&points)
                .ok_or_else(|| ShapeProblem::new("points", "parry could not build their convex hull (degenerate)"))?;
            Geometry::Hull(Arc::new(hull), pose_to_parry(&h.pose))
        }
        Shape::TriMesh(m) => {
            let vertices: Vec<Vector> = m.vertices.iter().map(|p| to_parry(&p.coords)).collect();
            let flags = if m.solid {
                TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES
            } else {
                TriMeshFlags::empty()
            };
            let mesh = ParryTriMesh::with_flags(vertices, m.faces.to_vec(), flags)
                .map_err(|e| ShapeProblem::new("faces", format!("parry refused the mesh: {e}")))?;
            Geometry::Mesh(Arc::new(mesh), pose_to_parry(&m.pose), m.solid)
        }
    })
}

/// Parameter in [0, 1] of the point of `a -> b` nearest `p`.
fn parameter(a: &Point3<Real>, b: &Point3<Real>, p: &Point3<Real>) -> Real {
    closest_point_on_segment(a, b, p).0
}

fn unit(v: Vector) -> Option<Vector3<Real>> {
    let n = Vector3::new(v.x, v.y, v.z);
    let norm = n.norm();
    (norm > 0.0 && norm.is_finite()).then(|| n / norm)
}

/// Proximity of the capsule (`a -> b`, `link_radius`) to a convex parry shape at `pose`: GJK
/// when apart, EPA penetration depth when overlapping (parry's `contact`).
pub(crate) fn convex_proximity<G: SupportMap + PointQuery>(
    a: &Point3<Real>,
    b: &Point3<Real>,
    link_radius: Real,
    shape: &G,
    pose: &Pose,
) -> Proximity {
    let segment = Segment::new(to_parry(&a.coords), to_parry(&b.coords));
    // The segment sits at the identity, so parry's contact is in the world frame.
    if let Some(contact) = contact_support_map_support_map(pose, &segment, shape, Real::MAX)
        && let Some(outward) = unit(contact.normal1)
        && contact.dist.is_finite()
    {
        let t = parameter(a, b, &from_parry(contact.point1));
        let point = a + (b - a) * t;
        return Proximity { clearance: contact.dist - link_radius, t, point, normal: -outward };
    }
    // EPA can fail on (nearly) degenerate overlaps; the signed distance of a point to a convex
    // solid is convex along the segment, so a line search on its slope finds the minimum.
    curved_proximity(a, b, link_radius, shape, pose)
}

/// Proximity to a curved convex shape (the cylinder), on which GJK stops at a relative
/// precision of about 1e-7 and EPA is worse: the minimum along the link of parry's exact signed
/// point distance, by a line search on its slope (the signed distance to a convex solid is
/// convex along a segment, so the search finds the global minimum, to rounding). Apart, this is the exact distance;
/// overlapping, the depth of the link's deepest axis point.
pub(crate) fn curved_proximity<G: PointQuery>(
    a: &Point3<Real>,
    b: &Point3<Real>,
    link_radius: Real,
    shape: &G,
    pose: &Pose,
) -> Proximity {
    let signed = |p: &Point3<Real>| signed_point(shape, pose, p, true);
    let (t, (distance, normal)) = line_minimum(a, b, 0.0, 1.0, &signed);
    Proximity { clearance: distance - link_radius, t, point: a + (b - a) * t, normal }
}

/// Signed distance (m) from `p` (world) to the shape at `pose` and the unit direction in which
/// it grows. `solid`: negative inside; otherwise the distance to the surface.
fn signed_point<G: PointQuery + ?Sized>(
    shape: &G,
    pose: &Pose,
    p: &Point3<Real>,
    solid: bool,
) -> (Real, Vector3<Real>) {
    let local = pose.inverse_transform_point(to_parry(&p.coords));
    let projection = shape.project_local_point(local, false);
    signed_from_projection(pose, local, projection.point, solid && projection.is_inside, None)
}

fn signed_from_projection(
    pose: &Pose,
    local: Vector,
    surface: Vector,
    inside: bool,
    face_normal: Option<Vector>,
) -> (Real, Vector3<Real>) {
    let offset = local - surface;
    let distance = offset.length();
    let outward = if distance > 0.0 { unit(if inside { -offset } else { offset }) } else { face_normal.and_then(unit) };
    let local_normal = outward.unwrap_or_else(Vector3::z);
    let world = pose.rotation * to_parry(&local_normal);
    let normal = unit(world).unwrap_or_else(Vector3::z);
    (if inside { -distance } else { distance }, normal)
}

/// Signed distance from `p` to a mesh (negative inside a solid one, by parry's pseudo-normals).
fn signed_point_mesh(mesh: &ParryTriMesh, pose: &Pose, p: &Point3<Real>, solid: bool) -> (Real, Vector3<Real>) {
    let local = pose.inverse_transform_point(to_parry(&p.coords));
    let (projection, (face, _)) = mesh.project_local_point_and_get_location(local, false);
    let face_normal = mesh.triangle(face.min(mesh.indices().len().saturating_sub(1) as u32)).normal();
    signed_from_projection(pose, local, projection.point, solid && projection.is_inside, face_normal)
}

/// Proximity of the capsule (`a -> b`, `link_radius`) to a mesh at `pose`.
///
/// Apart from the mesh (and, for a solid one, outside it): parry's closest points, exact. When
/// the link crosses the surface or lies inside a solid mesh, the clearance is the signed
/// distance of the link's deepest axis point to the surface: the minimum over the segment of
/// parry's signed point distance, found by sampling and a line search on the slope.
pub(crate) fn mesh_proximity(
    a: &Point3<Real>,
    b: &Point3<Real>,
    link_radius: Real,
    mesh: &ParryTriMesh,
    pose: &Pose,
    solid: bool,
) -> Proximity {
    let segment = Segment::new(to_parry(&a.coords), to_parry(&b.coords));
    let apart = query::closest_points(&Pose::IDENTITY, &segment, pose, mesh, Real::MAX);
    if let Ok(ClosestPoints::WithinMargin(on_link, on_mesh)) = apart {
        let inside = solid && signed_point_mesh(mesh, pose, a, true).0 < 0.0;
        let offset = on_link - on_mesh;
        if let (false, Some(normal)) = (inside, unit(offset)) {
            let t = parameter(a, b, &from_parry(on_link));
            return Proximity { clearance: offset.length() - link_radius, t, point: a + (b - a) * t, normal };
        }
    }
    let signed = |p: &Point3<Real>| signed_point_mesh(mesh, pose, p, solid);
    let step = 1.0 / (MESH_SAMPLES - 1) as Real;
    let mut samples = [0.0; MESH_SAMPLES];
    for (i, value) in samples.iter_mut().enumerate() {
        *value = signed(&(a + (b - a) * (i as Real * step))).0;
    }
    // Refine around the deepest local minima of the samples (a non-convex mesh may have several).
    let mut minima: Vec<usize> = (0..MESH_SAMPLES)
        .filter(|&i| {
            (i == 0 || samples[i] <= samples[i - 1]) && (i + 1 == MESH_SAMPLES || samples[i] <= samples[i + 1])
        })
        .collect();
    minima.sort_by(|&i, &j| samples[i].total_cmp(&samples[j]));
    let mut best: Option<(Real, (Real, Vector3<Real>))> = None;
    for &i in minima.iter().take(MESH_REFINED_MINIMA) {
        // Each side of the sample separately: the distance need not be convex across it.
        let t = i as Real * step;
        for (lo, hi) in [((t - step).max(0.0), t), (t, (t + step).min(1.0))] {
            let candidate = line_minimum(a, b, lo, hi, &signed);
            if best.as_ref().is_none_or(|b| candidate.1.0 < b.1.0) {
                best = Some(candidate);
            }
        }
    }
    let (t, (distance, normal)) = best.unwrap_or_else(|| (0.0, signed(a)));
    Proximity { clearance: distance - link_radius, t, point: a + (b - a) * t, normal }
}

/// A signed distance and its direction at a point.
type SignedDistance<'a> = dyn Fn(&Point3<Real>) -> (Real, Vector3<Real>) + 'a;

/// The minimum of `f(a + t (b - a))` for t in [lo, hi], where `f` gives a signed distance and
/// its gradient (the normal): the slope along the segment is `normal . (b - a)`, so the minimum
/// is at an end whose slope points inward, else at the root of the slope, found by the Illinois
/// variant of regula falsi (superlinear where the distance is smooth, never slower than halving
/// the bracket at a kink). For a convex `f` (a point's signed distance to a convex solid) this
/// is the global minimum; otherwise the minimum in the bracket's basin. Capped.
fn line_minimum(
    a: &Point3<Real>,
    b: &Point3<Real>,
    lo: Real,
    hi: Real,
    f: &SignedDistance<'_>,
) -> (Real, (Real, Vector3<Real>)) {
    let d = b - a;
    let at = |t: Real| {
        let value = f(&(a + d * t));
        let slope = value.1.dot(&d);
        (t, value, slope)
    };
    let first = at(lo);
    if hi <= lo {
        return (first.0, first.1);
    }
    let last = at(hi);
    let mut best = if last.1.0 < first.1.0 { (last.0, last.1) } else { (first.0, first.1) };
    // No sign change of the slope: the better end (for a convex function, the one the slope
    // points to).
    if first.2 >= 0.0 || last.2 <= 0.0 {
        return best;
    }
    let (mut lo, mut g_lo, mut hi, mut g_hi) = (lo, first.2, hi, last.2);
    let mut side = 0_i8;
    for _ in 0..LINE_ITERATIONS {
        if hi - lo <= LINE_TOLERANCE {
            break;
        }
        let secant = lo - g_lo * (hi - lo) / (g_hi - g_lo);
        let t = if secant > lo && secant < hi { secant } else { 0.5 * (lo + hi) };
        let (t, value, slope) = at(t);
        if value.0 < best.1.0 {
            best = (t, value);
        }
        if slope == 0.0 {
            break;
        }
        if slope < 0.0 {
            (lo, g_lo) = (t, slope);
            if side < 0 {
                g_hi *= 0.5;
            }
            side = -1;
        } else {
            (hi, g_hi) = (t, slope);
            if side > 0 {
                g_lo *= 0.5;
            }
            side = 1;
        }
    }
    best
}
