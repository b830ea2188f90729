//! A scene: a list of obstacles, and its JSON format.
//!
//! ```json
//! {"format": "rnnik-scene", "version": 1, "obstacles": [
//!   {"type": "box", "name": "table", "half_extents": [0.4, 0.6, 0.02],
//!    "pose": {"position": [0.6, 0.0, 0.3], "quat_wxyz": [1, 0, 0, 0]}},
//!   {"type": "trimesh", "name": "fixture", "file": "fixture.stl", "scale": 0.001, "solid": true}
//! ]}
//! ```
//! One object per obstacle with the constructor's fields: `sphere` (`center`, `radius`),
//! `capsule` (`a`, `b`, `radius`), `half_space` (`point`, `normal`), `box` (`half_extents`,
//! `pose`), `cylinder` (`radius`, `half_height`, `pose`), `convex_hull` (`points`, `pose`),
//! `trimesh` (`vertices` and `faces` inline, or `file` relative to the scene's folder with an
//! optional `scale`; `pose`; `solid`, default true). `name` is optional everywhere, `pose` too
//! (identity; `position` defaults to the origin, `quat_wxyz` to no rotation). Unknown types and
//! fields are refused, naming them. A leading UTF-8 byte order mark is skipped.
//!
//! A mesh `file` must lie inside the scene's folder once resolved (`..`, absolute paths and
//! symbolic links that lead elsewhere are refused), so a scene received from elsewhere reads
//! nothing else on the machine; [`SceneOptions::allow_outside`] lifts this. Scene and mesh files
//! are read only when they are regular files of at most [`super::MAX_FILE_BYTES`].

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};

use super::mesh_file::read_capped;
use super::obstacle::Obstacle;
use super::shapes::{Shape, ShapeProblem};
use crate::error::InputError;
use crate::math::{Real, quaternion_wxyz};

/// The `format` field of a scene document.
pub const SCENE_FORMAT: &str = "rnnik-scene";
/// The scene format version this build reads and writes.
pub const SCENE_VERSION: u64 = 1;

/// How a scene's mesh files are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SceneOptions {
    /// Whether a mesh `file` may lie outside the scene's folder (default false: a path that
    /// leaves it, through `..`, as an absolute path or through a symbolic link, is refused).
    pub allow_outside: bool,
}

/// A list of obstacles, read from and written to JSON.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Scene {
    /// The obstacles, in order.
    pub obstacles: Vec<Obstacle>,
}

