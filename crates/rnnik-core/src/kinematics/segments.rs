//! Link segments derived from a chain: the straight pieces of the arm kept clear of obstacles.
//!
//! The points are every joint origin on the chain plus the tip frame's origin, merged where two lie
//! within [`MERGE_DISTANCE`]; a segment joins consecutive points, and the segments that no joint can
//! move are dropped (`docs/method.md` §1). Which points coincide and which cannot move is decided
//! at a few sample configurations with this module's forward kinematics, the same frames the
//! solver uses.

use nalgebra::Point3;

use super::data::KinematicsData;
use super::forward::{forward_kinematics, point_position};
use super::jacobian::for_each_linear_column;
use crate::Real;
use crate::model::{BASE_COLUMN, LinkPoint, LinkSegment, MERGE_DISTANCE, Robot};

/// Largest speed any joint gives the point `p` carried by the first `carried_by` joints at the
/// configuration of `data` (m per unit joint value).
fn point_mobility(robot: &Robot, data: &KinematicsData, p: &Point3<Real>, carried_by: usize) -> Real {
    let mut largest: Real = 0.0;
    for_each_linear_column(robot, data, p, carried_by, |_, column| largest = largest.max(column.norm()));
    largest
}

/// Sample configurations used to decide which points coincide and which cannot move: the zero
/// configuration (clamped into the limits) and a few fixed interior ones.
fn samples(robot: &Robot) -> Vec<Vec<Real>> {
    const FRACTIONS: [[Real; 3]; 4] = [[0.0, 0.0, 0.0], [0.23, 0.61, 0.87], [0.71, 0.17, 0.42], [0.38, 0.93, 0.09]];
    FRACTIONS
        .iter()
        .enumerate()
        .map(|(s, fr)| {
            robot
                .joints()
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

/// Derives the link segments of `robot`'s chain (see the module doc), and the base column: the
/// part of the chain from the base that no joint moves (the PA-10's pedestal from the mounting
/// plate to the shoulder), named [`BASE_COLUMN`], when it has length. `names` gives each point a
/// label (`joints.len() + 1` names: joint origins, then the tip). The robot's own segments and
/// placement play no part: the points are in the base frame.
pub(crate) fn derive_segments(robot: &Robot, names: &[String]) -> (Vec<LinkSegment>, Option<LinkSegment>) {
    let joints = robot.joints();
    let mut points: Vec<(LinkPoint, &str)> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (LinkPoint { carried_by: i, offset: j.origin.translation.vector }, names[i].as_str()))
        .collect();
    let tip = LinkPoint { carried_by: joints.len(), offset: robot.tip.translation.vector };
    points.push((tip, names[joints.len()].as_str()));

    let frames: Vec<KinematicsData> = samples(robot)
        .iter()
        .map(|q| {
            let mut data = KinematicsData::new(robot);
            forward_kinematics(robot, &mut data, q);
            data
        })
        .collect();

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
        frames.iter().all(|f| point_mobility(robot, f, &point_position(f, p), p.carried_by) <= MERGE_DISTANCE)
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
