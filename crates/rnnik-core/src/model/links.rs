//! Link segments: the straight pieces of the arm that are kept clear of obstacles.
//!
//! The points are every joint origin on the chain plus the tip frame's origin, merged where two lie
//! within [`MERGE_DISTANCE`]; a segment joins consecutive points, and the segments that no joint can
//! move are dropped (`docs/method.md` §1).

use nalgebra::{IsometryMatrix3, Point3, Vector3};

use super::joint::{Joint, JointKind};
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

/// World frames of the chain: `moving[i]` is joint `i`'s frame after its motion.
fn moving_frames(joints: &[Joint], q: &[Real]) -> Vec<IsometryMatrix3<Real>> {
    let mut frames = Vec::with_capacity(joints.len());
    let mut current = IsometryMatrix3::identity();
    for (joint, &qi) in joints.iter().zip(q) {
        current = current * joint.origin * joint.motion(qi);
        frames.push(current);
    }
    frames
}

fn point_position(frames: &[IsometryMatrix3<Real>], point: &LinkPoint) -> Point3<Real> {
    let local = Point3::from(point.offset);
    match point.carried_by {
        0 => local,
        k => frames[k - 1] * local,
    }
}

/// Largest speed any joint gives the point at this configuration (m per unit joint value).
fn point_mobility(joints: &[Joint], frames: &[IsometryMatrix3<Real>], p: &Point3<Real>, carried_by: usize) -> Real {
    let mut pre = IsometryMatrix3::identity();
    let mut largest: Real = 0.0;
    for (i, joint) in joints.iter().enumerate().take(carried_by) {
        let frame = pre * joint.origin;
        let axis = frame.rotation * joint.axis.into_inner();
        let column = match joint.kind {
            JointKind::Revolute => axis.cross(&(p - Point3::from(frame.translation.vector))),
            JointKind::Prismatic => axis,
        };
        largest = largest.max(column.norm());
        pre = frames[i];
    }
    largest
}

/// Sample configurations used to decide which points coincide and which cannot move: the zero
/// configuration (clamped into the limits) and a few fixed interior ones.
fn samples(joints: &[Joint]) -> Vec<Vec<Real>> {
    const FRACTIONS: [[Real; 3]; 4] = [[0.0, 0.0, 0.0], [0.23, 0.61, 0.87], [0.71, 0.17, 0.42], [0.38, 0.93, 0.09]];
    FRACTIONS
        .iter()
        .enumerate()
        .map(|(s, fr)| {
            joints
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    if s == 0 {
                        return 0.0_f64.clamp(j.lower, j.upper);
                    }
                    let (lo, hi) = (j.lower.max(-3.0), j.upper.min(3.0));
                    let lo = lo.min(hi);
                    lo + fr[i % 3] * (hi - lo)
                })
                .collect()
        })
        .collect()
}

/// The name of the fixed base column (see `derive_segments`).
pub const BASE_COLUMN: &str = "base";

/// Derives the link segments of a chain (see the module doc), and the base column: the part of
/// the chain from the base that no joint moves (the PA-10's pedestal from the mounting plate to
/// the shoulder), named [`BASE_COLUMN`], when it has length. `names` gives each point a label
/// (`points.len() == joints.len() + 1`: joint origins, then the tip).
pub(crate) fn derive_segments(
    joints: &[Joint],
    tip: &IsometryMatrix3<Real>,
    names: &[String],
) -> (Vec<LinkSegment>, Option<LinkSegment>) {
    let mut points: Vec<(LinkPoint, &str)> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (LinkPoint { carried_by: i, offset: j.origin.translation.vector }, names[i].as_str()))
        .collect();
    points.push((LinkPoint { carried_by: joints.len(), offset: tip.translation.vector }, names[joints.len()].as_str()));

    let configs = samples(joints);
    let frames: Vec<Vec<IsometryMatrix3<Real>>> = configs.iter().map(|q| moving_frames(joints, q)).collect();

    // Merge coincident consecutive points, keeping the later one (it is carried by more joints,
    // so its Jacobian is the complete one).
    let mut merged: Vec<(LinkPoint, &str)> = Vec::with_capacity(points.len());
    for point in points {
        if let Some(last) = merged.last() {
            let coincide = frames
                .iter()
                .all(|f| (point_position(f, &point.0) - point_position(f, &last.0)).norm() <= MERGE_DISTANCE);
            if coincide {
                merged.pop();
            }
        }
        merged.push(point);
    }

    let is_static = |p: &LinkPoint| {
        frames.iter().all(|f| point_mobility(joints, f, &point_position(f, p), p.carried_by) <= MERGE_DISTANCE)
    };
    let static_prefix = merged.iter().take_while(|p| is_static(&p.0)).count();
    let base_column = (static_prefix >= 2).then(|| LinkSegment {
        name: BASE_COLUMN.to_string(),
        start: merged[0].0,
        end: merged[static_prefix - 1].0,
        radius: 0.0,
    });
    let segments = merged
        .windows(2)
        .filter(|w| !(is_static(&w[0].0) && is_static(&w[1].0)))
        .map(|w| LinkSegment { name: format!("{}->{}", w[0].1, w[1].1), start: w[0].0, end: w[1].0, radius: 0.0 })
        .collect();
    (segments, base_column)
}
