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
//! fields are refused, naming them.

use std::path::Path;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};

use super::obstacle::Obstacle;
use super::shape::{Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, Shape, ShapeProblem, Sphere, TriMesh};
use crate::error::InputError;
use crate::math::{Real, quaternion_wxyz};

/// The `format` field of a scene document.
pub const SCENE_FORMAT: &str = "rnnik-scene";
/// The scene format version this build reads and writes.
pub const SCENE_VERSION: u64 = 1;

/// The obstacle types a scene may name, in the order of [`Shape`].
const TYPES: &str = "sphere, capsule, half_space, box, cylinder, convex_hull, trimesh";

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

    /// Reads a scene from JSON text; mesh files named in it are found relative to `base_dir`.
    ///
    /// # Errors
    /// [`InputError::Scene`] when the text is not a scene document; [`InputError::InvalidShape`]
    /// naming the obstacle and field for an unknown type or field, a wrong value, a mesh file
    /// that cannot be read, or an obstacle that fails validation.
    pub fn from_json(text: &str, base_dir: &Path) -> Result<Self, InputError> {
        let scene = |reason: String| InputError::Scene { reason };
        let document: Value = serde_json::from_str(text).map_err(|e| scene(format!("not JSON: {e}")))?;
        let Value::Object(document) = document else {
            return Err(scene("the document must be a JSON object".into()));
        };
        for key in document.keys() {
            if !matches!(key.as_str(), "format" | "version" | "obstacles") {
                return Err(scene(format!("unknown field `{key}` (known: format, version, obstacles)")));
            }
        }
        if document.get("format") != Some(&json!(SCENE_FORMAT)) {
            return Err(scene(format!("`format` must be \"{SCENE_FORMAT}\", got {:?}", document.get("format"))));
        }
        match document.get("version").and_then(Value::as_u64) {
            Some(SCENE_VERSION) => {}
            other => return Err(scene(format!("`version` must be {SCENE_VERSION}, got {other:?}"))),
        }
        let Some(Value::Array(items)) = document.get("obstacles") else {
            return Err(scene("`obstacles` must be a list".into()));
        };
        let obstacles = items
            .iter()
            .enumerate()
            .map(|(index, item)| read_obstacle(index, item, base_dir))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(obstacles)
    }

    /// Reads a scene file; relative mesh files are found next to it.
    ///
    /// # Errors
    /// [`InputError::Scene`] when the file cannot be read, else as [`Scene::from_json`].
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::Scene { reason: format!("cannot read `{}`: {e}", path.display()) })?;
        Self::from_json(&text, path.parent().unwrap_or_else(|| Path::new(".")))
    }

    /// The scene as JSON text (meshes inline), which [`Scene::from_json`] reads back equal.
    pub fn to_json(&self) -> String {
        let obstacles: Vec<Value> = self.obstacles.iter().map(write_obstacle).collect();
        let document = json!({"format": SCENE_FORMAT, "version": SCENE_VERSION, "obstacles": obstacles});
        serde_json::to_string_pretty(&document).unwrap_or_default()
    }
}

fn pose_json(pose: &Isometry3<Real>) -> Value {
    let q = pose.rotation.quaternion();
    json!({"position": pose.translation.vector.as_slice(), "quat_wxyz": [q.w, q.i, q.j, q.k]})
}

fn points_json(points: &[Point3<Real>]) -> Value {
    Value::Array(points.iter().map(|p| json!([p.x, p.y, p.z])).collect())
}

fn write_obstacle(obstacle: &Obstacle) -> Value {
    let mut value = match obstacle.shape() {
        Shape::Sphere(s) => json!({"center": s.center.coords.as_slice(), "radius": s.radius}),
        Shape::Capsule(c) => json!({"a": c.a.coords.as_slice(), "b": c.b.coords.as_slice(), "radius": c.radius}),
        Shape::HalfSpace(h) => json!({"point": h.point.coords.as_slice(), "normal": h.normal.as_slice()}),
        Shape::Box(b) => json!({"half_extents": b.half_extents.as_slice(), "pose": pose_json(&b.pose)}),
        Shape::Cylinder(c) => {
            json!({"radius": c.radius, "half_height": c.half_height, "pose": pose_json(&c.pose)})
        }
        Shape::ConvexHull(h) => json!({"points": points_json(&h.points), "pose": pose_json(&h.pose)}),
        Shape::TriMesh(m) => json!({
            "vertices": points_json(&m.vertices),
            "faces": m.faces.iter().map(|f| f.to_vec()).collect::<Vec<_>>(),
            "pose": pose_json(&m.pose),
            "solid": m.solid,
        }),
    };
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
struct Fields<'a> {
    map: &'a Map<String, Value>,
}

