//! Robot descriptions: joints, the serial chain, link segments and bodies, the PA-10 table, the
//! Panda, and URDF and SRDF loading.

mod bodies;
mod fit;
mod joint;
mod links;
mod pa10;
mod panda;
mod robot;
mod srdf;
mod urdf;
mod urdf_bodies;

pub use bodies::{BodyShape, CapsuleFit, CollisionGeometry, ExcludedPair, ExclusionReason, LinkBody, LinkFrame};
pub use joint::{Joint, JointKind};
pub(crate) use links::MERGE_DISTANCE;
pub use links::{BASE_COLUMN, LinkPoint, LinkSegment};
pub use panda::{PANDA_GRASP_TARGET, PANDA_URDF};
pub use robot::{JointLimits, MAX_PLACEMENT, Robot};
pub use urdf::{CollisionMode, PA10_URDF, UrdfOptions, UrdfSource};
