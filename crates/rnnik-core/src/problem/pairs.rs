//! The clearance constraints as an explicit list of pairs: each link segment against each obstacle
//! within the arm's reach, then, with self-collision, the pairs of links (and the base column)
//! that can come apart.

use crate::Real;
use crate::collision::capsule_capsule;
use crate::error::ModelError;
use crate::kinematics::{KinematicsData, forward_kinematics, point_position};
use crate::math::{shifted_halton, splitmix64, unit};
use crate::model::{BASE_COLUMN, LinkSegment, Robot};

/// One clearance constraint `clearance(q) >= margin`: which two bodies it keeps apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Pair {
    /// Link segment `link` (index into the robot's segments) against obstacle `obstacle`.
    LinkObstacle {
        /// The link segment.
        link: usize,
        /// The obstacle.
        obstacle: usize,
    },
    /// Two links of the arm: indices into the robot's segments, where the index
    /// `segments.len()` is the base column. `a < b`.
    LinkLink {
        /// The first link.
        a: usize,
        /// The second link.
        b: usize,
    },
}

impl Pair {
    /// The names of the kinds, in the order [`Pair::kind`] gives them.
    pub const KINDS: [&'static str; 2] = ["link_obstacle", "link_link"];

    /// `link_obstacle` or `link_link`.
    pub fn kind(&self) -> &'static str {
        match self {
            Pair::LinkObstacle { .. } => Self::KINDS[0],
            Pair::LinkLink { .. } => Self::KINDS[1],
        }
    }
}

/// Self-collision: keep the arm's links at least `margin` (m) apart, pair by pair, except pairs
/// that share a joint, pairs that can never separate, and the pairs in `ignore` (unordered
/// pairs of link names; `base` is the base column). Which pairs can come apart is decided by the
/// geometry alone, never by `margin`
/// ([`Exclusion::NeverApart`]): a larger margin never removes a pair, and a pair that no
/// configuration holds `margin` apart stays a constraint, which the solver reports violated.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SelfCollision {
    /// Clearance kept between links (m), >= 0.
    pub margin: Real,
    /// Pairs of link names left out.
    pub ignore: Vec<(String, String)>,
}

/// Why a link pair is not a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum Exclusion {
    /// The two links share an end point on the chain (a joint).
    Adjacent,
    /// The two capsules overlap (clearance < 0) at every sampled configuration: they can never
    /// separate. Decided with no margin, so the self margin never removes a pair.
    NeverApart,
    /// Named in the ignore list.
    Ignored,
    /// Disabled by the robot's SRDF (`<disable_collisions>`; its reason is in
    /// [`Robot::excluded_pairs`]).
    Disabled,
    /// A link-obstacle pair whose obstacle no configuration brings within the culling distance of
    /// the margin (beyond the chain's length from the base).
    OutOfReach,
}

impl Exclusion {
    /// `adjacent`, `never_apart`, `ignored`, `srdf` or `out_of_reach`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Exclusion::Adjacent => "adjacent",
            Exclusion::NeverApart => "never_apart",
            Exclusion::Ignored => "ignored",
            Exclusion::Disabled => "srdf",
            Exclusion::OutOfReach => "out_of_reach",
        }
    }
}

/// How many configurations decide [`Exclusion::NeverApart`] (the capsules overlap at all of
/// them): a Halton set over the limits, seeded, the same for every solver of the same robot.
pub const SELF_COLLISION_SAMPLES: usize = 256;

/// The pairs of every link segment against every obstacle, link-major.
pub(crate) fn link_obstacle_pairs(links: usize, obstacles: usize) -> Vec<Pair> {
    (0..links).flat_map(|link| (0..obstacles).map(move |obstacle| Pair::LinkObstacle { link, obstacle })).collect()
}

/// The link bodies of the arm: the segments, then the base column.
pub(crate) fn bodies(robot: &Robot) -> Vec<&LinkSegment> {
    robot.segments().iter().chain(robot.base_column()).collect()
}

