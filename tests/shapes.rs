//! Every obstacle shape against parry3d-f64 (clearance, witness, normal), its gradient against
//! central differences, the culling bound against the truth, link-link capsules, scenes, files
//! and every kind of bad input.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use std::path::PathBuf;

use common::Rng;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::query::details::closest_points_segment_segment_with_locations;
use parry3d_f64::query::{self, PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::{
    Capsule as PCapsule, ConvexPolyhedron, Cuboid as PCuboid, Cylinder as PCylinder, Segment, Shape as PShape,
    TriMesh as PTriMesh, TriMeshFlags,
};
use rnnik::collision::{
    Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, Obstacle, Scene, Shape, Sphere, TriMesh, capsule_capsule,
    closest_points_segment_segment,
};
use rnnik::{InputError, Real};

const CONFIGURATIONS: usize = 1000;

fn glam(v: &Vector3<Real>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn glam_pose(iso: &Isometry3<Real>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(glam(&iso.translation.vector), Rot3::from_xyzw(q.i, q.j, q.k, q.w))
}

fn random_point(rng: &mut Rng, half: Real) -> Point3<Real> {
    Point3::new(rng.range(-half, half), rng.range(-half, half), rng.range(-half, half))
}

/// A link for case `case`: every other one starting within 0.15 m of `center` (so that many
/// overlap the shape), the rest anywhere in a 1.4 m cube; a third of them of radius 0.
fn random_link(rng: &mut Rng, case: usize, center: &Point3<Real>) -> (Point3<Real>, Point3<Real>, Real) {
    let a = if case % 2 == 0 { center + random_point(rng, 0.15).coords } else { random_point(rng, 0.7) };
    let b = random_point(rng, 0.7);
    let r = if case % 3 == 0 { 0.0 } else { rng.range(0.0, 0.05) };
    (a, b, r)
}

fn random_pose(rng: &mut Rng) -> Isometry3<Real> {
    let axis = random_point(rng, 1.0).coords;
    let rotation = UnitQuaternion::from_scaled_axis(axis * 3.0);
    Isometry3::from_parts(Translation3::from(random_point(rng, 0.1).coords), rotation)
}

/// Parry's signed clearance of the capsule to `shape` at `pose`, with the witness on the link's
/// axis and the direction that increases the clearance.
fn parry_contact(
    a: &Point3<Real>,
    b: &Point3<Real>,
    r: Real,
    shape: &dyn PShape,
    pose: &Pose,
) -> (Real, Point3<Real>, Vector3<Real>) {
    let capsule = PCapsule::new(glam(&a.coords), glam(&b.coords), r);
    let contact = query::contact(&Pose::IDENTITY, &capsule, pose, shape, 1e3).unwrap().unwrap();
    if contact.dist > 0.0 {
        let gap = query::distance(&Pose::IDENTITY, &capsule, pose, shape).unwrap().distance;
        assert!((gap - contact.dist).abs() < 1e-5, "parry's distance {gap} and contact {} disagree", contact.dist);
    }
    let n = contact.normal1;
    let axis = contact.point1 - n * r;
    (contact.dist, Point3::new(axis.x, axis.y, axis.z), -Vector3::new(n.x, n.y, n.z))
}

/// Checks `d clearance / d a = (1 - t) n`, `d clearance / d b = t n` by central differences;
/// returns the largest deviation.
fn gradient_error(obstacle: &Obstacle, a: &Point3<Real>, b: &Point3<Real>, r: Real) -> Real {
    let p = obstacle.proximity(a, b, r);
    let h = 1e-6;
    let mut worst: Real = 0.0;
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = h;
        let da =
            (obstacle.proximity(&(a + e), b, r).clearance - obstacle.proximity(&(a - e), b, r).clearance) / (2.0 * h);
        let db =
            (obstacle.proximity(a, &(b + e), r).clearance - obstacle.proximity(a, &(b - e), r).clearance) / (2.0 * h);
        worst = worst.max((da - (1.0 - p.t) * p.normal[k]).abs()).max((db - p.t * p.normal[k]).abs());
    }
    worst
}

#[derive(Default, Debug)]
struct Tally {
    separated: usize,
    penetrating: usize,
    worst_clearance: Real,
    worst_point: Real,
    worst_normal: Real,
    gradient_failures: usize,
    worst_gradient: Real,
}

/// Random capsules around `obstacle` (half near its centre), each checked against parry's
/// signed clearance, witness and normal, and by central differences.
fn check_against_parry(seed: u64, obstacle: &Obstacle, reference: &dyn PShape, pose: &Pose) -> Tally {
    let mut rng = Rng::new(seed);
    let mut tally = Tally::default();
    let (center, _) = obstacle.bounding_sphere();
    for case in 0..CONFIGURATIONS {
        let (a, b, r) = random_link(&mut rng, case, &center);
        let ours = obstacle.proximity(&a, &b, r);
        let (clearance, point, normal) = parry_contact(&a, &b, r, reference, pose);
        if clearance > 0.0 {
            tally.separated += 1
        } else {
            tally.penetrating += 1
        }
        tally.worst_clearance = tally.worst_clearance.max((ours.clearance - clearance).abs());
        tally.worst_point = tally.worst_point.max((ours.point - point).norm());
        tally.worst_normal = tally.worst_normal.max((ours.normal - normal).norm());
        assert!((ours.point - (a + (b - a) * ours.t)).norm() < 1e-12, "point is not at t on the segment");
        let g = gradient_error(obstacle, &a, &b, r);
        tally.worst_gradient = tally.worst_gradient.max(g);
        if g > 1e-5 {
            tally.gradient_failures += 1;
        }
    }
    tally
}

/// Tolerances against parry: clearance, witness point (m) and normal. parry's GJK/EPA stop at
/// their own tolerance (about 1e-8 m on polytopes, 1e-6 m on the curved cylinder), and the
/// witness on a link is only as sharp as the distance is flat along it.
fn assert_tally(name: &str, tally: &Tally, tolerances: (Real, Real, Real), max_gradient_failures: usize) {
    println!("{name}: {tally:?}");
    let (clearance, point, normal) = tolerances;
    assert!(tally.separated >= 200 && tally.penetrating >= 200, "{name}: too few of one kind: {tally:?}");
    assert!(tally.worst_clearance < clearance, "{name}: clearance off parry by {}", tally.worst_clearance);
    assert!(tally.worst_point < point, "{name}: witness off parry by {}", tally.worst_point);
    assert!(tally.worst_normal < normal, "{name}: normal off parry by {}", tally.worst_normal);
    assert!(
        tally.gradient_failures <= max_gradient_failures,
        "{name}: {} configurations where the gradient misses central differences",
        tally.gradient_failures
    );
}

#[test]
fn sphere_and_capsule_closed_forms_match_parry() {
    let sphere = Obstacle::from(Sphere::new([0.05, -0.02, 0.03], 0.2));
    let reference = parry3d_f64::shape::Ball::new(0.2);
    let tally = check_against_parry(1, &sphere, &reference, &Pose::translation(0.05, -0.02, 0.03));
    assert_tally("sphere", &tally, (1e-12, 1e-12, 1e-12), 0);

    // parry's capsule-capsule contact goes through GJK/EPA (about 1e-5 m); its closed-form
    // segment-segment closest points are the exact reference.
    let (c0, c1) = (Point3::new(-0.2, 0.05, 0.0), Point3::new(0.15, -0.1, 0.1));
    let capsule = Obstacle::from(Capsule { a: c0, b: c1, radius: 0.12 });
    let axis = Segment::new(glam(&c0.coords), glam(&c1.coords));
    let mut rng = Rng::new(2);
    let (mut worst, mut penetrating) = (0.0_f64, 0);
    for case in 0..CONFIGURATIONS {
        let a = if case % 2 == 0 { random_point(&mut rng, 0.2) } else { random_point(&mut rng, 0.7) };
        let b = random_point(&mut rng, 0.7);
        let r = rng.range(0.0, 0.05);
        let ours = capsule.proximity(&a, &b, r);
        let link = Segment::new(glam(&a.coords), glam(&b.coords));
        let (la, lb) = closest_points_segment_segment_with_locations(&Pose::IDENTITY, &link, &axis);
        let (pa, pb) = (link.point_at(&la), axis.point_at(&lb));
        let clearance = (pa - pb).length() - 0.12 - r;
        if clearance < 0.0 {
            penetrating += 1;
        }
        worst = worst.max((ours.clearance - clearance).abs()).max((ours.point - Point3::new(pa.x, pa.y, pa.z)).norm());
        assert!(gradient_error(&capsule, &a, &b, r) < 1e-6, "case {case}");
    }
    println!("capsule: worst {worst:e}, {penetrating} penetrating");
    assert!(worst < 1e-12 && penetrating > 200 && penetrating < 800, "capsule: off parry by {worst}");
}

#[test]
fn box_matches_parry_and_central_differences() {
    let mut rng = Rng::new(3);
    let pose = random_pose(&mut rng);
    let obstacle = Obstacle::from(Cuboid::new([0.25, 0.15, 0.1], pose));
    let reference = PCuboid::new(Vector::new(0.25, 0.15, 0.1));
    let tally = check_against_parry(4, &obstacle, &reference, &glam_pose(&pose));
    // Penetration depth switches face where two are equally deep: a handful of kinks.
    assert_tally("box", &tally, (1e-7, 1e-4, 1e-3), 10);
}

#[test]
fn cylinder_matches_parry_and_central_differences() {
    let mut rng = Rng::new(5);
    let pose = random_pose(&mut rng);
    let obstacle = Obstacle::from(Cylinder::new(0.15, 0.25, pose));
    // parry's cylinder lies along its y: turn y onto the pose's z.
    let turned = glam_pose(&(pose * Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)));
    let reference = PCylinder::new(0.25, 0.15);
    let (mut separated, mut penetrating, mut worst_apart, mut worst_inside, mut failures) = (0, 0, 0.0_f64, 0.0_f64, 0);
    for case in 0..CONFIGURATIONS {
        let (a, b, r) = random_link(&mut rng, case, &Point3::from(pose.translation.vector));
        let ours = obstacle.proximity(&a, &b, r);
        let capsule = PCapsule::new(glam(&a.coords), glam(&b.coords), 0.0);
        let gap = query::distance(&Pose::IDENTITY, &capsule, &turned, &reference).unwrap().distance;
        if gap > 0.0 {
            separated += 1;
            // Apart, the clearance is smooth: its gradient must match. (Inside, the deepest
            // point often sits where the nearest face switches, a kink of the point distance,
            // so only a subgradient exists there.)
            if gradient_error(&obstacle, &a, &b, r) > 1e-5 {
                failures += 1;
            }
            // parry's GJK stops at a relative 1e-7; ours is exact to rounding.
            worst_apart = worst_apart.max((ours.clearance - (gap - r)).abs());
        } else {
            penetrating += 1;
            let dense = (0..=4000)
                .map(|i| {
                    let p = a + (b - a) * (i as Real / 4000.0);
                    let proj = reference.project_point(&turned, glam(&p.coords), false);
                    let d = (proj.point - glam(&p.coords)).length();
                    if proj.is_inside { -d } else { d }
                })
                .fold(Real::INFINITY, Real::min);
            // Both minimise the same convex function; the dense grid can only be higher.
            worst_inside = worst_inside.max(ours.clearance - (dense - r)).max((dense - r) - ours.clearance - 1e-4);
        }
    }
    println!(
        "cylinder: {separated} separated, {penetrating} penetrating, apart {worst_apart:e}, inside {worst_inside:e}, gradient failures {failures}"
    );
    assert!(separated >= 200 && penetrating >= 200);
    assert!(worst_apart < 1e-5, "apart: off parry's GJK distance by {worst_apart}");
    assert!(worst_inside < 1e-12, "inside: above the dense sampling by {worst_inside}");
    assert!(failures <= 10, "{failures} configurations where the gradient misses central differences");
}

