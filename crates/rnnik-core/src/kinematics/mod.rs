//! Forward kinematics and Jacobians, computed into a reusable [`KinematicsData`] workspace.

mod data;
mod forward;
mod jacobian;

pub use data::KinematicsData;
pub use forward::{forward_kinematics, point_position};
pub use jacobian::{
    add_point_hessian_along, add_point_jacobian_transpose, for_each_linear_column, jacobian, point_jacobian,
};
