//! Solid test meshes shared by the benches and the profiling examples: a box as one closed
//! shell, and a closed UV sphere.

use rnnik::nalgebra::Point3;

/// Vertices (m) and outward triangles of a closed mesh.
pub type Mesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The 8 corners and 12 outward triangles of the box `lo..hi`, indices from `first`.
pub fn box_shell(lo: [f64; 3], hi: [f64; 3], first: u32) -> Mesh {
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
pub fn uv_sphere(r: f64, rings: u32) -> Mesh {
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