#[test]
fn cylinder_axis_is_the_pose_z() {
    let lifted = Isometry3::translation(0.0, 0.0, 1.0);
    let cylinder = Obstacle::from(Cylinder::new(0.1, 0.5, lifted));
    let clearance = |p: [Real; 3]| {
        let p = Point3::from(p);
        cylinder.proximity(&p, &p, 0.0).clearance
    };
    // Along z the cylinder ends at 1 +- 0.5; sideways at radius 0.1.
    assert!((clearance([0.0, 0.0, 1.6]) - 0.1).abs() < 1e-7, "{}", clearance([0.0, 0.0, 1.6]));
    assert!((clearance([0.0, 0.0, 0.3]) - 0.2).abs() < 1e-7);
    assert!((clearance([0.0, 0.3, 1.0]) - 0.2).abs() < 1e-7);
    assert!((clearance([0.3, 0.0, 1.4]) - 0.2).abs() < 1e-7);
    assert!((clearance([0.0, 0.0, 1.0]) + 0.1).abs() < 1e-7, "centre: depth = radius");
    // Tilted a quarter turn about x, the axis becomes -y.
    let tilted = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
    let cylinder = Obstacle::from(Cylinder::new(0.1, 0.5, tilted));
    let p = Point3::new(0.0, -0.7, 0.0);
    assert!((cylinder.proximity(&p, &p, 0.0).clearance - 0.2).abs() < 1e-7);
}

