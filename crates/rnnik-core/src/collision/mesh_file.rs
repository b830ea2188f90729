//! Triangle meshes from STL (binary or ASCII, through `stl_io`) and Wavefront OBJ (through
//! `tobj`) files, and the capped reading of any file a user names.

use std::io::Read;
use std::path::Path;

use nalgebra::{Isometry3, Point3};

use super::shapes::{ShapeProblem, TriMesh};
use crate::math::Real;

/// Largest file read as a mesh or a scene (bytes): 256 MiB, several million triangles.
///
/// Checked from the file's metadata before it is opened and enforced while reading, so a file
/// that grows, or a device that never ends, stops at the cap.
pub const MAX_FILE_BYTES: u64 = 256 * 1024 * 1024;

/// Reads at most [`MAX_FILE_BYTES`] of a regular file (a symbolic link to one is followed).
///
/// Devices, pipes and folders are refused before they are opened: `/dev/zero` would fill the
/// memory, `/dev/urandom` never end, and opening a pipe blocks until someone writes to it.
///
/// # Errors
/// Why the file was refused or could not be read, as a sentence fragment.
pub(crate) fn read_capped(path: &Path) -> Result<Vec<u8>, String> {
    let metadata = std::fs::metadata(path).map_err(|e| e.to_string())?;
    check_metadata(&metadata)?;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    // The path may have been swapped for something else between the two looks.
    check_metadata(&file.metadata().map_err(|e| e.to_string())?)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(None));
    }
    Ok(bytes)
}

fn check_metadata(metadata: &std::fs::Metadata) -> Result<(), String> {
    if !metadata.is_file() {
        let what = if metadata.is_dir() { "a folder" } else { "not a regular file (a device, a pipe or a socket)" };
        return Err(format!("it is {what}"));
    }
    if metadata.len() > MAX_FILE_BYTES {
        return Err(too_large(Some(metadata.len())));
    }
    Ok(())
}

fn too_large(len: Option<u64>) -> String {
    let size = len.map_or_else(|| "more".to_string(), |n| format!("{n}"));
    format!("it holds {size} bytes, beyond the cap of {MAX_FILE_BYTES} bytes (256 MiB)")
}

impl TriMesh {
    /// Reads a mesh from an `.stl` or `.obj` file (chosen by the extension, case-insensitive),
    /// with every coordinate multiplied by `scale` (e.g. 0.001 for a file in millimetres), then
    /// placed by `pose`. OBJ faces with more than three corners are triangulated; all the file's
    /// models are merged into one mesh.
    ///
    /// Only regular files (or links to them) of at most [`MAX_FILE_BYTES`] are read. An OBJ
    /// file's `mtllib` lines are ignored: no other file is opened.
    ///
    /// # Errors
    /// A [`ShapeProblem`] on the field `file` when the file cannot be read or parsed, is not a
    /// regular file, is larger than the cap, has another extension, or holds no triangle; on
    /// `scale` when the scale is not finite and > 0.
    pub fn from_file(path: &Path, pose: Isometry3<Real>, solid: bool, scale: Real) -> Result<Self, ShapeProblem> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ShapeProblem::new("scale", format!("must be finite and > 0, got {scale}")));
        }
        let extension = path.extension().and_then(|e| e.to_str()).unwrap_or_default();
        if !["stl", "obj"].contains(&extension.to_ascii_lowercase().as_str()) {
            return Err(ShapeProblem::new("file", format!("`{}` is neither an .stl nor an .obj file", path.display())));
        }
        let bytes = read_capped(path).map_err(|e| cannot_read(&path.display(), e))?;
        Self::from_bytes(&bytes, extension, &path.display().to_string(), pose, solid, scale)
    }

    /// Reads a mesh from the bytes of an STL or OBJ file (`format` is `"stl"` or `"obj"`,
    /// case-insensitive), as [`TriMesh::from_file`] reads a file; `name` names it in errors.
    ///
    /// # Errors
    /// As [`TriMesh::from_file`], the file being `name`.
    pub fn from_bytes(
        bytes: &[u8],
        format: &str,
        name: &str,
        pose: Isometry3<Real>,
        solid: bool,
        scale: Real,
    ) -> Result<Self, ShapeProblem> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ShapeProblem::new("scale", format!("must be finite and > 0, got {scale}")));
        }
        let (vertices, faces) = match format.to_ascii_lowercase().as_str() {
            "stl" => read_stl(bytes, name)?,
            "obj" => read_obj(bytes, name)?,
            _ => return Err(ShapeProblem::new("file", format!("`{name}` is neither an .stl nor an .obj file"))),
        };
        if faces.is_empty() {
            return Err(ShapeProblem::new("file", format!("`{name}` holds no triangle")));
        }
        let vertices = vertices.into_iter().map(|p| p * scale).collect();
        Ok(TriMesh::new(vertices, faces, pose, solid))
    }
}

