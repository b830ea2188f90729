//! Clearance certified between waypoints: a lower bound of every pair's clearance along the
//! straight joint-space motion `q(s) = q_a + s (q_b - q_a)`, `s` in [0, 1].
//!
//! Along that motion a link point moves at most `sum_j |dq_j| L_j` per unit `s`, with `L_j` for a
//! revolute joint a bound on the distance from its axis to any point it carries (the lengths of
//! the chain beyond it, prismatic joints beyond it at their largest travel) and `L_j = 1` for a
//! prismatic one; it holds at every configuration. A capsule's clearance to a fixed shape is
//! 1-Lipschitz in the motion of its axis (so is the penetration depth), so over a piece
//! `[s0, s1]` with clearances `c0`, `c1` at its ends and a pair bound `M`, the clearance never
//! falls below `(c0 + c1 - (s1 - s0) M) / 2`. For two links of the arm only the joints that do not
//! carry both move them relative to each other, which gives each link-link pair its own, smaller
//! `M`. The motion is certified against contact (clearance >= 0; a waypoint may sit on its margin):
//! pieces whose bound is negative are split at their middle until every bound is >= 0 (`clear`), a
//! sampled configuration touches (`contact`), or [`MAX_SWEPT_SAMPLES`] configurations have been
//! evaluated (`undecided`). In every status the reported bound is the smallest over the pieces
//! that cover the motion, each no more than its ends' clearances: a true lower bound of the
//! clearance along the whole motion, never more than what is certified (for `contact` it is
//! negative, and at most the touching sample's clearance). The witness, reported apart, is the
//! smallest clearance actually sampled and where along the motion it was found.

use nalgebra::DVector;

use crate::Real;
use crate::kinematics::KinematicsData;
use crate::model::{JointKind, Robot};
use crate::problem::{Pair, Problem};

/// Configurations evaluated at most along one motion (its two ends included).
pub const MAX_SWEPT_SAMPLES: usize = 64;

/// What the check of one motion found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweptStatus {
    /// Certified: no pair touches anywhere along the motion.
    Clear,
    /// A sampled configuration along the motion touches (a clearance < 0).
    Contact,
    /// The sample cap was reached before every piece was certified.
    Undecided,
    /// Not checked.
    #[default]
    Off,
}

impl SweptStatus {
    /// `clear`, `contact`, `undecided` or `off`.
    pub fn as_str(&self) -> &'static str {
        match self {
            SweptStatus::Clear => "clear",
            SweptStatus::Contact => "contact",
            SweptStatus::Undecided => "undecided",
            SweptStatus::Off => "off",
        }
    }
}

/// The result of checking one motion: a lower bound of the clearance of every pair along it
/// (certified in every status) and the status, with the smallest clearance sampled (the witness)
/// and where.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweptReport {
    /// Lower bound of every pair's clearance along the whole motion (m), in every status; `inf`
    /// without pairs.
    pub bound: Real,
    /// What the check found.
    pub status: SweptStatus,
    /// Configurations evaluated.
    pub samples: usize,
    /// The smallest clearance at a sampled configuration (m; `inf` without pairs): the motion
    /// does come this close, so the true minimum lies in `[bound, witness_clearance]`.
    pub witness_clearance: Real,
    /// Where that sample lies along the motion, `s` in [0, 1] (0 the previous waypoint, 1 this
    /// one; NaN without pairs).
    pub witness: Real,
}

/// Per-joint motion bounds `L_j` (m per rad, or 1 for a prismatic joint).
pub(crate) fn joint_reach(robot: &Robot) -> Vec<Real> {
    let n = robot.dof();
    let joints = robot.joints();
    let radius = robot.segments().iter().map(|s| s.radius).fold(0.0, Real::max);
    // A link body's points lie within its reach of the frame that carries it.
    let radius = robot.bodies().iter().map(|b| b.reach).fold(radius, Real::max);
    (0..n)
        .map(|j| {
            if joints[j].kind == JointKind::Prismatic {
                return 1.0;
            }
            // Joint j turns everything past it about its axis through its frame's origin.
            robot.chain_length_from(j + 1) + radius
        })
        .collect()
}

/// For every pair, the joint ranges whose motion changes its clearance: `(lo, hi_a, hi_b)`, so
/// that its bound is `sum_{lo <= j < hi_a} |dq_j| L_j + sum_{lo <= j < hi_b} |dq_j| L_j`.
pub(crate) fn pair_ranges(problem: &Problem) -> Vec<(usize, usize, usize)> {
    let robot = problem.robot();
    let body = |i: usize| robot.segments().get(i).or(robot.base_column());
    let carriers = |i: usize| match problem.body_carrier(i) {
        // A link body moves rigidly with the joints before it.
        Some(c) => (c, c),
        None => body(i)
            .map_or((0, 0), |b| (b.start.carried_by.min(b.end.carried_by), b.start.carried_by.max(b.end.carried_by))),
    };
    problem
        .pairs()
        .iter()
        .map(|pair| match *pair {
            Pair::LinkObstacle { link, .. } => (0, carriers(link).1, 0),
            Pair::LinkLink { a, b } => {
                let ((lo_a, hi_a), (lo_b, hi_b)) = (carriers(a), carriers(b));
                (lo_a.min(lo_b), hi_a, hi_b)
            }
        })
        .collect()
}

