//! Triangle meshes from STL (binary or ASCII, through `stl_io`) and Wavefront OBJ (through
//! `tobj`) files.

use std::path::Path;

use nalgebra::{Isometry3, Point3};

use super::shape::{ShapeProblem, TriMesh};
use crate::math::Real;

impl TriMesh {
    /// Reads a mesh from an `.stl` or `.obj` file (chosen by the extension, case-insensitive),
    /// with every coordinate multiplied by `scale` (e.g. 0.001 for a file in millimetres), then
    /// placed by `pose`. OBJ faces with more than three corners are triangulated; all the file's
    /// models are merged into one mesh.
    ///
    /// # Errors
    /// A [`ShapeProblem`] on the field `file` when the file cannot be read or parsed, has another
    /// extension, or holds no triangle; on `scale` when the scale is not finite and > 0.
    pub fn from_file(path: &Path, pose: Isometry3<Real>, solid: bool, scale: Real) -> Result<Self, ShapeProblem> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ShapeProblem::new("scale", format!("must be finite and > 0, got {scale}")));
        }
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let (vertices, faces) = match extension.as_deref() {
            Some("stl") => read_stl(path)?,
            Some("obj") => read_obj(path)?,
            _ => {
                return Err(ShapeProblem::new(
                    "file",
                    format!("`{}` is neither an .stl nor an .obj file", path.display()),
                ));
            }
        };
        if faces.is_empty() {
            return Err(ShapeProblem::new("file", format!("`{}` holds no triangle", path.display())));
        }
        let vertices = vertices.into_iter().map(|p| p * scale).collect();
        Ok(TriMesh::new(vertices, faces, pose, solid))
    }
}

type Mesh = (Vec<Point3<Real>>, Vec<[u32; 3]>);

fn cannot_read(path: &Path, reason: impl std::fmt::Display) -> ShapeProblem {
    ShapeProblem::new("file", format!("cannot read `{}`: {reason}", path.display()))
}

fn index(path: &Path, i: usize) -> Result<u32, ShapeProblem> {
    u32::try_from(i).map_err(|_| cannot_read(path, "more than 2^32 vertices"))
}

fn read_stl(path: &Path) -> Result<Mesh, ShapeProblem> {
    let mut file = std::fs::File::open(path).map_err(|e| cannot_read(path, e))?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| cannot_read(path, e))?;
    let vertices = mesh.vertices.iter().map(|v| Point3::new(v[0] as Real, v[1] as Real, v[2] as Real)).collect();
    let faces = mesh
        .faces
        .iter()
        .map(|f| Ok([index(path, f.vertices[0])?, index(path, f.vertices[1])?, index(path, f.vertices[2])?]))
        .collect::<Result<_, ShapeProblem>>()?;
    Ok((vertices, faces))
}

fn read_obj(path: &Path) -> Result<Mesh, ShapeProblem> {
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ..tobj::LoadOptions::default() };
    let (models, _materials) = tobj::load_obj(path, &options).map_err(|e| cannot_read(path, e))?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for model in models {
        let mesh = model.mesh;
        let offset = vertices.len();
        vertices.extend(mesh.positions.chunks_exact(3).map(|c| Point3::new(c[0] as Real, c[1] as Real, c[2] as Real)));
        for face in mesh.indices.chunks_exact(3) {
            faces.push([
                index(path, offset + face[0] as usize)?,
                index(path, offset + face[1] as usize)?,
                index(path, offset + face[2] as usize)?,
            ]);
        }
    }
    Ok((vertices, faces))
}