impl Scene {
    /// A scene of `obstacles`, each validated.
    ///
    /// # Errors
    /// [`InputError::InvalidShape`] for the first invalid obstacle.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Self, InputError> {
        for (index, obstacle) in obstacles.iter().enumerate() {
            obstacle.validate(index)?;
        }
        Ok(Self { obstacles })
    }

    /// Reads a scene from JSON text; mesh files named in it are found relative to `base_dir`
    /// and must lie inside it (see [`Scene::from_json_with`] to allow others).
    ///
    /// # Errors
    /// As [`Scene::from_json_with`].
    pub fn from_json(text: &str, base_dir: &Path) -> Result<Self, InputError> {
        Self::from_json_with(text, base_dir, SceneOptions::default())
    }

    /// Reads a scene from JSON text; mesh files named in it are found relative to `base_dir`,
    /// and confined to it unless `options` allow otherwise.
    ///
    /// # Errors
    /// [`InputError::Scene`] when the text is not a scene document; [`InputError::InvalidShape`]
    /// naming the obstacle and field for an unknown type or field, a wrong value, a mesh file
    /// that cannot be read or lies outside `base_dir`, or an obstacle that fails validation.
    pub fn from_json_with(text: &str, base_dir: &Path, options: SceneOptions) -> Result<Self, InputError> {
        let scene = |reason: String| InputError::Scene { reason };
        // Editors on some systems start UTF-8 files with a byte order mark; JSON itself has none.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let document: Value = serde_json::from_str(text).map_err(|e| scene(format!("not JSON: {e}")))?;
        let Value::Object(document) = document else {
            return Err(scene("the document must be a JSON object".into()));
        };
        for key in document.keys() {
            if !matches!(key.as_str(), "format" | "version" | "obstacles") {
                return Err(scene(format!("unknown field `{key}` (known: format, version, obstacles)")));
            }
        }
        match document.get("format") {
            Some(Value::String(format)) if format == SCENE_FORMAT => {}
            other => return Err(scene(format!("`format` must be \"{SCENE_FORMAT}\", {}", found(other)))),
        }
        match document.get("version") {
            Some(version) if version.as_u64() == Some(SCENE_VERSION) => {}
            Some(version @ Value::Number(n)) if n.as_f64() == Some(SCENE_VERSION as Real) => {
                let reason =
                    format!("`version` must be the integer {SCENE_VERSION}, got {version}: write {SCENE_VERSION}");
                return Err(scene(reason));
            }
            Some(version @ Value::Number(_)) => {
                let reason = format!("`version` {version} is not one this build reads (it reads {SCENE_VERSION})");
                return Err(scene(reason));
            }
            other => return Err(scene(format!("`version` must be the integer {SCENE_VERSION}, {}", found(other)))),
        }
        let items = match document.get("obstacles") {
            Some(Value::Array(items)) => items,
            other => return Err(scene(format!("`obstacles` must be a list, {}", found(other)))),
        };
        let base = MeshFolder { dir: base_dir, options };
        let obstacles = items
            .iter()
            .enumerate()
            .map(|(index, item)| read_obstacle(index, item, &base))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(obstacles)
    }

    /// Reads a scene file; relative mesh files are found next to it and must lie in its folder
    /// (see [`Scene::load_with`]).
    ///
    /// # Errors
    /// As [`Scene::load_with`].
    pub fn load(path: &Path) -> Result<Self, InputError> {
        Self::load_with(path, SceneOptions::default())
    }

    /// Reads a scene file (a regular file of at most [`super::MAX_FILE_BYTES`]); relative mesh
    /// files are found next to it, and confined to its folder unless `options` allow otherwise.
    ///
    /// # Errors
    /// [`InputError::Scene`] when the file cannot be read or is not UTF-8 text, else as
    /// [`Scene::from_json_with`].
    pub fn load_with(path: &Path, options: SceneOptions) -> Result<Self, InputError> {
        let cannot =
            |reason: String| InputError::Scene { reason: format!("cannot read `{}`: {reason}", path.display()) };
        let bytes = read_capped(path).map_err(cannot)?;
        let text = String::from_utf8(bytes).map_err(|e| cannot(format!("it is not UTF-8 text ({e})")))?;
        let folder = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent,
            _ => Path::new("."),
        };
        Self::from_json_with(&text, folder, options)
    }

    /// The scene as JSON text (meshes inline), which [`Scene::from_json`] reads back equal.
    pub fn to_json(&self) -> String {
        let obstacles: Vec<Value> = self.obstacles.iter().map(write_obstacle).collect();
        let document = json!({"format": SCENE_FORMAT, "version": SCENE_VERSION, "obstacles": obstacles});
        serde_json::to_string_pretty(&document).unwrap_or_default()
    }
}

/// What a document holds where a value was wanted, for messages: `it is missing` or `got <JSON>`.
fn found(value: Option<&Value>) -> String {
    match value {
        None => "but it is missing".to_string(),
        Some(value) => {
            let mut text = value.to_string();
            if text.chars().count() > 60 {
                text = text.chars().take(57).collect::<String>() + "...";
            }
            format!("got {text}")
        }
    }
}

/// The folder a scene's mesh files are resolved against, and whether they may leave it.
pub(crate) struct MeshFolder<'a> {
    dir: &'a Path,
    options: SceneOptions,
}

