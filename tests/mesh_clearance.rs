//! The clearance guarantees on solid meshes made of several shells, thin parts and links through
//! the centre of a box or hull, against exact computations written here: a union of axis-aligned
//! boxes (the shells of a mesh) has an exact signed distance per box and an exact
//! segment-box crossing test, and a box's or an octahedron's depth at its centre is known.
//!
//! Never above the truth: a clearance reported too high is the silent wrong answer (a link
//! inside an obstacle taken for clear), so every check bounds the reported clearance from above
//! by the exact one, and from below by what a dense sampling of the exact one allows.
// Tests unwrap freely: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rnnik::Real;
use rnnik::collision::{ConvexHull, Cuboid, Obstacle, TriMesh};

/// An axis-aligned box of the mesh frame: centre and half extents (m).
#[derive(Debug, Clone, Copy)]
struct Block {
    center: [Real; 3],
    half: [Real; 3],
}

impl Block {
    fn new(center: [Real; 3], half: [Real; 3]) -> Self {
        Self { center, half }
    }

    /// Exact signed distance of `p` (mesh frame): negative inside.
    fn signed(&self, p: &Point3<Real>) -> Real {
        let q: [Real; 3] = std::array::from_fn(|k| (p[k] - self.center[k]).abs() - self.half[k]);
        let outside = q.iter().map(|v| v.max(0.0).powi(2)).sum::<Real>().sqrt();
        outside + q[0].max(q[1]).max(q[2]).min(0.0)
    }

    /// Whether the segment `a -> b` (mesh frame) meets the closed box (slab test).
    fn meets(&self, a: &Point3<Real>, b: &Point3<Real>) -> bool {
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for k in 0..3 {
            let (min, max) = (self.center[k] - self.half[k], self.center[k] + self.half[k]);
            let d = b[k] - a[k];
            if d == 0.0 {
                if a[k] < min || a[k] > max {
                    return false;
                }
                continue;
            }
            let (t0, t1) = ((min - a[k]) / d, (max - a[k]) / d);
            lo = lo.max(t0.min(t1));
            hi = hi.min(t0.max(t1));
        }
        lo <= hi
    }

    /// The 8 vertices and 12 outward faces of the box, indices from `offset`.
    fn mesh(&self, offset: u32) -> (Vec<Point3<Real>>, Vec<[u32; 3]>) {
        let vertices = (0..8)
            .map(|k| {
                let corner = |axis: usize| {
                    let sign = if k & (1 << axis) == 0 { -1.0 } else { 1.0 };
                    self.center[axis] + sign * self.half[axis]
                };
                Point3::new(corner(0), corner(1), corner(2))
            })
            .collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let faces = quads
            .iter()
            .flat_map(|&[p, q, r, s]| [[p, q, r], [p, r, s]])
            .map(|f: [u32; 3]| f.map(|v| v + offset))
            .collect();
        (vertices, faces)
    }
}

/// One solid mesh of every block's shell (overlapping or not), placed by `pose`.
fn assembly(blocks: &[Block], pose: Isometry3<Real>) -> Obstacle {
    let (mut vertices, mut faces) = (Vec::new(), Vec::new());
    for block in blocks {
        let (v, f) = block.mesh(vertices.len() as u32);
        vertices.extend(v);
        faces.extend(f);
    }
    let obstacle = Obstacle::from(TriMesh::new(vertices, faces, pose, true));
    obstacle.validate(0).unwrap();
    obstacle
}

/// The union's signed distance bound at `p` (world): the smallest of the blocks' exact signed
/// distances. Outside the union it is the exact distance; inside, minus the depth in the deepest
/// block, never below the union's true signed distance.
fn union_signed(blocks: &[Block], pose: &Isometry3<Real>, p: &Point3<Real>) -> Real {
    let local = pose.inverse_transform_point(p);
    blocks.iter().map(|b| b.signed(&local)).fold(Real::INFINITY, Real::min)
}

/// The smallest of `union_signed` over `n + 1` evenly spaced points of the segment.
fn sampled_minimum(blocks: &[Block], pose: &Isometry3<Real>, a: &Point3<Real>, b: &Point3<Real>, n: usize) -> Real {
    (0..=n)
        .map(|i| union_signed(blocks, pose, &(a + (b - a) * (i as Real / n as Real))))
        .fold(Real::INFINITY, Real::min)
}

