//! Display meshes: the surfaces of revolution, boxes and patches the shapes are drawn with.
//!
//! Every face winds counter-clockwise seen from outside, so a closed mesh encloses a positive
//! signed volume. Curved surfaces are inscribed in the true one: with `n` segments around, a
//! vertex lies on the surface and a face is within `r (1 - cos(pi / n))` of it.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::math::Real;

/// A triangle mesh for drawing: vertices (m) and faces of three vertex indices each.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DisplayMesh {
    /// Vertex positions (m).
    pub vertices: Vec<Point3<Real>>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub faces: Vec<[u32; 3]>,
}

impl DisplayMesh {
    /// The mesh moved by `pose`.
    pub(crate) fn transformed(mut self, pose: &Isometry3<Real>) -> Self {
        for v in &mut self.vertices {
            *v = pose * *v;
        }
        self
    }

    /// The meshes as one (vertices appended, faces re-indexed).
    fn merged(parts: impl IntoIterator<Item = DisplayMesh>) -> Self {
        let mut out = DisplayMesh::default();
        for part in parts {
            let offset = out.vertices.len() as u32;
            out.faces.extend(part.faces.iter().map(|f| f.map(|i| i + offset)));
            out.vertices.extend(part.vertices);
        }
        out
    }
}

/// The surface swept by a profile of (radius, z), listed from bottom to top, turned about z in
/// `resolution` steps. A profile point of radius 0 is one vertex (a pole); the faces that would
/// collapse there are left out.
fn revolve(profile: &[(Real, Real)], resolution: usize) -> DisplayMesh {
    let mut mesh = DisplayMesh::default();
    let mut rings: Vec<Vec<u32>> = Vec::with_capacity(profile.len());
    for &(radius, z) in profile {
        let first = mesh.vertices.len() as u32;
        if radius == 0.0 {
            mesh.vertices.push(Point3::new(0.0, 0.0, z));
            rings.push(vec![first; resolution]);
        } else {
            for j in 0..resolution {
                let angle = std::f64::consts::TAU * j as Real / resolution as Real;
                mesh.vertices.push(Point3::new(radius * angle.cos(), radius * angle.sin(), z));
            }
            rings.push((first..first + resolution as u32).collect());
        }
    }
    for pair in rings.windows(2) {
        let (lower, upper) = (&pair[0], &pair[1]);
        for j in 0..resolution {
            let k = (j + 1) % resolution;
            // Counter-clockwise seen from outside: around the axis first, then up the profile.
            for face in [[lower[j], lower[k], upper[k]], [lower[j], upper[k], upper[j]]] {
                if face[0] != face[1] && face[1] != face[2] && face[0] != face[2] {
                    mesh.faces.push(face);
                }
            }
        }
    }
    mesh
}

/// `count` values evenly from `start` to `stop` (both included; `stop` exactly).
fn even(start: Real, stop: Real, count: usize) -> impl Iterator<Item = Real> {
    let step = (stop - start) / (count - 1) as Real;
    (0..count).map(move |i| if i + 1 == count { stop } else { i as Real * step + start })
}

/// A sphere of `radius` about the origin: `resolution` segments around and half as many (at
/// least 2) from pole to pole.
pub(crate) fn sphere(radius: Real, resolution: usize) -> DisplayMesh {
    let count = (resolution / 2).max(2) + 1;
    let profile: Vec<(Real, Real)> = even(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, count)
        .enumerate()
        .map(|(i, a)| (if i == 0 || i + 1 == count { 0.0 } else { radius * a.cos() }, radius * a.sin()))
        .collect();
    revolve(&profile, resolution)
}

/// The capsule around the segment `a -> b` (a sphere about `a` when the segment is shorter than
/// 1e-12 m), each cap with a quarter of `resolution` (at least 1) segments from rim to pole.
pub(crate) fn capsule(a: &Point3<Real>, b: &Point3<Real>, radius: Real, resolution: usize) -> DisplayMesh {
    let axis = b - a;
    let length = axis.norm();
    if length < 1e-12 {
        return sphere(radius, resolution)
            .transformed(&Isometry3::from_parts(Translation3::from(a.coords), UnitQuaternion::identity()));
    }
    let half = length / 2.0;
    let quarter = (resolution / 4).max(1);
    let quarter_turn = std::f64::consts::FRAC_PI_2;
    let mut profile: Vec<(Real, Real)> =
        even(0.0, quarter_turn, quarter + 1).map(|t| (radius * t.sin(), -half - radius * t.cos())).collect();
    profile.extend(even(0.0, quarter_turn, quarter + 1).map(|t| (radius * t.cos(), half + radius * t.sin())));
    profile[0].0 = 0.0;
    if let Some(top) = profile.last_mut() {
        top.0 = 0.0;
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&frame_along(&(axis / length)));
    let middle = Translation3::from(nalgebra::center(a, b).coords);
    revolve(&profile, resolution).transformed(&Isometry3::from_parts(middle, rotation))
}

/// A cylinder about the z axis: caps and side as separate pieces, so the rims stay sharp edges
/// when shaded.
pub(crate) fn cylinder(radius: Real, half_height: Real, resolution: usize) -> DisplayMesh {
    DisplayMesh::merged([
        revolve(&[(0.0, -half_height), (radius, -half_height)], resolution),
        revolve(&[(radius, -half_height), (radius, half_height)], resolution),
        revolve(&[(radius, half_height), (0.0, half_height)], resolution),
    ])
}