/// Link pairs kept as constraints, and those left out with the reason.
pub(crate) type LinkPairs = (Vec<Pair>, Vec<(Pair, Exclusion)>);

/// The self-collision pairs of `robot` under `rule`, and the excluded ones with the reason.
pub(crate) fn link_link_pairs(robot: &Robot, rule: &SelfCollision) -> Result<LinkPairs, ModelError> {
    let bodies = bodies(robot);
    let index_of = |name: &str| {
        bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| ModelError::UnknownSegment { name: name.to_string(), available: robot.link_name_list() })
    };
    let mut ignored = Vec::with_capacity(rule.ignore.len());
    for (a, b) in &rule.ignore {
        let (i, j) = (index_of(a)?, index_of(b)?);
        ignored.push((i.min(j), i.max(j)));
    }
    let samples = sample_configurations(robot);
    let mut data = KinematicsData::new(robot);
    let mut active = Vec::new();
    let mut excluded = Vec::new();
    for a in 0..bodies.len() {
        for b in a + 1..bodies.len() {
            let pair = Pair::LinkLink { a, b };
            let (x, y) = (bodies[a], bodies[b]);
            let adjacent = [x.start, x.end].iter().any(|p| *p == y.start || *p == y.end);
            if adjacent {
                excluded.push((pair, Exclusion::Adjacent));
            } else if ignored.contains(&(a, b)) {
                excluded.push((pair, Exclusion::Ignored));
            } else {
                // Overlap, not the margin, decides: with the margin a large `self_margin` would
                // drop every pair it cannot hold (and a track would then "converge" unchecked).
                let apart = samples.iter().any(|q| {
                    forward_kinematics(robot, &mut data, q);
                    let (x0, x1) = (point_position(&data, &x.start), point_position(&data, &x.end));
                    let (y0, y1) = (point_position(&data, &y.start), point_position(&data, &y.end));
                    capsule_capsule(&x0, &x1, x.radius, &y0, &y1, y.radius).clearance >= 0.0
                });
                if apart {
                    active.push(pair);
                } else {
                    excluded.push((pair, Exclusion::NeverApart));
                }
            }
        }
    }
    Ok((active, excluded))
}

/// The sampled configurations: a Halton set over the limits (continuous joints over [-pi, pi]).
pub(crate) fn sample_configurations(robot: &Robot) -> Vec<Vec<Real>> {
    // Eight bases (2 to 19), reused past the eighth joint: the set this rule has always used.
    const BASES: usize = 8;
    (1..=SELF_COLLISION_SAMPLES)
        .map(|k| {
            robot
                .joints()
                .iter()
                .enumerate()
                .map(|(j, joint)| {
                    let shift = unit(splitmix64(0x5e1f ^ j as u64));
                    let u = shifted_halton(k as u64, j, BASES, shift);
                    let pi = std::f64::consts::PI;
                    let (lo, hi) = (joint.lower.max(-pi), joint.upper.min(pi));
                    let (lo, hi) = if lo <= hi { (lo, hi) } else { (joint.lower, joint.lower) };
                    lo + u * (hi - lo)
                })
                .collect()
        })
        .collect()
}

/// Body `index`: segment `index`, or the base column for `index == segments.len()`.
#[inline]
pub(crate) fn body(robot: &Robot, index: usize) -> &LinkSegment {
    match (robot.segments().get(index), robot.base_column()) {
        (Some(segment), _) => segment,
        (None, Some(column)) => column,
        // Pairs are built from the robot's own bodies: no other index reaches here.
        (None, None) => &robot.segments()[index],
    }
}

/// The name of body `index` (a segment, or the base column).
pub(crate) fn body_name(robot: &Robot, index: usize) -> &str {
    robot.segments().get(index).map_or(BASE_COLUMN, |s| s.name.as_str())
}
