//! The evidence of one solve, shared by a [`Solution`](super::Solution) and every waypoint of a
//! [`Trajectory`](super::Trajectory): a new diagnostic is one field here.

use super::status::Status;
use super::swept::{SweptReport, SweptStatus};
use crate::Real;
use crate::integrate::{Statistics, StopReason};

/// What a solve reached and how: its status, the errors, the clearances and the KKT measures of
/// the equilibrium, and what it cost.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// The outcome; only [`Status::Converged`] is success.
    pub status: Status,
    /// Why the integrator stopped (the last attempt's reason).
    pub stop: StopReason,
    /// Distance from the tool to the target position (m).
    pub position_error: Real,
    /// Angle between the tool's and the target's orientation (rad; of the constrained axis when
    /// one tool axis is free); 0 for a position target.
    pub orientation_error: Real,
    /// Smallest signed clearance of any link to any obstacle (m); `inf` without obstacles. The
    /// constraints hold when it is >= the safety margin.
    pub min_clearance: Real,
    /// Smallest signed clearance between two of the arm's links (m); `inf` without
    /// self-collision.
    pub min_self_clearance: Real,
    /// The network residual at the end: `|| [P(x - alpha F) - x ; (y + alpha g)^+ - y] || / alpha`.
    pub residual: Real,
    /// KKT stationarity: `|| x - P_Omega(x - grad L) ||` with `grad L = grad f + G^T y` (m^2 scale).
    pub stationarity: Real,
    /// Largest constraint violation `max(0, max_j g_j)` (m).
    pub max_violation: Real,
    /// Complementarity `max_j y_j |g_j|`.
    pub complementarity: Real,
    /// How many constraints are active (`g >= -active_tol`).
    pub active_constraints: usize,
    /// Certified lower bound of every clearance (obstacles and self, m) along the straight
    /// joint-space motion from the previous waypoint (the start for the first) to this one, when
    /// [`SolverSettings::swept_check`](super::SolverSettings::swept_check) is on; NaN otherwise.
    /// A lower bound in every status (negative for [`SweptStatus::Contact`]).
    pub swept_clearance: Real,
    /// What that check found ([`SweptStatus::Off`] without it).
    pub swept_status: SweptStatus,
    /// The smallest clearance the check sampled along that motion (m): the motion comes this
    /// close, so its true minimum lies between `swept_clearance` and this. NaN without the check.
    pub swept_witness_clearance: Real,
    /// Where that sample lies along the motion, a fraction in [0, 1] (0 the previous waypoint,
    /// 1 this one). NaN without the check, or without pairs.
    pub swept_witness: Real,
    /// Integrator counters, summed over every attempt.
    pub stats: Statistics,
    /// Attempts made: 1, plus the restarts used ([`SolverSettings::restarts`](super::SolverSettings::restarts)).
    pub attempts: usize,
    /// Wall time of the solve (s; the swept check's time is not in it); the only field that
    /// varies between identical runs.
    pub solve_time: Real,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            status: Status::StepCap,
            stop: StopReason::StepCap,
            position_error: Real::INFINITY,
            orientation_error: Real::INFINITY,
            min_clearance: Real::INFINITY,
            min_self_clearance: Real::INFINITY,
            residual: Real::INFINITY,
            stationarity: Real::INFINITY,
            max_violation: 0.0,
            complementarity: 0.0,
            active_constraints: 0,
            swept_clearance: Real::NAN,
            swept_status: SweptStatus::Off,
            swept_witness_clearance: Real::NAN,
            swept_witness: Real::NAN,
            stats: Statistics::default(),
            attempts: 0,
            solve_time: 0.0,
        }
    }
}

impl Diagnostics {
    /// Whether the status is [`Status::Converged`].
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }

    /// Records what the swept check of the motion into this waypoint found.
    pub fn record_swept(&mut self, report: &SweptReport) {
        self.swept_clearance = report.bound;
        self.swept_status = report.status;
        self.swept_witness_clearance = report.witness_clearance;
        self.swept_witness = report.witness;
    }
}