/// A closed, non-convex, star-like blob: a UV sphere whose radius varies with direction.
fn blob(center: [Real; 3], radius: Real) -> (Vec<Point3<Real>>, Vec<[u32; 3]>) {
    let (n_lat, n_lon) = (14_u32, 28_u32);
    let r = |theta: Real, phi: Real| radius * (1.0 + 0.35 * (3.0 * phi).sin() * theta.sin().powi(2));
    let mut vertices = vec![Point3::new(center[0], center[1], center[2] + radius)];
    for i in 1..n_lat {
        let theta = std::f64::consts::PI * i as Real / n_lat as Real;
        for j in 0..n_lon {
            let phi = 2.0 * std::f64::consts::PI * j as Real / n_lon as Real;
            let rr = r(theta, phi);
            vertices.push(Point3::new(
                center[0] + rr * theta.sin() * phi.cos(),
                center[1] + rr * theta.sin() * phi.sin(),
                center[2] + rr * theta.cos(),
            ));
        }
    }
    vertices.push(Point3::new(center[0], center[1], center[2] - radius));
    let south = vertices.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * n_lon + (j % n_lon);
    let mut faces = Vec::new();
    for j in 0..n_lon {
        faces.push([0, ring(1, j), ring(1, j + 1)]);
        faces.push([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)]);
    }
    for i in 1..n_lat - 1 {
        for j in 0..n_lon {
            faces.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            faces.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    (vertices, faces)
}

fn parry_mesh(vertices: &[Point3<Real>], faces: &[[u32; 3]]) -> PTriMesh {
    let vertices = vertices.iter().map(|p| glam(&p.coords)).collect();
    PTriMesh::with_flags(vertices, faces.to_vec(), TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES)
        .unwrap()
}

/// The deepest signed point distance along the segment, by dense sampling of parry's projection.
fn dense_signed_minimum(mesh: &PTriMesh, pose: &Pose, a: &Point3<Real>, b: &Point3<Real>) -> Real {
    (0..=4000)
        .map(|i| {
            let p = a + (b - a) * (i as Real / 4000.0);
            let local = pose.inverse_transform_point(glam(&p.coords));
            let (proj, _) = mesh.project_local_point_and_get_location(local, false);
            let d = (local - proj.point).length();
            if proj.is_inside { -d } else { d }
        })
        .fold(Real::INFINITY, Real::min)
}

#[test]
fn solid_mesh_matches_parry_outside_and_dense_sampling_inside() {
    let mut rng = Rng::new(7);
    let (vertices, faces) = blob([0.0, 0.0, 0.0], 0.25);
    let pose = random_pose(&mut rng);
    let obstacle = Obstacle::from(TriMesh::new(vertices.clone(), faces.clone(), pose, true));
    obstacle.validate(0).unwrap();
    let reference = parry_mesh(&vertices, &faces);
    let ppose = glam_pose(&pose);
    let (mut separated, mut penetrating, mut worst_outside, mut worst_inside, mut failures) =
        (0, 0, 0.0_f64, 0.0_f64, 0);
    for case in 0..CONFIGURATIONS {
        let (a, b, r) = random_link(&mut rng, case, &Point3::from(pose.translation.vector));
        let ours = obstacle.proximity(&a, &b, r);
        let capsule = PCapsule::new(glam(&a.coords), glam(&b.coords), 0.0);
        let gap = query::distance(&Pose::IDENTITY, &capsule, &ppose, &reference).unwrap().distance;
        let inside = reference.contains_point(&ppose, glam(&a.coords));
        if gap > 0.0 && !inside {
            separated += 1;
            worst_outside = worst_outside.max((ours.clearance - (gap - r)).abs());
            if gradient_error(&obstacle, &a, &b, r) > 1e-5 {
                failures += 1;
            }
        } else {
            penetrating += 1;
            let dense = dense_signed_minimum(&reference, &ppose, &a, &b) - r;
            assert!(ours.clearance < 0.0 || gap == 0.0, "case {case}: inside yet clearance {}", ours.clearance);
            // Ours is a minimum over points of the segment too: never above the dense sampling
            // by more than its refinement tolerance, and never far below.
            worst_inside = worst_inside.max(ours.clearance - dense).max(dense - ours.clearance - 1e-3);
        }
    }
    println!(
        "mesh: {separated} separated, {penetrating} penetrating, outside {worst_outside:e}, inside {worst_inside:e}, gradient failures {failures}"
    );
    assert!(separated >= 200 && penetrating >= 200);
    assert!(worst_outside < 1e-9, "outside: off parry by {worst_outside}");
    assert!(worst_inside < 5e-5, "inside: off the dense sampling by {worst_inside}");
    assert!(failures <= 10, "{failures} gradient failures outside the mesh");
}

#[test]
fn open_mesh_gives_the_distance_to_its_surface() {
    // A square sheet of two triangles at z = 0.
    let vertices = vec![
        Point3::new(-0.5, -0.5, 0.0),
        Point3::new(0.5, -0.5, 0.0),
        Point3::new(0.5, 0.5, 0.0),
        Point3::new(-0.5, 0.5, 0.0),
    ];
    let faces = vec![[0, 1, 2], [0, 2, 3]];
    let closed = Obstacle::from(TriMesh::new(vertices.clone(), faces.clone(), Isometry3::identity(), true));
    let err = closed.validate(4).unwrap_err();
    assert!(matches!(&err, InputError::InvalidShape { index: Some(4), field, .. } if field == "faces"), "{err}");
    let sheet = Obstacle::from(TriMesh::new(vertices, faces, Isometry3::identity(), false));
    sheet.validate(0).unwrap();
    let (a, b) = (Point3::new(0.1, 0.2, 0.3), Point3::new(0.2, -0.1, 0.5));
    let p = sheet.proximity(&a, &b, 0.05);
    assert!((p.clearance - 0.25).abs() < 1e-12 && p.t == 0.0 && (p.normal - Vector3::z()).norm() < 1e-12, "{p:?}");
    // Below the sheet the clearance is positive too, the normal pointing down.
    let (a, b) = (Point3::new(0.1, 0.2, -0.3), Point3::new(0.2, -0.1, -0.2));
    let p = sheet.proximity(&a, &b, 0.0);
    assert!((p.clearance - 0.2).abs() < 1e-12 && p.t == 1.0 && (p.normal + Vector3::z()).norm() < 1e-12, "{p:?}");
    // Crossing it: touching, the witness at the crossing.
    let (a, b) = (Point3::new(0.1, 0.1, -0.2), Point3::new(0.1, 0.1, 0.6));
    let p = sheet.proximity(&a, &b, 0.02);
    assert!((p.clearance + 0.02).abs() < 1e-9 && (p.t - 0.25).abs() < 1e-6, "{p:?}");
}

#[test]
fn convex_hull_matches_parry_and_central_differences() {
    let mut rng = Rng::new(9);
    let points: Vec<Point3<Real>> = (0..20).map(|_| random_point(&mut rng, 0.25)).collect();
    let pose = random_pose(&mut rng);
    let obstacle = Obstacle::from(ConvexHull::new(points.clone(), pose));
    obstacle.validate(0).unwrap();
    let glam_points: Vec<Vector> = points.iter().map(|p| glam(&p.coords)).collect();
    let reference = ConvexPolyhedron::from_convex_hull(&glam_points).unwrap();
    let tally = check_against_parry(10, &obstacle, &reference, &glam_pose(&pose));
    assert_tally("convex hull", &tally, (1e-7, 1e-4, 1e-3), 10);
}

#[test]
fn half_space_is_exact() {
    let floor = Obstacle::from(HalfSpace::new([0.0, 0.0, -0.1], [0.0, 0.0, 2.0]));
    let Shape::HalfSpace(h) = floor.shape() else { panic!("a half-space") };
    assert_eq!(h.normal, Vector3::z(), "the normal is normalised");
    let p = floor.proximity(&Point3::new(0.3, 0.0, 0.5), &Point3::new(0.0, 0.2, -0.3), 0.05);
    assert!((p.clearance - (-0.2 - 0.05)).abs() < 1e-15 && p.t == 1.0 && p.normal == Vector3::z(), "{p:?}");
    let mut rng = Rng::new(11);
    let tilted = Obstacle::from(HalfSpace::new([0.1, 0.0, 0.0], [1.0, -2.0, 0.5]));
    // parry's capsule-half-space contact disagrees with its own distance on posed half-spaces,
    // so the reference is its point projection: the lower end point, exactly.
    let reference = parry3d_f64::shape::HalfSpace::new(Vector::new(1.0, -2.0, 0.5).normalize());
    let pose = Pose::translation(0.1, 0.0, 0.0);
    let signed = |p: &Point3<Real>| {
        let projection = reference.project_point(&pose, glam(&p.coords), false);
        let d = (projection.point - glam(&p.coords)).length();
        if projection.is_inside { -d } else { d }
    };
    let mut worst: Real = 0.0;
    for _ in 0..CONFIGURATIONS {
        let (a, b) = (random_point(&mut rng, 0.7), random_point(&mut rng, 0.7));
        let ours = tilted.proximity(&a, &b, 0.02);
        let (sa, sb) = (signed(&a), signed(&b));
        let (clearance, point) = if sb < sa { (sb, b) } else { (sa, a) };
        worst = worst.max((ours.clearance - (clearance - 0.02)).abs()).max((ours.point - point).norm());
        assert!(gradient_error(&tilted, &a, &b, 0.02) < 1e-7);
    }
    assert!(worst < 1e-9, "half-space off parry by {worst}");
}

#[test]
fn capsule_capsule_matches_parry_and_closed_forms() {
    let mut rng = Rng::new(13);
    let (mut worst, mut overlapping) = (0.0_f64, 0);
    for case in 0..CONFIGURATIONS {
        let a0 = random_point(&mut rng, 0.5);
        let a1 = if case % 10 == 0 { a0 } else { random_point(&mut rng, 0.5) };
        let b0 = random_point(&mut rng, 0.5);
        let b1 = match case % 10 {
            1 => b0 + (a1 - a0) * 0.7, // parallel
            2 => b0,
            _ => random_point(&mut rng, 0.5),
        };
        let (ra, rb) = (rng.range(0.0, 0.1), rng.range(0.0, 0.1));
        let p = capsule_capsule(&a0, &a1, ra, &b0, &b1, rb);
        let sa = Segment::new(glam(&a0.coords), glam(&a1.coords));
        let sb = Segment::new(glam(&b0.coords), glam(&b1.coords));
        let (la, lb) = closest_points_segment_segment_with_locations(&Pose::IDENTITY, &sa, &sb);
        let reference = (sa.point_at(&la) - sb.point_at(&lb)).length() - ra - rb;
        if reference < 0.0 {
            overlapping += 1;
        }
        worst = worst.max((p.clearance - reference).abs());
        // And parry's GJK/EPA contact of the capsules, to its own accuracy.
        let ca = PCapsule::new(glam(&a0.coords), glam(&a1.coords), ra);
        let cb = PCapsule::new(glam(&b0.coords), glam(&b1.coords), rb);
        let contact = query::contact(&Pose::IDENTITY, &ca, &Pose::IDENTITY, &cb, 1e3).unwrap().unwrap();
        assert!(
            (p.clearance - contact.dist).abs() < 1e-4,
            "case {case}: {} vs parry contact {}",
            p.clearance,
            contact.dist
        );
        assert!((p.normal.norm() - 1.0).abs() < 1e-12);
        assert!(
            (p.point_a - (a0 + (a1 - a0) * p.t_a)).norm() < 1e-12
                && (p.point_b - (b0 + (b1 - b0) * p.t_b)).norm() < 1e-12
        );
        let gap = p.point_a - p.point_b;
        if gap.norm() > 1e-9 {
            assert!((gap.normalize() - p.normal).norm() < 1e-9, "the normal points from b to a");
        }
    }
    println!("capsule-capsule: worst {worst:e}, {overlapping} overlapping");
    assert!(worst < 1e-9 && overlapping > 50);

    let o = Point3::origin();
    let x = |v: Real| Point3::new(v, 0.0, 0.0);
    // Skew, perpendicular: the common perpendicular is z.
    let p = capsule_capsule(&x(-1.0), &x(1.0), 0.1, &Point3::new(0.3, -1.0, 0.5), &Point3::new(0.3, 1.0, 0.5), 0.05);
    assert!((p.clearance - 0.35).abs() < 1e-15 && (p.t_a - 0.65).abs() < 1e-15 && (p.t_b - 0.5).abs() < 1e-15);
    assert!((p.normal + Vector3::z()).norm() < 1e-15);
    // Parallel and overlapping over x in [0.5, 1]: the witness is the middle of the overlap.
    let p = capsule_capsule(&o, &x(1.0), 0.0, &Point3::new(0.5, 0.2, 0.0), &Point3::new(2.5, 0.2, 0.0), 0.0);
    assert!((p.clearance - 0.2).abs() < 1e-15 && (p.point_a.x - 0.75).abs() < 1e-12, "{p:?}");
    // Parallel, apart along the axis: end to end.
    let p = capsule_capsule(&o, &x(1.0), 0.0, &x(1.5), &x(3.0), 0.0);
    assert!((p.clearance - 0.5).abs() < 1e-15 && p.t_a == 1.0 && p.t_b == 0.0);
    // Two points, and a point against a segment.
    let p = capsule_capsule(&o, &o, 0.1, &Point3::new(0.0, 0.3, 0.4), &Point3::new(0.0, 0.3, 0.4), 0.1);
    assert!((p.clearance - 0.3).abs() < 1e-15);
    assert_eq!(
        closest_points_segment_segment(&Point3::new(0.25, 1.0, 0.0), &Point3::new(0.25, 1.0, 0.0), &o, &x(1.0)),
        (0.0, 0.25)
    );
    // Crossing axes: the normal is the common perpendicular, the clearance minus both radii.
    let p = capsule_capsule(&x(-1.0), &x(1.0), 0.1, &Point3::new(0.0, -1.0, 0.0), &Point3::new(0.0, 1.0, 0.0), 0.2);
    assert!((p.clearance + 0.3).abs() < 1e-15 && (p.normal.z.abs() - 1.0).abs() < 1e-15);
}

fn every_shape(rng: &mut Rng) -> Vec<Obstacle> {
    let (vertices, faces) = blob([0.1, 0.0, 0.2], 0.2);
    let hull: Vec<Point3<Real>> = (0..12).map(|_| random_point(rng, 0.2)).collect();
    vec![
        Obstacle::from(Sphere::new([0.2, 0.1, 0.0], 0.15)).with_name("ball"),
        Capsule::new([-0.2, 0.0, 0.1], [0.1, 0.2, 0.3], 0.05).into(),
        Obstacle::from(HalfSpace::new([0.0, 0.0, -0.4], [0.1, 0.0, 1.0])).with_name("floor"),
        Obstacle::from(Cuboid::new([0.3, 0.2, 0.02], random_pose(rng))).with_name("table"),
        Cylinder::new(0.05, 0.4, random_pose(rng)).into(),
        Obstacle::from(ConvexHull::new(hull, random_pose(rng))).with_name("rock"),
        Obstacle::from(TriMesh::new(vertices, faces, random_pose(rng), true)).with_name("blob"),
    ]
}

#[test]
fn lower_bound_never_exceeds_the_clearance() {
    let mut rng = Rng::new(17);
    for obstacle in every_shape(&mut rng) {
        let mut tight: Real = Real::INFINITY;
        for _ in 0..CONFIGURATIONS {
            let (a, b) = (random_point(&mut rng, 1.2), random_point(&mut rng, 1.2));
            let r = rng.range(0.0, 0.05);
            let bound = obstacle.clearance_lower_bound(&a, &b, r);
            let clearance = obstacle.proximity(&a, &b, r).clearance;
            assert!(bound <= clearance, "{}: bound {bound} above clearance {clearance}", obstacle.kind());
            tight = tight.min(clearance - bound);
        }
        println!("{}: tightest gap {tight:e}", obstacle.kind());
    }
    let floor = Obstacle::from(HalfSpace::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]));
    let (a, b) = (Point3::new(0.0, 0.0, 0.3), Point3::new(1.0, 0.0, 0.2));
    assert_eq!(
        floor.clearance_lower_bound(&a, &b, 0.0),
        floor.proximity(&a, &b, 0.0).clearance,
        "exact for a half-space"
    );
}