impl MeshFolder<'_> {
    /// The file `name` names: relative to the folder, and inside it unless allowed elsewhere.
    pub(crate) fn resolve(&self, name: &str) -> Result<PathBuf, ShapeProblem> {
        let path = self.dir.join(name);
        if self.options.allow_outside {
            return Ok(path);
        }
        let problem = |reason: String| ShapeProblem::new("file", reason);
        let folder = std::fs::canonicalize(self.dir).map_err(|e| {
            problem(format!("`{name}`: the scene's folder `{}` cannot be resolved: {e}", self.dir.display()))
        })?;
        let resolved =
            std::fs::canonicalize(&path).map_err(|e| problem(format!("cannot read `{}`: {e}", path.display())))?;
        if !resolved.starts_with(&folder) {
            return Err(problem(format!(
                "`{name}` leads outside the scene's folder `{}` (to `{}`): mesh files must lie in that folder unless \
                 outside paths are allowed (allow_outside)",
                folder.display(),
                resolved.display()
            )));
        }
        // The name as given, so that its extension (not a link target's) picks the reader.
        Ok(path)
    }
}

/// A pose as scenes write it: `{"position": [x, y, z], "quat_wxyz": [w, x, y, z]}`.
pub(crate) fn pose_json(pose: &Isometry3<Real>) -> Value {
    let q = pose.rotation.quaternion();
    json!({"position": pose.translation.vector.as_slice(), "quat_wxyz": [q.w, q.i, q.j, q.k]})
}

/// Points as a list of `[x, y, z]`.
pub(crate) fn points_json(points: &[Point3<Real>]) -> Value {
    Value::Array(points.iter().map(|p| json!([p.x, p.y, p.z])).collect())
}

fn write_obstacle(obstacle: &Obstacle) -> Value {
    let mut value = obstacle.shape().write_json();
    if let Value::Object(map) = &mut value {
        let mut head = Map::new();
        head.insert("type".into(), json!(obstacle.kind()));
        if let Some(name) = obstacle.name() {
            head.insert("name".into(), json!(name));
        }
        head.append(map);
        return Value::Object(head);
    }
    value
}

/// The fields of one obstacle object, each read with a message naming it.
pub(crate) struct Fields<'a> {
    map: &'a Map<String, Value>,
}

impl Fields<'_> {
    /// Whether the object has the field `key`.
    pub(crate) fn contains(&self, key: &str) -> bool {
        self.map.contains_key(key)
    }

    /// The field `key` if present and not null.
    pub(crate) fn optional<T: DeserializeOwned>(&self, key: &str) -> Result<Option<T>, ShapeProblem> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(value) => serde_json::from_value(value.clone())
                .map(Some)
                .map_err(|e| ShapeProblem::new(key, format!("is invalid: {e}"))),
        }
    }

    /// The field `key`, which must be present.
    pub(crate) fn required<T: DeserializeOwned>(&self, key: &str) -> Result<T, ShapeProblem> {
        self.optional(key)?.ok_or_else(|| ShapeProblem::new(key, "is missing"))
    }

    /// The field `key` as a point `[x, y, z]`.
    pub(crate) fn point(&self, key: &str) -> Result<Point3<Real>, ShapeProblem> {
        Ok(Point3::from(self.required::<[Real; 3]>(key)?))
    }

    /// The field `key` as a list of points.
    pub(crate) fn points(&self, key: &str) -> Result<Vec<Point3<Real>>, ShapeProblem> {
        Ok(self.required::<Vec<[Real; 3]>>(key)?.into_iter().map(Point3::from).collect())
    }

    /// The field `pose` (identity when absent).
    pub(crate) fn pose(&self) -> Result<Isometry3<Real>, ShapeProblem> {
        let Some(pose) = self.optional::<Map<String, Value>>("pose")? else {
            return Ok(Isometry3::identity());
        };
        if let Some(key) = pose.keys().find(|k| !matches!(k.as_str(), "position" | "quat_wxyz")) {
            return Err(ShapeProblem::new(
                &format!("pose.{key}"),
                "is not a field of a pose (known: position, quat_wxyz)",
            ));
        }
        let fields = Fields { map: &pose };
        let position = fields.optional::<[Real; 3]>("position")?.unwrap_or_default();
        let rotation = match fields.optional::<[Real; 4]>("quat_wxyz")? {
            Some(wxyz) => {
                let checked = quaternion_wxyz(wxyz).map_err(|e| ShapeProblem::new("pose.quat_wxyz", e.to_string()))?;
                // A quaternion written by `to_json` is unit to rounding: kept bit for bit.
                let raw = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
                if (raw.norm() - 1.0).abs() <= 4.0 * Real::EPSILON {
                    UnitQuaternion::new_unchecked(raw)
                } else {
                    checked
                }
            }
            None => UnitQuaternion::identity(),
        };
        Ok(Isometry3::from_parts(Translation3::from(Vector3::from(position)), rotation))
    }
}

