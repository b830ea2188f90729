//! Timing: a joint path made a trajectory by a time-optimal parametrisation under velocity and
//! acceleration limits (TOPP-RA), and its export (ROS `JointTrajectory` JSON, CSV).

mod path;
mod timed;
mod topp;

pub use path::{JointSpline, MAX_WAYPOINTS};
pub use timed::{
    Duration, Header, JointTrajectory, JointTrajectoryPoint, Retimed, TimedTrajectory, default_joint_names,
};
pub use topp::{MAX_GRID_POINTS, Parametrization, TimingLimits, default_grid_points};
