//! The shared boundary with parry3d-f64: nalgebra <-> glam conversion, and the link-segment
//! queries that parry answers (convex shapes, curved ones, meshes), which the shape files call.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::query::details::{contact_support_map_support_map, local_ray_intersection_with_triangle};
use parry3d_f64::query::{self, ClosestPoints, PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::{Segment, SupportMap, TriMesh as ParryTriMesh, TriMeshFlags};

use super::segment::{Proximity, closest_point_on_segment};
use super::shapes::ShapeProblem;
use super::shells::shells;
use crate::math::Real;

/// Samples along a link for the penetration search in a mesh (before refinement).
const MESH_SAMPLES: usize = 65;
/// Crossings of a link with a mesh's faces kept as knots of the search (any further ones are
/// counted but not kept: past this many, the samples carry the search).
const MESH_CROSSINGS: usize = 64;
/// Cap on the bisections of the search between knots (Piyavskii's rule, see `mesh_proximity`).
const MESH_BISECTIONS: usize = 64;
/// How far (m) below the best found the Lipschitz bound of a piece between knots may stay
/// before the piece is bisected.
const MESH_DEPTH_TOLERANCE: Real = 1e-5;
/// A GJK/EPA answer below this separation (m), an overlap or a touch, is checked against the
/// exact depth of the deepest axis point.
const EPA_ZERO_DEPTH: Real = 1e-9;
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
/// when apart, EPA penetration depth when overlapping (parry's `contact`); where EPA fails (no
/// answer, or a depth of zero while the link's axis is inside), the depth of the deepest axis
/// point.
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
        let epa = Proximity { clearance: contact.dist - link_radius, t, point, normal: -outward };
        // Overlapping, EPA is not to be trusted: through (nearly) the solid's centre it may give
        // up and report a depth of zero, rounding's worth, however deep the link (along 20 to
        // 60 % of the directions through a cube's centre), and elsewhere it can stop short (a
        // depth of 0.015 m for a link whose axis reaches 0.041 m into a box). The deepest axis
        // point's depth is never deeper than the penetration depth, so it is taken whenever it
        // is deeper; only overlapping (or touching) answers pay for the check.
        if contact.dist > EPA_ZERO_DEPTH {
            return epa;
        }
        let exact = curved_proximity(a, b, link_radius, shape, pose);
        return if exact.clearance < epa.clearance { exact } else { epa };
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

/// A triangle mesh as parry sees it, with what its signed distance needs.
pub(crate) struct MeshGeometry {
    /// The whole mesh: distances, the test for being apart, the crossings of a link.
    whole: ParryTriMesh,
    /// For a solid mesh of several shells, each shell alone (wound outward) with what a point
    /// it encloses adds to the winding number; empty for one shell or a surface.
    shells: Vec<(ParryTriMesh, i32)>,
}

impl MeshGeometry {
    /// The mesh of `vertices` and `faces`; `solid`: closed and oriented (checked before).
    ///
    /// # Errors
    /// When parry refuses the topology of the mesh or of one of its shells.
    pub(crate) fn new(vertices: &[Point3<Real>], faces: &[[u32; 3]], solid: bool) -> Result<Self, ShapeProblem> {
        let parry_mesh = |vertices: &[Point3<Real>], faces: &[[u32; 3]]| {
            let flags = if solid {
                TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES
            } else {
                TriMeshFlags::empty()
            };
            let points: Vec<Vector> = vertices.iter().map(|p| to_parry(&p.coords)).collect();
            ParryTriMesh::with_flags(points, faces.to_vec(), flags)
                .map_err(|e| ShapeProblem::new("faces", format!("parry refused the mesh: {e}")))
        };
        let whole = parry_mesh(vertices, faces)?;
        let found = if solid { shells(vertices, faces) } else { Vec::new() };
        // One closed, consistently oriented shell: the side of its nearest face (parry's
        // pseudo-normals) decides inside, at the cost of one nearest-face query.
        if found.len() <= 1 {
            return Ok(Self { whole, shells: Vec::new() });
        }
        let shells = found
            .iter()
            .map(|s| parry_mesh(&s.vertices, &s.faces).map(|mesh| (mesh, s.winding)))
            .collect::<Result<_, _>>()?;
        Ok(Self { whole, shells })
    }

    /// Signed distance (m) from `p` (world) to the mesh at `pose` and the unit direction in
    /// which it grows: for a solid, negative inside; for a surface, the distance to it.
    fn signed_point(&self, pose: &Pose, p: &Point3<Real>, solid: bool) -> (Real, Vector3<Real>) {
        let local = pose.inverse_transform_point(to_parry(&p.coords));
        if self.shells.is_empty() {
            let (projection, face_normal) = project_on_mesh(&self.whole, local);
            return signed_from_projection(pose, local, projection.point, solid && projection.is_inside, face_normal);
        }
        self.signed_point_shells(pose, local)
    }

    /// The signed distance of a solid of several shells, which may overlap or nest.
    ///
    /// Inside is decided by the winding number, summed shell by shell: each shell is closed and
    /// consistently oriented, so its nearest face tells whether it encloses the point, and the
    /// point is inside the solid when the enclosing shells add up to >= 1 (a point inside either
    /// of two overlapping shells has winding 1 or 2; inside a cavity of a block, 1 - 1 = 0). This
    /// costs one nearest-face query for the whole mesh and one per shell whose box holds the
    /// point (and per cavity nearer than the nearest so far), against one with the nearest-face
    /// rule, which is wrong here; an exact winding number over every face would cost a solid angle per face.
    ///
    /// Outside, the value is the distance to the nearest face: exact, since the solid's
    /// boundary is made of faces. Inside, it is minus the depth in the deepest outward shell that
    /// encloses the point, capped by the distance to any inward one (a cavity): exact for shells
    /// that overlap, nest or hold cavities as assemblies do, never positive, and 1-Lipschitz
    /// like a true signed distance (each term is, and the shells that enter the maximum change
    /// where their own depth is zero). It is not the depth to the union's boundary when that
    /// boundary is nearer through a shell the deepest one does not see; the sign is always right.
    fn signed_point_shells(&self, pose: &Pose, local: Vector) -> (Real, Vector3<Real>) {
        let mut winding = 0;
        // (distance, surface point, face normal) of the nearest face (of the whole mesh: one
        // query), of the deepest enclosing outward shell and of the nearest inward shell.
        let (projection, face_normal) = project_on_mesh(&self.whole, local);
        let nearest = ((local - projection.point).length(), projection.point, face_normal);
        let mut deepest: Option<(Real, Vector, Option<Vector>)> = None;
        let mut cavity: Option<(Real, Vector, Option<Vector>)> = None;
        for (mesh, shell_winding) in &self.shells {
            let box_distance = mesh.local_aabb().distance_to_local_point(local, true);
            // A shell whose box does not hold the point does not enclose it; only an inward one
            // nearer than the nearest cavity so far still matters, for the cap.
            if box_distance > 0.0 && (*shell_winding >= 0 || cavity.is_some_and(|c| box_distance >= c.0)) {
                continue;
            }
            let (projection, face_normal) = project_on_mesh(mesh, local);
            let distance = (local - projection.point).length();
            let found = Some((distance, projection.point, face_normal));
            if *shell_winding < 0 && cavity.is_none_or(|c| distance < c.0) {
                cavity = found;
            }
            if projection.is_inside {
                winding += shell_winding;
                if *shell_winding > 0 && deepest.is_none_or(|d| distance > d.0) {
                    deepest = found;
                }
            }
        }
        let inside = if winding >= 1 {
            match (deepest, cavity) {
                (Some(d), Some(c)) if c.0 < d.0 => Some(c),
                (d, _) => d,
            }
        } else {
            None
        };
        match inside {
            Some((_, surface, face_normal)) => signed_from_projection(pose, local, surface, true, face_normal),
            None => signed_from_projection(pose, local, nearest.1, false, nearest.2),
        }
    }
}

/// parry's projection of a point (mesh frame) on a mesh, and the normal of the face it lands on.
fn project_on_mesh(mesh: &ParryTriMesh, local: Vector) -> (parry3d_f64::query::PointProjection, Option<Vector>) {
    let (projection, (face, _)) = mesh.project_local_point_and_get_location(local, false);
    let face_normal = mesh.triangle(face.min(mesh.indices().len().saturating_sub(1) as u32)).normal();
    (projection, face_normal)
}

/// The parameters in [0, 1] at which the segment `a -> b` (mesh frame) crosses a face of
/// `mesh`, in any order: the first `MESH_CROSSINGS` found in `out`, and how many there are.
fn crossings(mesh: &ParryTriMesh, a: Vector, b: Vector, out: &mut [Real; MESH_CROSSINGS]) -> usize {
    let ray = Ray::new(a, b - a);
    let mut count = 0;
    // A box touched by the segment only at rounding distance still counts.
    let slack = 1e-9 * (1.0 + a.abs().max(b.abs()).max_element());
    let leaves = mesh.bvh().leaves(|node| node.aabb().loosened(slack).cast_local_ray(&ray, 1.0, true).is_some());
    for face in leaves {
        let [p, q, r] = mesh.indices()[face as usize].map(|v| mesh.vertices()[v as usize]);
        if let Some((hit, _)) = local_ray_intersection_with_triangle(p, q, r, &ray)
            && hit.time_of_impact <= 1.0
        {
            if count < MESH_CROSSINGS {
                out[count] = hit.time_of_impact.max(0.0);
            }
            count += 1;
        }
    }
    count
}

/// Proximity of the capsule (`a -> b`, `link_radius`) to a mesh at `pose`.
///
/// Apart from the mesh (and, for a solid one, outside it): parry's closest points, exact.
/// Otherwise the clearance is the signed distance of the link's deepest axis point to the
/// surface, minus the radius: its minimum over the segment, searched from knots at
/// `MESH_SAMPLES` even steps and at every point where the axis crosses a face (found exactly
/// through parry's tree of face boxes), then refined by a line search on the slope on both sides
/// of every local minimum of the knots. A crossing is on the surface, so a link whose axis
/// crosses a face is never reported above `-link_radius`, however thin the part it crosses
/// (a plate between two samples), and the inside between two crossings is searched as well.
pub(crate) fn mesh_proximity(
    a: &Point3<Real>,
    b: &Point3<Real>,
    link_radius: Real,
    mesh: &MeshGeometry,
    pose: &Pose,
    solid: bool,
) -> Proximity {
    let signed = |p: &Point3<Real>| mesh.signed_point(pose, p, solid);
    let segment = Segment::new(to_parry(&a.coords), to_parry(&b.coords));
    let apart = query::closest_points(&Pose::IDENTITY, &segment, pose, &mesh.whole, Real::MAX);
    if let Ok(ClosestPoints::WithinMargin(on_link, on_mesh)) = apart {
        let inside = solid && signed(a).0 < 0.0;
        let offset = on_link - on_mesh;
        if let (false, Some(normal)) = (inside, unit(offset)) {
            let t = parameter(a, b, &from_parry(on_link));
            return Proximity { clearance: offset.length() - link_radius, t, point: a + (b - a) * t, normal };
        }
    }
    let (local_a, local_b) = (pose.inverse_transform_point(segment.a), pose.inverse_transform_point(segment.b));
    let mut crossed = [0.0; MESH_CROSSINGS];
    let found = crossings(&mesh.whole, local_a, local_b, &mut crossed).min(MESH_CROSSINGS);
    let crossed = &mut crossed[..found];
    crossed.sort_unstable_by(Real::total_cmp);
    // The knots in order: samples and crossings merged; at a crossing the axis is on the surface.
    let step = 1.0 / (MESH_SAMPLES - 1) as Real;
    let mut knots = [(0.0, 0.0, Vector3::z()); MESH_SAMPLES + MESH_CROSSINGS];
    let (mut sample, mut next_crossing) = (0, 0);
    for knot in knots.iter_mut().take(MESH_SAMPLES + found) {
        let sample_t = sample as Real * step;
        let (t, on_surface) = match crossed.get(next_crossing) {
            Some(&c) if sample >= MESH_SAMPLES || c < sample_t => {
                next_crossing += 1;
                (c, true)
            }
            _ => {
                sample += 1;
                (sample_t, false)
            }
        };
        let (value, normal) = signed(&(a + (b - a) * t));
        *knot = (t, if on_surface { value.min(0.0) } else { value }, normal);
    }
    let knots = &knots[..MESH_SAMPLES + found];
    let mut best = knots.iter().fold(knots[0], |best, k| if k.1 < best.1 { *k } else { best });
    // Refine every local minimum (the first knot of a flat run), each side separately: the
    // distance need not be convex across a knot.
    for i in 0..knots.len() {
        let lower_than_before = i == 0 || knots[i].1 < knots[i - 1].1;
        let not_above_after = i + 1 == knots.len() || knots[i].1 <= knots[i + 1].1;
        if !(lower_than_before && not_above_after) {
            continue;
        }
        let t = knots[i].0;
        let before = if i == 0 { t } else { knots[i - 1].0 };
        let after = if i + 1 == knots.len() { t } else { knots[i + 1].0 };
        for (lo, hi) in [(before, t), (t, after)] {
            let (t, (value, normal)) = line_minimum(a, b, lo, hi, &signed);
            if value < best.1 {
                best = (t, value, normal);
            }
        }
    }
    // What the knots and line searches may have missed: the signed distance is 1-Lipschitz in
    // the point, so between knots (t0, f0) and (t1, f1) it stays above
    // (f0 + f1 - |b - a| (t1 - t0)) / 2. Bisect, lowest bound first, every piece whose bound is
    // below the best by more than the tolerance (Piyavskii's rule), up to a cap.
    let length = (b - a).norm();
    let lower_bound = |piece: &(Real, Real, Real, Real)| 0.5 * (piece.1 + piece.3 - length * (piece.2 - piece.0));
    let mut pieces = [(0.0, 0.0, 0.0, 0.0); MESH_SAMPLES + MESH_CROSSINGS + MESH_BISECTIONS];
    let mut open = 0;
    for pair in knots.windows(2) {
        pieces[open] = (pair[0].0, pair[0].1, pair[1].0, pair[1].1);
        open += 1;
    }
    for _ in 0..MESH_BISECTIONS {
        let lowest = (0..open).min_by(|&i, &j| lower_bound(&pieces[i]).total_cmp(&lower_bound(&pieces[j])));
        let Some(k) = lowest.filter(|&k| lower_bound(&pieces[k]) < best.1 - MESH_DEPTH_TOLERANCE) else {
            break;
        };
        let (t0, f0, t1, f1) = pieces[k];
        let t = 0.5 * (t0 + t1);
        let (value, normal) = signed(&(a + (b - a) * t));
        if value < best.1 {
            best = (t, value, normal);
        }
        pieces[k] = (t0, f0, t, value);
        pieces[open] = (t, value, t1, f1);
        open += 1;
    }
    let (t, distance, normal) = best;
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
