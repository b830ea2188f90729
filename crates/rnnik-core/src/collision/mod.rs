//! Link-obstacle proximity: obstacle shapes, the distance dispatch, the parry adapter, scenes.
//!
//! `shape` holds the shapes as plain data, `obstacle` a shape with its name and what is built
//! once from it, `distance` the queries of a link capsule against an obstacle, `segment` the
//! closed forms (sphere, capsule, link-link), `parry` the only code that speaks parry's types,
//! `shells` the closed shells a solid mesh is made of, `mesh_file` STL and OBJ reading, `scene`
//! the JSON scene format.

mod distance;
mod mesh_file;
mod obstacle;
mod parry;
mod scene;
mod segment;
mod shape;
mod shells;

pub use mesh_file::MAX_FILE_BYTES;
pub use obstacle::{Obstacle, check_link, check_obstacle_names};
pub use scene::{SCENE_FORMAT, SCENE_VERSION, Scene, SceneOptions};
pub use segment::{
    PairProximity, Proximity, capsule_capsule, closest_point_on_segment, closest_points_segment_segment, segment_sphere,
};
pub use shape::{
    Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, MAX_COORDINATE, MAX_SIZE, Shape, ShapeProblem, Sphere, TriMesh,
};
