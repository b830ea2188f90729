//! Robot descriptions: joints, the serial chain, link segments, the PA-10 table and URDF loading.

mod joint;
mod links;
mod pa10;
mod robot;
mod urdf;

pub use joint::{Joint, JointKind};
pub(crate) use links::MERGE_DISTANCE;
pub use links::{BASE_COLUMN, LinkPoint, LinkSegment};
pub use robot::{MAX_PLACEMENT, Robot};
pub use urdf::PA10_URDF;
