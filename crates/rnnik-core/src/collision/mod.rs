//! Link-obstacle proximity: closest points, signed clearances and their directions.

mod segment;
mod shape;

pub use segment::{Proximity, closest_point_on_segment, segment_sphere};
pub use shape::{Obstacle, Sphere};
