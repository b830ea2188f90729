//! The result of one waypoint solve, with the diagnostics that show what it satisfies.

use nalgebra::{DVector, Point3};

use super::status::Status;
use crate::Real;
use crate::integrate::{Statistics, StopReason};

/// Joint values and the evidence for them: how close the flange came, how clear the links are,
/// and the KKT measures of the equilibrium reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Joint values (rad or m), length `dof`.
    pub q: DVector<Real>,
    /// Constraint multipliers `y >= 0`, one per link-obstacle pair (`segment * n_obstacles + obstacle`).
    pub multipliers: DVector<Real>,
    /// Signed clearance of each link-obstacle pair (m), same order.
    pub clearances: DVector<Real>,
    /// The outcome; only [`Status::Converged`] is success.
    pub status: Status,
    /// Why the integrator stopped.
    pub stop: StopReason,
    /// Flange position reached (base frame, m).
    pub position: Point3<Real>,
    /// Distance from the flange to the target (m).
    pub position_error: Real,
    /// Smallest signed clearance of any link to any obstacle (m); `inf` without obstacles. The
    /// constraints hold when it is >= the safety margin.
    pub min_clearance: Real,
    /// The network residual at the end (DESIGN §3).
    pub residual: Real,
    /// KKT stationarity: `|| x - P_Omega(x - grad L) ||` with `grad L = grad f + G^T y` (m^2 scale).
    pub stationarity: Real,
    /// Largest constraint violation `max(0, max_j g_j)` (m).
    pub max_violation: Real,
    /// Complementarity `max_j y_j |g_j|`.
    pub complementarity: Real,
    /// How many constraints are active (`g >= -active_tol`).
    pub active_constraints: usize,
    /// Integrator counters.
    pub stats: Statistics,
    /// Wall time of the solve (s); the only field that varies between identical runs.
    pub solve_time: Real,
}

impl Solution {
    /// An empty solution sized for `dof` joints and `constraints` pairs, to be filled by
    /// [`Solver::solve_with`](super::Solver::solve_with).
    pub fn new(dof: usize, constraints: usize) -> Self {
        Self {
            q: DVector::zeros(dof),
            multipliers: DVector::zeros(constraints),
            clearances: DVector::zeros(constraints),
            status: Status::StepCap,
            stop: StopReason::StepCap,
            position: Point3::origin(),
            position_error: Real::INFINITY,
            min_clearance: Real::INFINITY,
            residual: Real::INFINITY,
            stationarity: Real::INFINITY,
            max_violation: 0.0,
            complementarity: 0.0,
            active_constraints: 0,
            stats: Statistics::default(),
            solve_time: 0.0,
        }
    }

    /// Whether the status is [`Status::Converged`].
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }
}
