//! The least-squares tasks a waypoint's cost is made of: each gives a residual `r(q)` and its
//! Jacobian, and the cost is `1/2 sum |r_i|^2` (pink's and mink's tasks).
//!
//! Convention: a task's Jacobian `J` is the one with `r(q + dq) = r(q) - J dq + O(|dq|^2)`, so the
//! position task's `J` is the position Jacobian, the gradient of the cost is `-J^T r` and its
//! Gauss-Newton Hessian `J^T J`.

mod orientation;
mod position;

pub(crate) use orientation::orientation_task;
pub use orientation::{OrientationWeights, inverse_left_jacobian, log_so3};
pub(crate) use position::position_task;