/// Buffers of the check, sized once per solver.
#[derive(Debug, Clone)]
pub(crate) struct SweptBuffers {
    /// Clearances at each evaluated configuration.
    clearances: Vec<DVector<Real>>,
    /// Pieces still to certify: `(s0, s1, index of c(s0), index of c(s1))`.
    stack: Vec<(Real, Real, usize, usize)>,
    motion: Vec<Real>,
    q: Vec<Real>,
    kinematics: KinematicsData,
}

impl SweptBuffers {
    pub(crate) fn new(problem: &Problem) -> Self {
        let m = problem.constraint_count();
        Self {
            clearances: vec![DVector::zeros(m); MAX_SWEPT_SAMPLES],
            stack: Vec::with_capacity(MAX_SWEPT_SAMPLES + 1),
            motion: vec![0.0; problem.dof()],
            q: vec![0.0; problem.dof()],
            kinematics: KinematicsData::new(problem.robot()),
        }
    }
}

/// Checks the straight motion from `qa` to `qb`. Does not allocate.
pub(crate) fn certify(
    problem: &Problem,
    reach: &[Real],
    ranges: &[(usize, usize, usize)],
    buffers: &mut SweptBuffers,
    qa: &[Real],
    qb: &[Real],
) -> SweptReport {
    let m = problem.constraint_count();
    if m == 0 {
        return SweptReport {
            bound: Real::INFINITY,
            status: SweptStatus::Clear,
            samples: 0,
            witness_clearance: Real::INFINITY,
            witness: Real::NAN,
        };
    }
    let SweptBuffers { clearances, stack, motion, q, kinematics } = buffers;
    for (j, (a, b)) in qa.iter().zip(qb).enumerate() {
        motion[j] = (b - a).abs() * reach[j];
    }
    let pair_bound = |j: usize| {
        let (lo, hi_a, hi_b) = ranges[j];
        let sum = |hi: usize| if hi > lo { motion[lo..hi].iter().sum::<Real>() } else { 0.0 };
        sum(hi_a) + sum(hi_b)
    };
    // The Lipschitz bound of a piece, capped by its ends' clearances (the motion reaches them, so
    // the minimum is no larger): a lower bound of every clearance over the piece. An end whose
    // clearance could not be measured (NaN: a link beyond the scale of shapes) bounds nothing,
    // and `min` would skip it: such a piece is never certified.
    let piece_bound = |s0: Real, s1: Real, c0: &DVector<Real>, c1: &DVector<Real>| {
        (0..m)
            .map(|j| {
                let bound = (0.5 * (c0[j] + c1[j] - (s1 - s0) * pair_bound(j))).min(c0[j]).min(c1[j]);
                if c0[j].is_nan() || c1[j].is_nan() { Real::NEG_INFINITY } else { bound }
            })
            .fold(Real::INFINITY, Real::min)
    };
    let smallest = |c: &DVector<Real>| c.iter().copied().fold(Real::INFINITY, Real::min);
    problem.clearances(kinematics, qa, &mut clearances[0]);
    problem.clearances(kinematics, qb, &mut clearances[1]);
    let mut samples = 2;
    let (a, b) = (smallest(&clearances[0]), smallest(&clearances[1]));
    let (mut witness_clearance, mut witness) = if b < a { (b, 1.0) } else { (a, 0.0) };
    stack.clear();
    stack.push((0.0, 1.0, 0, 1));
    let mut bound = Real::INFINITY;
    let mut status = if witness_clearance < 0.0 { SweptStatus::Contact } else { SweptStatus::Clear };
    while let Some((s0, s1, i0, i1)) = stack.pop() {
        let piece = piece_bound(s0, s1, &clearances[i0], &clearances[i1]);
        // After contact the pieces left only complete the bound over the whole motion.
        if piece >= 0.0 || status != SweptStatus::Clear {
            bound = bound.min(piece);
            continue;
        }
        if samples >= MAX_SWEPT_SAMPLES {
            // Uncertified pieces keep their (negative) bound: never more than certified.
            bound = bound.min(piece);
            status = SweptStatus::Undecided;
            continue;
        }
        let mid = 0.5 * (s0 + s1);
        for ((out, a), b) in q.iter_mut().zip(qa).zip(qb) {
            *out = a + mid * (b - a);
        }
        let im = samples;
        problem.clearances(kinematics, q, &mut clearances[im]);
        samples += 1;
        let sampled = smallest(&clearances[im]);
        if sampled < witness_clearance {
            (witness_clearance, witness) = (sampled, mid);
        }
        if sampled < 0.0 {
            status = SweptStatus::Contact;
        }
        stack.push((mid, s1, im, i1));
        stack.push((s0, mid, i0, im));
    }
    SweptReport { bound, status, samples, witness_clearance, witness }
}