#[test]
fn scene_json_and_bytes_round_trip() {
    let mut rng = Rng::new(19);
    let scene = Scene::new(every_shape(&mut rng)).unwrap();
    let text = scene.to_json();
    let back = Scene::from_json(&text, &PathBuf::from(".")).unwrap();
    for (i, (x, y)) in back.obstacles.iter().zip(&scene.obstacles).enumerate() {
        assert!(x == y, "obstacle {i} ({}) differs after the JSON round trip", y.kind());
    }
    assert_eq!(back.obstacles.len(), scene.obstacles.len());
    assert!(text.contains("\"type\": \"box\"") && text.contains("\"name\": \"table\"") && text.contains("quat_wxyz"));
    for obstacle in &scene.obstacles {
        let bytes = rnnik::format::to_bytes("obstacle", obstacle);
        let again: Obstacle = rnnik::format::from_bytes("obstacle", &bytes).unwrap();
        assert_eq!(&again, obstacle);
        let (a, b) = (Point3::new(0.5, 0.1, 0.2), Point3::new(-0.3, 0.4, 0.1));
        assert_eq!(again.proximity(&a, &b, 0.01), obstacle.proximity(&a, &b, 0.01), "rebuilt geometry answers alike");
    }
    // Defaults: no pose is the identity; solid defaults to true.
    let text = r#"{"format": "rnnik-scene", "version": 1, "obstacles": [
        {"type": "box", "half_extents": [0.1, 0.2, 0.3]},
        {"type": "cylinder", "radius": 0.1, "half_height": 0.2, "pose": {"position": [1, 2, 3]}}]}"#;
    let scene = Scene::from_json(text, &PathBuf::from(".")).unwrap();
    assert_eq!(scene.obstacles[0], Cuboid::new([0.1, 0.2, 0.3], Isometry3::identity()).into());
    assert_eq!(scene.obstacles[1], Cylinder::new(0.1, 0.2, Isometry3::translation(1.0, 2.0, 3.0)).into());
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rnnik-shapes-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A unit cube's 8 corners and 12 outward triangles.
fn cube() -> (Vec<Point3<Real>>, Vec<[u32; 3]>) {
    let vertices =
        (0..8).map(|i| Point3::new((i & 1) as Real, ((i >> 1) & 1) as Real, ((i >> 2) & 1) as Real)).collect();
    let faces = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    (vertices, faces)
}