#[test]
fn a_link_inside_a_block_nearest_a_post_through_it_is_inside() {
    // A block with a post through it, one mesh of two overlapping shells: 3 cm below the top of
    // the block and 2 cm beside the post, whose buried face is the nearest face.
    let blocks = [Block::new([0.0; 3], [0.1, 0.1, 0.05]), Block::new([0.0; 3], [0.02, 0.02, 0.15])];
    let mesh = assembly(&blocks, Isometry3::identity());
    let (a, b) = (Point3::new(0.04, 0.0, 0.02), Point3::new(0.06, 0.0, 0.02));
    let p = mesh.proximity(&a, &b, 0.01);
    println!("block and post: {p:?}");
    assert!((p.clearance - (-0.03 - 0.01)).abs() < 1e-9, "inside the block, 3 cm deep: {}", p.clearance);
    assert!((p.normal - Vector3::z()).norm() < 1e-9, "out through the top: {:?}", p.normal);
    // Inside the post, above the block, and in the block beside the post: all inside.
    for (point, depth) in [([0.0, 0.0, 0.12], 0.02), ([0.01, 0.0, 0.0], 0.05), ([0.0, 0.09, 0.0], 0.01)] {
        let q = Point3::from(point);
        let clearance = mesh.proximity(&q, &q, 0.0).clearance;
        assert!((clearance + depth).abs() < 1e-9, "{point:?}: {clearance}");
    }
    // Outside, the exact distance to the union.
    let q = Point3::new(0.0, 0.0, 0.2);
    assert!((mesh.proximity(&q, &q, 0.0).clearance - 0.05).abs() < 1e-9);
    let q = Point3::new(0.05, 0.0, 0.08);
    assert!((mesh.proximity(&q, &q, 0.0).clearance - 0.03).abs() < 1e-9);
}

#[test]
fn a_cavity_is_outside_and_the_wall_around_it_inside() {
    // A block with a cavity: the cavity's shell wound inward, a separate shell of the mesh.
    let (mut vertices, mut faces) = Block::new([0.0; 3], [0.1; 3]).mesh(0);
    let (v, f) = Block::new([0.02, 0.0, 0.0], [0.05; 3]).mesh(8);
    vertices.extend(v);
    faces.extend(f.iter().map(|f| [f[0], f[2], f[1]]));
    let mesh = Obstacle::from(TriMesh::new(vertices, faces, Isometry3::identity(), true));
    mesh.validate(0).unwrap();
    let clearance = |p: [Real; 3]| {
        let p = Point3::from(p);
        mesh.proximity(&p, &p, 0.0).clearance
    };
    // In the cavity: outside, at the distance to its wall.
    assert!((clearance([0.03, 0.0, 0.0]) - 0.04).abs() < 1e-9, "{}", clearance([0.03, 0.0, 0.0]));
    // In the wall between the cavity and the outer face at x = -0.1: 1.5 cm deep.
    assert!((clearance([-0.045, 0.0, 0.0]) + 0.015).abs() < 1e-9, "{}", clearance([-0.045, 0.0, 0.0]));
    // In the wall beyond the cavity at x = 0.085: 1.5 cm from the outer face, 1.5 from the cavity.
    assert!((clearance([0.085, 0.0, 0.0]) + 0.015).abs() < 1e-9, "{}", clearance([0.085, 0.0, 0.0]));
}

#[test]
fn a_thin_plate_crossed_beside_four_other_parts_is_found() {
    // A 1 mm plate crossed by a 0.6 m link between two of its 65 samples, while four other parts
    // of the same mesh pass 2 to 3.5 mm from the link: their minima are the deepest samples.
    let mut blocks = vec![Block::new([0.0, 0.0, 0.0047], [0.1, 0.1, 0.0005])];
    for (k, z) in [-0.2, -0.1, 0.1, 0.2].into_iter().enumerate() {
        let gap = 0.002 + 0.0005 * k as Real;
        blocks.push(Block::new([0.01 + gap, 0.0, z], [0.01, 0.01, 0.01]));
    }
    let mesh = assembly(&blocks, Isometry3::identity());
    let (a, b) = (Point3::new(0.0, 0.0, -0.3), Point3::new(0.0, 0.0, 0.3));
    let radius = 0.001;
    let p = mesh.proximity(&a, &b, radius);
    println!("thin plate: {p:?}");
    assert!(p.clearance <= -radius, "the axis crosses the plate: {}", p.clearance);
    assert!((p.clearance - (-0.0005 - radius)).abs() < 1e-9, "half the plate deep: {}", p.clearance);
    assert!((p.point.z - 0.0047).abs() < 1e-6, "in the plate: {:?}", p.point);
    // The same plate alone, crossed at a slant.
    let plate = assembly(&blocks[..1], Isometry3::identity());
    let p = plate.proximity(&Point3::new(-0.05, 0.02, -0.3), &Point3::new(0.05, -0.03, 0.3), 0.0);
    assert!(p.clearance < -0.0004, "{p:?}");
}

