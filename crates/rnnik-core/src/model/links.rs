//! Link segments: the straight pieces of the arm that are kept clear of obstacles.
//!
//! The points are every joint origin on the chain plus the tip frame's origin, merged where two lie
//! within [`MERGE_DISTANCE`]; a segment joins consecutive points, and the segments that no joint can
//! move are dropped (`docs/method.md` §1). The derivation needs forward kinematics, so it lives in
//! `kinematics` (`derive_segments`), which [`Robot::from_chain`](super::Robot::from_chain) calls.

use nalgebra::Vector3;

use crate::Real;

/// Points closer than this (m) are one point.
pub const MERGE_DISTANCE: Real = 1e-9;

/// A point carried by the first `carried_by` joints of the chain.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinkPoint {
    /// How many joints move this point (0: fixed in the base frame).
    pub carried_by: usize,
    /// Position in the moving frame of joint `carried_by - 1` (the base frame when 0), m.
    pub offset: Vector3<Real>,
}

/// A link as a segment (a capsule when `radius > 0`) between two link points.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinkSegment {
    /// Name, e.g. `upper_arm` or `joint2->joint4`.
    pub name: String,
    /// Start point (nearer the base).
    pub start: LinkPoint,
    /// End point.
    pub end: LinkPoint,
    /// Capsule radius (m), 0 for a bare segment.
    pub radius: Real,
}

/// The name of the fixed base column: the part of the chain from the base that no joint moves.
pub const BASE_COLUMN: &str = "base";