#[test]
fn meshes_load_from_stl_and_obj() {
    let dir = scratch_dir("files");
    let (vertices, faces) = cube();
    let mut stl = String::from("solid cube\n");
    for f in &faces {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for &i in f {
            let p = vertices[i as usize];
            stl.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid cube\n");
    std::fs::write(dir.join("cube.stl"), stl).unwrap();
    let mut obj = String::new();
    for p in &vertices {
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for f in &faces {
        obj.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    std::fs::write(dir.join("cube.obj"), obj).unwrap();
    let probe = (Point3::new(0.2, 0.3, 0.45), Point3::new(0.25, 0.3, 2.0));
    for file in ["cube.stl", "cube.obj"] {
        let mesh = TriMesh::from_file(&dir.join(file), Isometry3::identity(), true, 0.5).unwrap();
        assert_eq!(mesh.vertices.len(), 8, "{file}: vertices are shared");
        assert_eq!(mesh.faces.len(), 12, "{file}");
        let obstacle = Obstacle::from(mesh);
        obstacle.validate(0).unwrap();
        // Scaled to a 0.5 m cube: the point at z = 0.5 sits on its top face, from inside.
        let p = obstacle.proximity(&Point3::new(0.25, 0.25, 0.4), &Point3::new(0.25, 0.25, 0.4), 0.0);
        assert!((p.clearance + 0.1).abs() < 1e-6, "{file}: {p:?}");
        let p = obstacle.proximity(&probe.0, &probe.1, 0.0);
        assert!(p.clearance < 0.0, "{file}: crosses the top face");
    }
    let text = r#"{"format": "rnnik-scene", "version": 1, "obstacles": [
        {"type": "trimesh", "name": "fixture", "file": "cube.stl", "scale": 0.5, "pose": {"position": [1, 0, 0]}}]}"#;
    std::fs::write(dir.join("scene.json"), text).unwrap();
    let scene = Scene::load(&dir.join("scene.json")).unwrap();
    let p = Point3::new(1.25, 0.25, 0.7);
    assert!((scene.obstacles[0].proximity(&p, &p, 0.0).clearance - 0.2).abs() < 1e-6);
    assert_eq!(scene.obstacles[0].name(), Some("fixture"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn invalid(obstacle: Obstacle) -> (Option<String>, &'static str, String, String) {
    match obstacle.validate(3) {
        Err(InputError::InvalidShape { index: Some(3), name, kind, field, reason }) => (name, kind, field, reason),
        other => panic!("expected InvalidShape, got {other:?}"),
    }
}

#[test]
fn every_bad_shape_is_refused_naming_obstacle_and_field() {
    let id = Isometry3::identity();
    let cases: Vec<(Obstacle, &str)> = vec![
        (Sphere::new([0.0, 0.0, 0.0], -0.1).into(), "radius"),
        (Sphere::new([Real::NAN, 0.0, 0.0], 0.1).into(), "center"),
        (Sphere::new([1e300, 0.0, 0.0], 0.1).into(), "center"),
        (Sphere::new([0.0, 0.0, 0.0], 1e7).into(), "radius"),
        (Capsule::new([0.0; 3], [0.0, 0.0, Real::INFINITY], 0.1).into(), "b"),
        (HalfSpace::new([0.0; 3], [0.0, 0.0, 0.0]).into(), "normal"),
        (Cuboid::new([0.1, 0.0, 0.1], id).into(), "half_extents"),
        (Cuboid::new([0.1, 0.1, 0.1], Isometry3::translation(0.0, 2e6, 0.0)).into(), "pose"),
        (
            Cuboid::new(
                [0.1, 0.1, 0.1],
                Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0)),
                ),
            )
            .into(),
            "pose",
        ),
        (Cylinder::new(-0.1, 0.2, id).into(), "radius"),
        (Cylinder::new(0.1, Real::NAN, id).into(), "half_height"),
        (
            ConvexHull::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)], id).into(),
            "points",
        ),
        (
            ConvexHull::new(
                vec![
                    Point3::origin(),
                    Point3::new(1.0, 0.0, 0.0),
                    Point3::new(0.0, 1.0, 0.0),
                    Point3::new(1.0, 1.0, 0.0),
                    Point3::new(0.5, 0.2, 0.0),
                ],
                id,
            )
            .into(),
            "points",
        ),
        (TriMesh::new(cube().0, vec![[0, 1, 8]], id, false).into(), "faces"),
        (TriMesh::new(cube().0, vec![[0, 1, 1]], id, false).into(), "faces"),
        (TriMesh::new(cube().0, Vec::new(), id, false).into(), "faces"),
        (TriMesh::new(cube().0, cube().1[1..].to_vec(), id, true).into(), "faces"),
        (TriMesh::new(cube().0, cube().1.iter().map(|f| [f[0], f[2], f[1]]).collect(), id, true).into(), "faces"),
        (TriMesh::new(vec![Point3::new(0.0, -1e9, 0.0)], vec![], id, false).into(), "vertices"),
    ];
    for (obstacle, expected) in cases {
        let kind = obstacle.kind();
        let (name, k, field, reason) = invalid(obstacle.with_name("thing"));
        println!("{kind}: {field}: {reason}");
        assert_eq!((name.as_deref(), k, field.as_str()), (Some("thing"), kind, expected), "{reason}");
    }
    let message = Obstacle::from(Sphere::new([0.0; 3], -1.0)).with_name("ball").validate(2).unwrap_err().to_string();
    assert_eq!(message, "obstacle 2 `ball` (sphere): `radius` must be finite, >= 0 and <= 1e6 m, got -1");
    // An invalid obstacle answers NaN, never a panic or a plausible number.
    let bad = Obstacle::from(Cylinder::new(-1.0, 1.0, id));
    assert!(bad.proximity(&Point3::origin(), &Point3::new(1.0, 0.0, 0.0), 0.0).clearance.is_nan());
    assert!(bad.clearance_lower_bound(&Point3::origin(), &Point3::new(1.0, 0.0, 0.0), 0.0).is_nan());
    // The hardening case: a far sphere is refused, not turned into an infinite clearance.
    assert!(Obstacle::from(Sphere::new([1e300, 1e300, 0.0], 1.0)).validate(0).is_err());
}

