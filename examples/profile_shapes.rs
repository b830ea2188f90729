//! Profiling aid: one link query against a box or a solid mesh, repeated.
//!
//! `profile_shapes CASE N` runs case CASE (`box_apart`, `box_through_centre`,
//! `mesh_one_shell_apart`, `mesh_one_shell_across`, `mesh_two_shells_apart`,
//! `mesh_two_shells_across`) N times and prints its clearance, so an instruction count
//! (`valgrind --tool=callgrind`) divided by N is the cost of one query, setup aside.
use std::hint::black_box;

#[path = "../benches/common/meshes.rs"]
mod meshes;

use meshes::{Mesh, box_shell, uv_sphere};
use rnnik::nalgebra::{Isometry3, Point3};
use rnnik::{Cuboid, Obstacle, Shape, TriMesh};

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
