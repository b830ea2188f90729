//! Profiling aid: one link query against a box or a solid mesh, repeated.
//!
//! `profile_shapes CASE N` runs case CASE (`box_apart`, `box_through_centre`,
//! `mesh_one_shell_apart`, `mesh_one_shell_across`, `mesh_two_shells_apart`,
//! `mesh_two_shells_across`) N times and prints its clearance, so an instruction count
//! (`valgrind --tool=callgrind`) divided by N is the cost of one query, setup aside.
use std::hint::black_box;

use rnnik_core::nalgebra::{Isometry3, Point3};
use rnnik_core::{Cuboid, Obstacle, Shape, TriMesh};

type Mesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The 8 corners and 12 outward triangles of the box `lo..hi`, indices from `first`.
fn box_shell(lo: [f64; 3], hi: [f64; 3], first: u32) -> Mesh {
    let corner = |i: u32| {
        Point3::new(
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        )
    };
    let faces = [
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
    ((0..8).map(corner).collect(), faces.iter().map(|f| f.map(|v| v + first)).collect())
}

/// A closed UV sphere of `rings` rings and `2 rings` sectors, radius `r` about the origin.
fn uv_sphere(r: f64, rings: u32) -> Mesh {
    let sectors = 2 * rings;
    let mut vertices = vec![Point3::new(0.0, 0.0, r), Point3::new(0.0, 0.0, -r)];
    for i in 1..rings {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..sectors {
            let phi = std::f64::consts::TAU * f64::from(j) / f64::from(sectors);
            vertices.push(Point3::new(r * theta.sin() * phi.cos(), r * theta.sin() * phi.sin(), r * theta.cos()));
        }
    }
    let ring = |i: u32, j: u32| 2 + (i - 1) * sectors + j % sectors;
    let mut faces = Vec::new();
    for j in 0..sectors {
        faces.push([0, ring(1, j), ring(1, j + 1)]);
        faces.push([1, ring(rings - 1, j + 1), ring(rings - 1, j)]);
        for i in 1..rings - 1 {
            faces.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            faces.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    (vertices, faces)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("mesh_one_shell_across", String::as_str);
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let solid = |(v, f): Mesh| -> Obstacle { Shape::TriMesh(TriMesh::new(v, f, Isometry3::identity(), true)).into() };
    let obstacle = match case {
        c if c.starts_with("box") => Shape::Box(Cuboid::new([0.6, 0.6, 0.6], Isometry3::identity())).into(),
        c if c.starts_with("mesh_one") => solid(uv_sphere(0.5, 12)),
        _ => {
            // A block with a post through it: one file of two overlapping closed shells.
            let (mut v, mut f) = box_shell([-0.5, -0.5, -0.1], [0.5, 0.5, 0.1], 0);
            let (pv, pf) = box_shell([-0.05, -0.05, -0.6], [0.05, 0.05, 0.6], 8);
            v.extend(pv);
            f.extend(pf);
            solid((v, f))
        }
    };
    let (a, b) = match case {
        c if c.ends_with("apart") => (Point3::new(-0.5, 0.2, 0.9), Point3::new(0.5, 0.1, 0.8)),
        c if c.ends_with("centre") => (Point3::new(-1.0, -0.7, -0.4), Point3::new(1.0, 0.7, 0.4)),
        _ => (Point3::new(-0.9, 0.13, 0.05), Point3::new(0.9, -0.11, 0.02)),
    };
    let mut clearance = 0.0;
    for _ in 0..n {
        clearance = obstacle.proximity(black_box(&a), black_box(&b), 0.02).clearance;
    }
    println!("{case}: clearance {clearance:.6} m over {n} queries");
}
