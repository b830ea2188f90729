//! Forward kinematics and Jacobians, computed into a reusable [`KinematicsData`] workspace, and
//! the link segments of a chain, derived with them.

mod data;
mod forward;
mod jacobian;
mod segments;

pub use data::KinematicsData;
pub use forward::{body_frame, forward_kinematics, point_position};
pub use jacobian::{
    add_point_hessian_along, add_point_jacobian_transpose, for_each_linear_column, jacobian, point_jacobian,
};
pub(crate) use segments::derive_segments;
