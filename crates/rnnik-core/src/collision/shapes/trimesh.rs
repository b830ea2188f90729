//! A triangle mesh, solid or a surface only, placed by a pose.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::{SharedShape, TriMeshFlags};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{DisplayMesh, ParryShape, ShapeKind, ShapeProblem, check_points, check_pose, sphere_around};
use crate::collision::parry::{MeshGeometry, mesh_proximity, pose_to_parry, to_parry};
use crate::collision::scene::{Fields, MeshFolder, points_json, pose_json};
use crate::collision::segment::Proximity;
use crate::math::Real;

/// A triangle mesh (m, shape frame), placed by `pose`.
///
/// With `solid = true` the mesh must be closed and consistently oriented with outward normals
/// (every edge shared by exactly two faces that run it in opposite directions, positive enclosed
/// volume): it is then a solid and clearances are signed (negative inside). With `solid = false`
/// any mesh is accepted and the clearance is to its surface only, so a link wholly inside an open
/// mesh is not detected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Vertex positions (m, shape frame).
    pub vertices: Arc<[Point3<Real>]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub faces: Arc<[[u32; 3]]>,
    /// World from shape frame.
    pub pose: Isometry3<Real>,
    /// Whether the mesh bounds a solid (see the type's documentation).
    pub solid: bool,
}

impl TriMesh {
    /// A mesh of `vertices` (m) and `faces`, placed by `pose`, solid or surface only.
    pub fn new(vertices: Vec<Point3<Real>>, faces: Vec<[u32; 3]>, pose: Isometry3<Real>, solid: bool) -> Self {
        Self { vertices: vertices.into(), faces: faces.into(), pose, solid }
    }
}

impl ShapeKind for TriMesh {
    const KIND: &'static str = "trimesh";
    const FIELDS: &'static [&'static str] = &["vertices", "faces", "file", "scale", "pose", "solid"];
    type Built = (Arc<MeshGeometry>, Pose);

    fn check(&self) -> Result<(), ShapeProblem> {
        check_points("vertices", &self.vertices)?;
        check_pose(&self.pose)?;
        check_faces(self)?;
        if self.solid { check_closed(self) } else { Ok(()) }
    }

    fn build(&self) -> Result<Self::Built, ShapeProblem> {
        let mesh = MeshGeometry::new(&self.vertices, &self.faces, self.solid)?;
        Ok((Arc::new(mesh), pose_to_parry(&self.pose)))
    }

    /// Around the vertices that faces use.
    fn bounding_sphere(&self) -> (Point3<Real>, Real) {
        let used = self.faces.iter().flatten().filter_map(|&i| self.vertices.get(i as usize));
        sphere_around(used.map(|p| self.pose * p))
    }

    #[inline]
    fn proximity(&self, built: &Self::Built, a: &Point3<Real>, b: &Point3<Real>, link_radius: Real) -> Proximity {
        mesh_proximity(a, b, link_radius, &built.0, &built.1, self.solid)
    }

    /// Inline `vertices` and `faces`, or a `file` (STL, OBJ) relative to the scene's folder with
    /// an optional `scale`; `solid` defaults to true.
    fn read_json(fields: &Fields<'_>, files: &MeshFolder<'_>) -> Result<Self, ShapeProblem> {
        let pose = fields.pose()?;
        let solid = fields.optional::<bool>("solid")?.unwrap_or(true);
        match fields.optional::<String>("file")? {
            Some(file) => {
                if let Some(key) = ["vertices", "faces"].into_iter().find(|k| fields.contains(k)) {
                    return Err(ShapeProblem::new(key, "cannot be given together with `file`"));
                }
                let scale = fields.optional::<Real>("scale")?.unwrap_or(1.0);
                TriMesh::from_file(&files.resolve(&file)?, pose, solid, scale)
            }
            None => {
                if fields.contains("scale") {
                    return Err(ShapeProblem::new("scale", "only applies to a mesh read from a `file`"));
                }
                Ok(TriMesh::new(fields.points("vertices")?, fields.required("faces")?, pose, solid))
            }
        }
    }

    /// Meshes inline.
    fn write_json(&self) -> Value {
        json!({
            "vertices": points_json(&self.vertices),
            "faces": self.faces.iter().map(|f| f.to_vec()).collect::<Vec<_>>(),
            "pose": pose_json(&self.pose),
            "solid": self.solid,
        })
    }

    fn display_mesh(&self, _: usize, _: Real) -> DisplayMesh {
        DisplayMesh { vertices: self.vertices.iter().map(|p| self.pose * p).collect(), faces: self.faces.to_vec() }
    }

    fn parry_shape(&self) -> Result<ParryShape, ShapeProblem> {
        let flags = if self.solid {
            TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES
        } else {
            TriMeshFlags::empty()
        };
        let points = self.vertices.iter().map(|p| to_parry(&p.coords)).collect();
        let shape = SharedShape::trimesh_with_flags(points, self.faces.to_vec(), flags)
            .map_err(|e| ShapeProblem::new("faces", format!("parry refused the mesh: {e}")))?;
        Ok(ParryShape { kind: Self::KIND, shape, pose: self.pose })
    }
}

fn check_faces(mesh: &TriMesh) -> Result<(), ShapeProblem> {
    if mesh.faces.is_empty() {
        return Err(ShapeProblem::new("faces", "is empty: a mesh needs at least one triangle"));
    }
    let n = mesh.vertices.len();
    for (i, face) in mesh.faces.iter().enumerate() {
        if let Some(&v) = face.iter().find(|&&v| v as usize >= n) {
            return Err(ShapeProblem::new(
                "faces",
                format!("face {i} {face:?} indexes vertex {v}, but there are {n} vertices"),
            ));
        }
        if face[0] == face[1] || face[1] == face[2] || face[0] == face[2] {
            return Err(ShapeProblem::new("faces", format!("face {i} {face:?} repeats a vertex")));
        }
    }
    Ok(())
}

/// Closed and consistently oriented with outward normals, vertices at equal coordinates merged.
fn check_closed(mesh: &TriMesh) -> Result<(), ShapeProblem> {
    // Vertices at the same coordinates (seams of OBJ files, unindexed STL) are one vertex.
    let mut canonical: HashMap<[u64; 3], u32> = HashMap::new();
    let ids: Vec<u32> = mesh
        .vertices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = [p.x, p.y, p.z].map(|v| if v == 0.0 { 0 } else { v.to_bits() });
            *canonical.entry(key).or_insert(i as u32)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for face in mesh.faces.iter() {
        let f = face.map(|v| ids[v as usize]);
        for k in 0..3 {
            *edges.entry((f[k], f[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    let open = "the mesh is not closed and consistently oriented (pass solid=false to use it as a surface)";
    for (&(i, j), &count) in &edges {
        if count > 1 {
            return Err(ShapeProblem::new(
                "faces",
                format!("edge {i}-{j} is run in the same direction by {count} faces: {open}"),
            ));
        }
        if !edges.contains_key(&(j, i)) {
            return Err(ShapeProblem::new("faces", format!("edge {i}-{j} has no face on its other side: {open}")));
        }
    }
    // Divergence theorem: six times the enclosed volume, positive for outward normals.
    let volume6: Real = mesh
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| mesh.vertices[v as usize].coords);
            a.dot(&b.cross(&c))
        })
        .sum();
    if volume6.is_nan() || volume6 <= 0.0 {
        return Err(ShapeProblem::new(
            "faces",
            format!(
                "enclose a signed volume of {} m^3: the faces must wind counter-clockwise seen from outside",
                volume6 / 6.0
            ),
        ));
    }
    Ok(())
}