/// A box about the origin: its eight corners (index `4 ix + 2 iy + iz`) and two triangles per
/// side.
pub(crate) fn cuboid(half: &Vector3<Real>) -> DisplayMesh {
    let mut vertices = Vec::with_capacity(8);
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                vertices.push(Point3::new(x * half.x, y * half.y, z * half.z));
            }
        }
    }
    let faces = vec![
        [0, 1, 3],
        [0, 3, 2], // x = -1
        [4, 6, 7],
        [4, 7, 5], // x = +1
        [0, 4, 5],
        [0, 5, 1], // y = -1
        [2, 3, 7],
        [2, 7, 6], // y = +1
        [0, 2, 6],
        [0, 6, 4], // z = -1
        [1, 5, 7],
        [1, 7, 3], // z = +1
    ];
    DisplayMesh { vertices, faces }
}

/// A square of half side `half_size` centred on `point` in the plane of unit `normal`, facing
/// along the normal (the free side of a half-space).
pub(crate) fn plane_patch(point: &Point3<Real>, normal: &Vector3<Real>, half_size: Real) -> DisplayMesh {
    let rotation = frame_along(normal);
    let (u, v) = (rotation.matrix().column(0) * half_size, rotation.matrix().column(1) * half_size);
    let vertices = vec![point - u - v, point + u - v, point + u + v, point - u + v];
    DisplayMesh { vertices, faces: vec![[0, 1, 2], [0, 2, 3]] }
}

/// A rotation whose third column is the unit vector `axis`.
fn frame_along(axis: &Vector3<Real>) -> Rotation3<Real> {
    let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let x = helper.cross(axis).normalize();
    let y = axis.cross(&x);
    Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, *axis]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Six times the signed volume.
    fn volume6(mesh: &DisplayMesh) -> Real {
        mesh.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| mesh.vertices[i as usize].coords);
                a.dot(&b.cross(&c))
            })
            .sum()
    }

    /// Every edge run once each way (vertices at equal coordinates merged).
    fn assert_closed(mesh: &DisplayMesh) {
        let key = |i: u32| mesh.vertices[i as usize].coords.map(|v| (v * 1e12).round() as i64);
        let mut edges = std::collections::HashMap::new();
        for f in &mesh.faces {
            for k in 0..3 {
                let (i, j) = (key(f[k]), key(f[(k + 1) % 3]));
                assert_ne!(i, j, "a degenerate face");
                *edges.entry((i, j)).or_insert(0) += 1;
            }
        }
        for ((i, j), count) in &edges {
            assert_eq!(*count, 1);
            assert_eq!(edges.get(&(*j, *i)), Some(&1));
        }
    }

    #[test]
    fn curved_meshes_are_closed_outward_and_inscribed() {
        let r = 0.1;
        let pi = std::f64::consts::PI;
        let s = sphere(r, 48);
        assert_eq!((s.vertices.len(), s.faces.len()), (2 + 23 * 48, 2 * 48 * 23));
        assert_closed(&s);
        let volume = volume6(&s) / 6.0;
        assert!(0.98 * 4.0 / 3.0 * pi * r.powi(3) < volume && volume < 4.0 / 3.0 * pi * r.powi(3));
        let (a, b) = (Point3::new(0.2, 0.3, 0.9), Point3::new(0.5, 0.3, 1.0));
        let c = capsule(&a, &b, 0.05, 64);
        assert_closed(&c);
        let length = (b - a).norm();
        let exact = pi * 0.05_f64.powi(2) * length + 4.0 / 3.0 * pi * 0.05_f64.powi(3);
        let volume = volume6(&c) / 6.0;
        assert!(0.99 * exact < volume && volume < exact, "{volume} {exact}");
        for v in &c.vertices {
            let t = ((v - a).dot(&(b - a)) / length.powi(2)).clamp(0.0, 1.0);
            assert!(((v - (a + (b - a) * t)).norm() - 0.05).abs() < 1e-12);
        }
        let y = cylinder(0.1, 0.5, 64);
        assert_closed(&y);
        let volume = volume6(&y) / 6.0;
        assert!(0.99 * pi * 0.01 < volume && volume < pi * 0.01);
        // A sphere of radius zero is a point: no faces.
        assert!(sphere(0.0, 24).faces.is_empty());
    }

    #[test]
    fn a_box_is_its_corners_and_a_patch_faces_along_its_normal() {
        let b = cuboid(&Vector3::new(0.1, 0.2, 0.3));
        assert_closed(&b);
        assert!((volume6(&b) / 6.0 - 8.0 * 0.1 * 0.2 * 0.3).abs() < 1e-15);
        let normal = Vector3::new(0.0, 0.6, 0.8);
        let p = plane_patch(&Point3::new(0.0, 0.0, 0.2), &normal, 0.5);
        let [a, b, c] = p.faces[0].map(|i| p.vertices[i as usize]);
        assert!(((b - a).cross(&(c - a)).normalize() - normal).norm() < 1e-15);
        assert!(((p.vertices[0] - p.vertices[1]).norm() - 1.0).abs() < 1e-15);
    }
}