/// Directions on a Fibonacci sphere, many through no face or edge of a box.
fn directions(n: usize) -> impl Iterator<Item = Vector3<Real>> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n).map(move |i| {
        let z = 1.0 - 2.0 * (i as Real + 0.5) / n as Real;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as Real;
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

#[test]
fn a_link_through_the_centre_of_a_box_or_hull_is_deep() {
    let pose =
        Isometry3::from_parts(Translation3::new(0.3, -0.2, 0.5), UnitQuaternion::from_euler_angles(0.3, -0.4, 1.1));
    let center = Point3::from(pose.translation.vector);
    let cube = Obstacle::from(Cuboid::new([0.6; 3], pose));
    let corners: Vec<Point3<Real>> = (0..8)
        .map(|k| {
            Point3::new(
                if k & 1 == 0 { -0.6 } else { 0.6 },
                if k & 2 == 0 { -0.6 } else { 0.6 },
                if k & 4 == 0 { -0.6 } else { 0.6 },
            )
        })
        .collect();
    let hull = Obstacle::from(ConvexHull::new(corners, pose));
    // An octahedron of vertices at +-0.5 along each axis: its faces are 0.5 / sqrt(3) from the centre.
    let tips: Vec<Point3<Real>> = (0..6)
        .map(|k| {
            let mut p = Point3::origin();
            p[k / 2] = if k % 2 == 0 { 0.5 } else { -0.5 };
            p
        })
        .collect();
    let octahedron = Obstacle::from(ConvexHull::new(tips, pose));
    for (name, obstacle, depth) in
        [("box", &cube, 0.6), ("hull", &hull, 0.6), ("octahedron", &octahedron, 0.5 / 3.0_f64.sqrt())]
    {
        let (mut shallow, mut worst) = (0, Real::NEG_INFINITY);
        for (i, direction) in directions(200).enumerate() {
            // Through the exact centre, ends 1 m out (a point-like link every fourth time).
            let length = if i % 4 == 0 { 0.0 } else { 1.0 };
            let (a, b) = (center - direction * length, center + direction * length);
            let radius = 0.02;
            let clearance = obstacle.proximity(&a, &b, radius).clearance;
            worst = worst.max(clearance);
            if clearance > -depth - radius + 1e-9 {
                shallow += 1;
            }
        }
        println!("{name}: {shallow} of 200 directions above minus the centre's depth, worst {worst}");
        assert_eq!(shallow, 0, "{name}: a link through the centre reported {worst}");
    }
}

fn config(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(0x5eed_3e54), failure_persistence: None, ..Config::default() }
}

/// A block: centre within 0.15 m of the origin, half extents 1 to 10 cm, a quarter of them a
/// plate 1 to 2 mm thick.
fn block() -> impl Strategy<Value = Block> {
    (
        [-0.15..0.15_f64, -0.15..0.15_f64, -0.15..0.15_f64],
        [0.01..0.1_f64, 0.01..0.1_f64, 0.01..0.1_f64],
        prop::option::weighted(0.25, (0..3_usize, 0.0005..0.001_f64)),
    )
        .prop_map(|(center, mut half, thin)| {
            if let Some((axis, h)) = thin {
                half[axis] = h;
            }
            Block::new(center, half)
        })
}

fn pose() -> impl Strategy<Value = Isometry3<Real>> {
    ([-0.2..0.2_f64, -0.2..0.2_f64, -0.2..0.2_f64], [-3.0..3.0_f64, -3.0..3.0_f64, -3.0..3.0_f64]).prop_map(|(t, r)| {
        Isometry3::from_parts(Translation3::from(Vector3::from(t)), UnitQuaternion::from_scaled_axis(Vector3::from(r)))
    })
}

/// A link (mesh frame): from the centre of block `through` (or a random point) to a random point.
fn link() -> impl Strategy<Value = (Option<usize>, [Real; 3], [Real; 3], Real)> {
    (
        prop::option::weighted(0.5, 0..5_usize),
        [-0.4..0.4_f64, -0.4..0.4_f64, -0.4..0.4_f64],
        [-0.4..0.4_f64, -0.4..0.4_f64, -0.4..0.4_f64],
        prop_oneof![Just(0.0), 0.0..0.03_f64],
    )
}

proptest! {
    #![proptest_config(config(64))]

    /// Random solid meshes of 2 to 5 box shells (overlapping, nested, thin), random links
    /// (half through the centre of a block): the clearance is never above the exact signed
    /// distance of any point of the axis (sampled densely), never below the dense minimum by
    /// more than the sampling allows, <= -r whenever the axis meets a block, and exact apart.
    #[test]
    fn mesh_of_box_shells_is_never_above_the_exact_clearance(
        blocks in prop::collection::vec(block(), 2..=5),
        pose in pose(),
        links in prop::collection::vec(link(), 24),
    ) {
        let mesh = assembly(&blocks, pose);
        for (through, a, b, radius) in links {
            let a = match through {
                Some(k) => Point3::from(blocks[k % blocks.len()].center),
                None => Point3::from(a),
            };
            let b = Point3::from(b);
            let (wa, wb) = (pose * a, pose * b);
            let p = mesh.proximity(&wa, &wb, radius);
            let n = 4000;
            let sampled = sampled_minimum(&blocks, &pose, &wa, &wb, n) - radius;
            let spacing = (wb - wa).norm() / n as Real;
            // The search bisects to 1e-5 m of what the Lipschitz bound allows, up to its cap.
            prop_assert!(p.clearance <= sampled + 5e-5, "above the exact clearance {sampled}: {p:?}");
            prop_assert!(p.clearance >= sampled - spacing - 1e-9, "below the dense minimum {sampled} by more than {spacing}: {p:?}");
            if blocks.iter().any(|block| block.meets(&a, &b)) {
                prop_assert!(p.clearance <= -radius + 1e-12, "the axis meets a block: {p:?}");
            }
            if blocks.iter().any(|block| block.signed(&a) < 0.0) {
                prop_assert!(p.clearance < -radius, "an end inside a block: {p:?}");
            }
            prop_assert!((p.point - (wa + (wb - wa) * p.t)).norm() < 1e-12);
        }
    }

    /// A link through the exact centre of a random box, in a random direction: at least as deep
    /// as the centre.
    #[test]
    fn link_through_the_centre_of_a_box_is_at_least_as_deep_as_the_centre(
        half in [0.01..0.5_f64, 0.01..0.5_f64, 0.01..0.5_f64],
        pose in pose(),
        directions in prop::collection::vec([-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64], 32),
        length in 0.0..1.5_f64,
    ) {
        let cube = Obstacle::from(Cuboid::new(half, pose));
        let corners: Vec<Point3<Real>> = (0..8)
            .map(|k| Point3::new(
                if k & 1 == 0 { -half[0] } else { half[0] },
                if k & 2 == 0 { -half[1] } else { half[1] },
                if k & 4 == 0 { -half[2] } else { half[2] },
            ))
            .collect();
        let hull = Obstacle::from(ConvexHull::new(corners, pose));
        let depth = half[0].min(half[1]).min(half[2]);
        let center = Point3::from(pose.translation.vector);
        for d in directions {
            let d = Vector3::from(d);
            let (a, b) = (center - d * length, center + d * length);
            for obstacle in [&cube, &hull] {
                let clearance = obstacle.proximity(&a, &b, 0.01).clearance;
                prop_assert!(clearance <= -depth - 0.01 + 1e-9, "{}: {clearance}, centre {depth} deep", obstacle.kind());
            }
        }
    }
}

/// The depth of the deepest of `n` evenly spaced points of `a -> b` in the axis-aligned box of
/// half extents `h` about the origin, minus `r` (negative: overlapping), exactly per point.
fn box_point_depth(a: &Point3<Real>, b: &Point3<Real>, r: Real, h: &Vector3<Real>, n: usize) -> Real {
    (0..=n)
        .map(|i| {
            let p = a + (b - a) * (i as Real / n as Real);
            let q = p.coords.abs() - h;
            q.map(|v| v.max(0.0)).norm() + q.max().min(0.0) - r
        })
        .fold(Real::INFINITY, Real::min)
}

#[test]
fn an_overlap_epa_stops_short_of_is_as_deep_as_its_deepest_point() {
    // EPA gave a depth of 0.015 m here (clearance -0.039 with r = 0.0247) for an axis that
    // reaches 0.041 m into the box: not zero, so the zero-depth check alone let it through.
    let h = Vector3::new(0.3, 0.2, 0.1);
    let cube = Obstacle::from(Cuboid::new([0.3, 0.2, 0.1], Isometry3::identity()));
    let (a, b, r) =
        (Point3::new(-0.10060908, 0.21578907, 0.286563), Point3::new(-0.14248083, 0.12580707, -0.26155888), 0.0246617);
    let exact = box_point_depth(&a, &b, r, &h, 20_000);
    let reported = cube.proximity(&a, &b, r).clearance;
    assert!(reported <= exact + 1e-6, "reported {reported}, deepest point {exact}");
    assert!(exact < -0.06, "{exact}");
}