#[test]
fn bad_mesh_files_are_refused() {
    let dir = scratch_dir("bad");
    let missing = TriMesh::from_file(&dir.join("missing.stl"), Isometry3::identity(), true, 1.0).unwrap_err();
    assert_eq!(missing.field, "file");
    assert!(missing.reason.contains("missing.stl"), "{}", missing.reason);
    std::fs::write(dir.join("mesh.ply"), "ply").unwrap();
    assert_eq!(TriMesh::from_file(&dir.join("mesh.ply"), Isometry3::identity(), true, 1.0).unwrap_err().field, "file");
    std::fs::write(dir.join("junk.obj"), "f 1 2 3\n").unwrap();
    let junk = TriMesh::from_file(&dir.join("junk.obj"), Isometry3::identity(), true, 1.0);
    assert!(junk.is_err() || Obstacle::from(junk.unwrap()).validate(0).is_err());
    assert_eq!(
        TriMesh::from_file(&dir.join("mesh.ply"), Isometry3::identity(), true, -1.0).unwrap_err().field,
        "scale"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn scene_error(obstacles: &str) -> InputError {
    let text = format!(r#"{{"format": "rnnik-scene", "version": 1, "obstacles": [{obstacles}]}}"#);
    Scene::from_json(&text, &PathBuf::from(".")).unwrap_err()
}

#[test]
fn bad_scenes_are_refused_naming_obstacle_and_field() {
    let field_of = |e: &InputError| match e {
        InputError::InvalidShape { index, name, field, .. } => (*index, name.clone(), field.clone()),
        other => panic!("expected InvalidShape, got {other:?}"),
    };
    let ok = r#"{"type": "sphere", "center": [0, 0, 0], "radius": 0.1}"#;
    let e = scene_error(&format!(r#"{ok}, {{"type": "cone", "name": "party hat"}}"#));
    assert_eq!(field_of(&e), (Some(1), Some("party hat".into()), "type".into()));
    assert!(e.to_string().contains("`cone` is not an obstacle type"), "{e}");
    let e = scene_error(r#"{"type": "box", "name": "table", "half_extent": [1, 1, 1]}"#);
    assert_eq!(field_of(&e), (Some(0), Some("table".into()), "half_extent".into()));
    let e = scene_error(
        r#"{"type": "box", "half_extents": [1, 1, 1], "pose": {"position": [0, 0, 0], "quat_wxyz": [2, 0, 0, 0]}}"#,
    );
    assert_eq!(field_of(&e).2, "pose.quat_wxyz");
    let e = scene_error(r#"{"type": "box", "half_extents": [1, 1, 1], "pose": {"rotation": [1, 0, 0, 0]}}"#);
    assert_eq!(field_of(&e).2, "pose.rotation");
    let e = scene_error(r#"{"type": "sphere", "center": [0, 0], "radius": 0.1}"#);
    assert_eq!(field_of(&e).2, "center");
    let e = scene_error(r#"{"type": "sphere", "center": [0, 0, 0]}"#);
    assert_eq!(field_of(&e).2, "radius");
    let e = scene_error(r#"{"type": "sphere", "center": [0, 0, 0], "radius": -1}"#);
    assert_eq!(field_of(&e).2, "radius");
    let e = scene_error(r#"{"type": "trimesh", "name": "fixture", "file": "no-such-file.stl"}"#);
    assert_eq!(field_of(&e), (Some(0), Some("fixture".into()), "file".into()));
    let e = scene_error(
        r#"{"type": "trimesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 3]], "solid": false}"#,
    );
    assert_eq!(field_of(&e).2, "faces");
    for document in [
        "not json",
        "[]",
        r#"{"format": "other", "version": 1, "obstacles": []}"#,
        r#"{"format": "rnnik-scene", "version": 2, "obstacles": []}"#,
        r#"{"format": "rnnik-scene", "version": 1}"#,
        r#"{"format": "rnnik-scene", "version": 1, "obstacles": [], "extra": 1}"#,
    ] {
        let e = Scene::from_json(document, &PathBuf::from(".")).unwrap_err();
        assert!(matches!(e, InputError::Scene { .. }), "{document}: {e:?}");
    }
    assert!(matches!(Scene::load(&PathBuf::from("no-such-scene.json")), Err(InputError::Scene { .. })));
}