impl Fields<'_> {
    fn optional<T: DeserializeOwned>(&self, key: &str) -> Result<Option<T>, ShapeProblem> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(value) => serde_json::from_value(value.clone())
                .map(Some)
                .map_err(|e| ShapeProblem::new(key, format!("is invalid: {e}"))),
        }
    }

    fn required<T: DeserializeOwned>(&self, key: &str) -> Result<T, ShapeProblem> {
        self.optional(key)?.ok_or_else(|| ShapeProblem::new(key, "is missing"))
    }

    fn point(&self, key: &str) -> Result<Point3<Real>, ShapeProblem> {
        Ok(Point3::from(self.required::<[Real; 3]>(key)?))
    }

    fn points(&self, key: &str) -> Result<Vec<Point3<Real>>, ShapeProblem> {
        Ok(self.required::<Vec<[Real; 3]>>(key)?.into_iter().map(Point3::from).collect())
    }

    fn pose(&self) -> Result<Isometry3<Real>, ShapeProblem> {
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

/// The fields each type takes besides `type` and `name`.
fn known_fields(kind: &str) -> Option<&'static [&'static str]> {
    Some(match kind {
        "sphere" => &["center", "radius"],
        "capsule" => &["a", "b", "radius"],
        "half_space" => &["point", "normal"],
        "box" => &["half_extents", "pose"],
        "cylinder" => &["radius", "half_height", "pose"],
        "convex_hull" => &["points", "pose"],
        "trimesh" => &["vertices", "faces", "file", "scale", "pose", "solid"],
        _ => return None,
    })
}

fn read_obstacle(index: usize, item: &Value, base_dir: &Path) -> Result<Obstacle, InputError> {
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
    let Some(known) = known_fields(&kind) else {
        let problem = ShapeProblem::new("type", format!("`{kind}` is not an obstacle type (known: {TYPES})"));
        return Err(fail(name, "obstacle", problem));
    };
    let shape = read_shape(&kind, &fields, known, base_dir);
    let shape = shape.map_err(|(kind, problem)| fail(name.clone(), kind, problem))?;
    let obstacle = Obstacle::new(shape);
    Ok(match name {
        Some(name) => obstacle.with_name(name),
        None => obstacle,
    })
}

fn read_shape(
    kind: &str,
    fields: &Fields<'_>,
    known: &[&str],
    base_dir: &Path,
) -> Result<Shape, (&'static str, ShapeProblem)> {
    let label: &'static str = match kind {
        "sphere" => "sphere",
        "capsule" => "capsule",
        "half_space" => "half_space",
        "box" => "box",
        "cylinder" => "cylinder",
        "convex_hull" => "convex_hull",
        _ => "trimesh",
    };
    let tag = |problem: ShapeProblem| (label, problem);
    if let Some(key) =
        fields.map.keys().find(|k| !matches!(k.as_str(), "type" | "name") && !known.contains(&k.as_str()))
    {
        let reason = format!("is not a field of a {label} (known: name, {})", known.join(", "));
        return Err(tag(ShapeProblem::new(key, reason)));
    }
    let shape = match label {
        "sphere" => Shape::Sphere(Sphere {
            center: fields.point("center").map_err(tag)?,
            radius: fields.required("radius").map_err(tag)?,
        }),
        "capsule" => Shape::Capsule(Capsule {
            a: fields.point("a").map_err(tag)?,
            b: fields.point("b").map_err(tag)?,
            radius: fields.required("radius").map_err(tag)?,
        }),
        "half_space" => Shape::HalfSpace(HalfSpace {
            point: fields.point("point").map_err(tag)?,
            normal: Vector3::from(fields.required::<[Real; 3]>("normal").map_err(tag)?),
        }),
        "box" => Shape::Box(Cuboid {
            half_extents: Vector3::from(fields.required::<[Real; 3]>("half_extents").map_err(tag)?),
            pose: fields.pose().map_err(tag)?,
        }),
        "cylinder" => Shape::Cylinder(Cylinder {
            radius: fields.required("radius").map_err(tag)?,
            half_height: fields.required("half_height").map_err(tag)?,
            pose: fields.pose().map_err(tag)?,
        }),
        "convex_hull" => {
            Shape::ConvexHull(ConvexHull::new(fields.points("points").map_err(tag)?, fields.pose().map_err(tag)?))
        }
        _ => Shape::TriMesh(read_mesh(fields, base_dir).map_err(tag)?),
    };
    Ok(shape)
}

fn read_mesh(fields: &Fields<'_>, base_dir: &Path) -> Result<TriMesh, ShapeProblem> {
    let pose = fields.pose()?;
    let solid = fields.optional::<bool>("solid")?.unwrap_or(true);
    match fields.optional::<String>("file")? {
        Some(file) => {
            if let Some(key) = ["vertices", "faces"].into_iter().find(|k| fields.map.contains_key(*k)) {
                return Err(ShapeProblem::new(key, "cannot be given together with `file`"));
            }
            let scale = fields.optional::<Real>("scale")?.unwrap_or(1.0);
            TriMesh::from_file(&base_dir.join(file), pose, solid, scale)
        }
        None => {
            if fields.map.contains_key("scale") {
                return Err(ShapeProblem::new("scale", "only applies to a mesh read from a `file`"));
            }
            Ok(TriMesh::new(fields.points("vertices")?, fields.required("faces")?, pose, solid))
        }
    }
}