type Mesh = (Vec<Point3<Real>>, Vec<[u32; 3]>);

fn cannot_read(name: &dyn std::fmt::Display, reason: impl std::fmt::Display) -> ShapeProblem {
    ShapeProblem::new("file", format!("cannot read `{name}`: {reason}"))
}

fn index(path: &str, i: usize) -> Result<u32, ShapeProblem> {
    u32::try_from(i).map_err(|_| cannot_read(&path, "more than 2^32 vertices"))
}

fn read_stl(bytes: &[u8], path: &str) -> Result<Mesh, ShapeProblem> {
    let mesh = stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(|e| cannot_read(&path, e))?;
    let vertices = mesh.vertices.iter().map(|v| Point3::new(v[0] as Real, v[1] as Real, v[2] as Real)).collect();
    let faces = mesh
        .faces
        .iter()
        .map(|f| Ok([index(path, f.vertices[0])?, index(path, f.vertices[1])?, index(path, f.vertices[2])?]))
        .collect::<Result<_, ShapeProblem>>()?;
    Ok((vertices, faces))
}

fn read_obj(mut bytes: &[u8], path: &str) -> Result<Mesh, ShapeProblem> {
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ..tobj::LoadOptions::default() };
    // Materials are not used; a loader that opens nothing keeps `mtllib` from reading other files.
    let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
    let (models, _materials) =
        tobj::load_obj_buf(&mut bytes, &options, no_materials).map_err(|e| cannot_read(&path, e))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("rnnik-mesh-file-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    const TETRAHEDRON: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    fn read(path: &Path) -> Result<TriMesh, ShapeProblem> {
        TriMesh::from_file(path, Isometry3::identity(), true, 1.0)
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_before_they_are_read() {
        // /dev/zero used to fill the memory and abort; /dev/urandom used to read forever.
        let dir = scratch("devices");
        for device in ["/dev/zero", "/dev/urandom"] {
            let link = dir.join(format!("{}.stl", device.trim_start_matches("/dev/")));
            std::os::unix::fs::symlink(device, &link).unwrap();
            let problem = read(&link).unwrap_err();
            assert_eq!(problem.field, "file");
            assert!(problem.reason.contains("not a regular file"), "{}", problem.reason);
        }
    }

    #[test]
    fn folders_and_files_over_the_cap_are_refused() {
        let dir = scratch("cap");
        let folder = dir.join("folder.obj");
        std::fs::create_dir(&folder).unwrap();
        assert!(read(&folder).unwrap_err().reason.contains("a folder"));
        // Sparse: the size is in the metadata, no disk is used.
        let big = dir.join("big.stl");
        std::fs::File::create(&big).unwrap().set_len(MAX_FILE_BYTES + 1).unwrap();
        let problem = read(&big).unwrap_err();
        assert!(problem.reason.contains("beyond the cap of 268435456 bytes"), "{}", problem.reason);
        std::fs::File::create(&big).unwrap().set_len(1000).unwrap();
        assert_eq!(read_capped(&big).map(|b| b.len()), Ok(1000));
    }

    #[cfg(unix)]
    #[test]
    fn a_link_to_a_regular_file_is_read_and_mtllib_opens_nothing() {
        let dir = scratch("link");
        let target = dir.join("target.obj");
        // A material library naming a device: the old reader opened it.
        std::fs::write(&target, format!("mtllib /dev/zero\n{TETRAHEDRON}")).unwrap();
        let link = dir.join("link.obj");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let mesh = read(&link).unwrap();
        assert_eq!((mesh.vertices.len(), mesh.faces.len()), (4, 4));
    }
}
