//! Link-obstacle proximity: obstacle shapes, the distance dispatch, the parry adapter, scenes.
//!
//! `shapes` holds one file per shape (its data, checks, queries, scene JSON and display mesh)
//! and the table that registers them, `obstacle` a shape with its name and what is built once
//! from it, `distance` the queries of a link capsule against an obstacle, `pair` the queries of
//! one placed shape against another, `segment` the closed forms (sphere, capsule, link-link),
//! `parry` the shared adapter to parry's types and queries, `shells` the closed shells a solid
//! mesh is made of, `mesh_file` STL and OBJ reading, `scene` the JSON scene format.

mod distance;
mod mesh_file;
mod obstacle;
mod pair;
mod parry;
mod scene;
mod segment;
mod shapes;
mod shells;

pub use mesh_file::MAX_FILE_BYTES;
pub use obstacle::{Obstacle, check_link, check_obstacle_names};
pub use pair::{ShapePairProximity, body_obstacle_proximity, shape_proximity};
pub use scene::{SCENE_FORMAT, SCENE_VERSION, Scene, SceneOptions};
pub use segment::{
    PairProximity, Proximity, capsule_capsule, closest_point_on_segment, closest_points_segment_segment, segment_sphere,
};
pub use shapes::{
    Capsule, ConvexHull, Cuboid, Cylinder, DisplayMesh, HalfSpace, MAX_COORDINATE, MAX_SIZE, ParryShape, Shape,
    ShapeProblem, ShapeVariant, Sphere, TriMesh,
};