fn read_obstacle(index: usize, item: &Value, base_dir: &MeshFolder<'_>) -> Result<Obstacle, InputError> {
    let fail = |name: Option<String>, kind: &'static str, problem: ShapeProblem| InputError::InvalidShape {
        index: Some(index),
        name,
        kind,
        field: problem.field,
        reason: problem.reason,
    };
    let Value::Object(map) = item else {
        return Err(fail(None, "obstacle", ShapeProblem::new("type", "the obstacle must be a JSON object")));
    };
    let fields = Fields { map };
    let name: Option<String> = fields.optional("name").map_err(|p| fail(None, "obstacle", p))?;
    let kind: String = fields.required("type").map_err(|p| fail(name.clone(), "obstacle", p))?;
    let Some((label, known)) = Shape::scene_fields(&kind) else {
        let types = Shape::KINDS.join(", ");
        let problem = ShapeProblem::new("type", format!("`{kind}` is not an obstacle type (known: {types})"));
        return Err(fail(name, "obstacle", problem));
    };
    let shape = read_shape(label, &fields, known, base_dir).map_err(|problem| fail(name.clone(), label, problem))?;
    let obstacle = Obstacle::new(shape);
    Ok(match name {
        Some(name) => obstacle.with_name(name),
        None => obstacle,
    })
}

