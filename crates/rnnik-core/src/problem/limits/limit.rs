//! The limit trait: an interval per joint, from what the path has done so far.

use crate::Real;
use crate::model::Robot;
use crate::problem::Bounds;

/// What a limit may read of the path so far. A track's first waypoint has its start as
/// `previous`; a cold solve has neither configuration nor `dt`.
#[derive(Debug, Clone, Copy)]
pub struct PathSoFar<'a> {
    /// The robot (its joint limits, speed limits).
    pub robot: &'a Robot,
    /// The configuration the path is at: the previous waypoint's solution, or a track's start
    /// (rad or m, `dof` values).
    pub previous: Option<&'a [Real]>,
    /// The configuration before `previous` (rad or m, `dof` values), from a track's second
    /// waypoint on.
    pub before_previous: Option<&'a [Real]>,
    /// Time between waypoints (s), when the track has one.
    pub dt: Option<Real>,
    /// Every joint's acceleration limit (rad/s^2 or m/s^2, `dof` values, `inf` for none), when
    /// the track has them.
    pub acceleration: Option<&'a [Real]>,
}

impl<'a> PathSoFar<'a> {
    /// A cold solve's path: nothing done yet.
    pub fn start(robot: &'a Robot) -> Self {
        Self { robot, previous: None, before_previous: None, dt: None, acceleration: None }
    }
}

/// A bound on every joint's next value (mink's limits): the problem's box is the intersection
/// of its limits' intervals, made afresh for every waypoint.
///
/// A new limit is a type implementing this trait in a file of its own and one line in
/// `problem::limits::standard`; nothing else changes.
pub trait Limit: std::any::Any + std::fmt::Debug + Send + Sync {
    /// A short name (`"joint_box"`), unique among a problem's limits.
    fn name(&self) -> &'static str;

    /// Intersects this limit's interval for every joint into `bounds`
    /// ([`Bounds::intersect`]), given the path so far; a limit that needs what `path` lacks (a
    /// speed limit without `dt`) leaves `bounds` as it is. Must not allocate.
    fn intersect(&self, path: &PathSoFar<'_>, bounds: &mut Bounds);
}