/// Reads a shape of the type `label` after refusing any field it does not take.
fn read_shape(
    label: &'static str,
    fields: &Fields<'_>,
    known: &[&str],
    base_dir: &MeshFolder<'_>,
) -> Result<Shape, ShapeProblem> {
    if let Some(key) =
        fields.map.keys().find(|k| !matches!(k.as_str(), "type" | "name") && !known.contains(&k.as_str()))
    {
        let reason = format!("is not a field of a {label} (known: name, {})", known.join(", "));
        return Err(ShapeProblem::new(key, reason));
    }
    Shape::read_json(label, fields, base_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRAHEDRON: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rnnik-scene-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("scene/meshes")).unwrap();
        dir
    }

    fn mesh_scene(file: &str) -> String {
        let file = serde_json::to_string(file).unwrap();
        format!(r#"{{"format": "rnnik-scene", "version": 1, "obstacles": [{{"type": "trimesh", "file": {file}}}]}}"#)
    }

    fn load(dir: &Path, file: &str, options: SceneOptions) -> Result<Scene, InputError> {
        std::fs::write(dir.join("scene/scene.json"), mesh_scene(file)).unwrap();
        Scene::load_with(&dir.join("scene/scene.json"), options)
    }

    fn file_reason(result: Result<Scene, InputError>) -> String {
        match result {
            Err(InputError::InvalidShape { field, reason, .. }) if field == "file" => reason,
            other => panic!("expected a `file` error, got {other:?}"),
        }
    }

    #[test]
    fn mesh_files_outside_the_scene_folder_are_refused_unless_allowed() {
        let dir = scratch("confined");
        std::fs::write(dir.join("outside.obj"), TETRAHEDRON).unwrap();
        std::fs::write(dir.join("scene/meshes/part.obj"), TETRAHEDRON).unwrap();
        let confined = SceneOptions::default();
        assert_eq!(load(&dir, "meshes/part.obj", confined).unwrap().obstacles.len(), 1);
        assert_eq!(load(&dir, "meshes/../meshes/part.obj", confined).unwrap().obstacles.len(), 1);
        let outside = dir.join("outside.obj");
        let mut leaving = vec!["../outside.obj".to_string(), outside.display().to_string()];
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&outside, dir.join("scene/meshes/link.obj")).unwrap();
            leaving.push("meshes/link.obj".into());
        }
        for file in &leaving {
            let reason = file_reason(load(&dir, file, confined));
            assert!(
                reason.contains("leads outside the scene's folder") && reason.contains("allow_outside"),
                "{reason}"
            );
            let allowed = load(&dir, file, SceneOptions { allow_outside: true });
            assert_eq!(allowed.unwrap().obstacles.len(), 1, "{file}");
        }
        // from_json confines to its base_dir the same way.
        let text = mesh_scene("../outside.obj");
        assert!(file_reason(Scene::from_json(&text, &dir.join("scene"))).contains("leads outside"));
    }

    #[cfg(unix)]
    #[test]
    fn a_scene_file_that_is_a_device_is_refused() {
        let dir = scratch("device");
        std::os::unix::fs::symlink("/dev/zero", dir.join("scene/zero.json")).unwrap();
        match Scene::load(&dir.join("scene/zero.json")) {
            Err(InputError::Scene { reason }) => assert!(reason.contains("not a regular file"), "{reason}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let text = "\u{feff}{\"format\": \"rnnik-scene\", \"version\": 1, \"obstacles\": []}";
        assert_eq!(Scene::from_json(text, Path::new(".")), Ok(Scene::default()));
        let dir = scratch("bom");
        std::fs::write(dir.join("scene/bom.json"), text).unwrap();
        assert_eq!(Scene::load(&dir.join("scene/bom.json")), Ok(Scene::default()));
    }

    fn document_error(document: &str) -> String {
        match Scene::from_json(document, Path::new(".")) {
            Err(InputError::Scene { reason }) => reason,
            other => panic!("expected a scene error, got {other:?}"),
        }
    }

    #[test]
    fn document_errors_are_plain_sentences() {
        let cases = [
            (
                r#"{"format": "rnnik-scene", "version": 1.0, "obstacles": []}"#,
                "`version` must be the integer 1, got 1.0: write 1",
            ),
            (
                r#"{"format": "rnnik-scene", "version": 2, "obstacles": []}"#,
                "`version` 2 is not one this build reads (it reads 1)",
            ),
            (
                r#"{"format": "rnnik-scene", "version": "1", "obstacles": []}"#,
                "`version` must be the integer 1, got \"1\"",
            ),
            (r#"{"format": "rnnik-scene", "obstacles": []}"#, "`version` must be the integer 1, but it is missing"),
            (
                r#"{"format": "scene", "version": 1, "obstacles": []}"#,
                "`format` must be \"rnnik-scene\", got \"scene\"",
            ),
            (r#"{"version": 1, "obstacles": []}"#, "`format` must be \"rnnik-scene\", but it is missing"),
            (r#"{"format": "rnnik-scene", "version": 1, "obstacles": {}}"#, "`obstacles` must be a list, got {}"),
        ];
        for (document, expected) in cases {
            let reason = document_error(document);
            assert_eq!(reason, expected);
            assert!(!reason.contains("Some(") && !reason.contains("None"), "{reason}");
        }
    }
}
