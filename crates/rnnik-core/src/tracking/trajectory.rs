//! The result of tracking a path: joint values and diagnostics per waypoint.

use nalgebra::DMatrix;

use super::solution::Solution;
use super::status::Status;
use crate::Real;
use crate::error::AllocationError;
use crate::integrate::{Statistics, StopReason};

/// The diagnostics of one waypoint of a [`Trajectory`] (the fields of [`Solution`] that are not vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointReport {
    /// The outcome.
    pub status: Status,
    /// Why the integrator stopped.
    pub stop: StopReason,
    /// Flange distance to the waypoint (m).
    pub position_error: Real,
    /// Smallest signed link-obstacle clearance (m), `inf` without obstacles.
    pub min_clearance: Real,
    /// Network residual at the end.
    pub residual: Real,
    /// KKT stationarity (see [`Solution::stationarity`]).
    pub stationarity: Real,
    /// Largest constraint violation (m).
    pub max_violation: Real,
    /// Complementarity `max_j y_j |g_j|`.
    pub complementarity: Real,
    /// Active constraints.
    pub active_constraints: usize,
    /// Integrator counters.
    pub stats: Statistics,
    /// Wall time (s).
    pub solve_time: Real,
}

impl WaypointReport {
    /// The scalar diagnostics of `solution`.
    pub fn of(solution: &Solution) -> Self {
        Self {
            status: solution.status,
            stop: solution.stop,
            position_error: solution.position_error,
            min_clearance: solution.min_clearance,
            residual: solution.residual,
            stationarity: solution.stationarity,
            max_violation: solution.max_violation,
            complementarity: solution.complementarity,
            active_constraints: solution.active_constraints,
            stats: solution.stats,
            solve_time: solution.solve_time,
        }
    }
}

/// A tracked path: row `k` of `q` is the solution at waypoint `k`, reached at time `(k + 1) dt`.
///
/// Memory per waypoint: `8 (dof + 2 m)` bytes for the three matrices plus
/// `size_of::<WaypointReport>()` (120 bytes) for the report, with `m` the number of
/// link-obstacle pairs. With [`SolverSettings::pair_clearances`](super::SolverSettings) off the
/// two `N x m` matrices have no columns (`8 dof + 120` bytes a waypoint) and each report keeps
/// the smallest clearance only: 10,000 spheres around the PA-10's 3 links take 480 kB a waypoint
/// with pairs and 176 bytes without.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Joint values, `N x dof` (rad or m).
    pub q: DMatrix<Real>,
    /// Multipliers, `N x m` (`N x 0` without per-pair results).
    pub multipliers: DMatrix<Real>,
    /// Signed clearances of every link-obstacle pair, `N x m` (m) (`N x 0` without per-pair
    /// results).
    pub clearances: DMatrix<Real>,
    /// Diagnostics per waypoint.
    pub waypoints: Vec<WaypointReport>,
}

impl Trajectory {
    /// An empty trajectory with room for `len` waypoints. Aborts the process when the memory is
    /// not to be had, as any `Vec` does: for sizes that come from a user, use
    /// [`Trajectory::try_with_capacity`].
    pub fn with_capacity(len: usize, dof: usize, constraints: usize) -> Self {
        Self {
            q: DMatrix::zeros(len, dof),
            multipliers: DMatrix::zeros(len, constraints),
            clearances: DMatrix::zeros(len, constraints),
            waypoints: Vec::with_capacity(len),
        }
    }

    /// [`Trajectory::with_capacity`], allocated fallibly: `pairs` columns of multipliers and
    /// clearances (the constraint count, or 0 to keep no per-pair results).
    ///
    /// # Errors
    /// [`AllocationError`] naming the buffer and its size in bytes when it cannot be allocated.
    pub fn try_with_capacity(len: usize, dof: usize, pairs: usize) -> Result<Self, AllocationError> {
        let mut waypoints = Vec::new();
        waypoints.try_reserve_exact(len).map_err(|_| AllocationError {
            what: format!("trajectory reports ({len} waypoints)"),
            bytes: len as u128 * std::mem::size_of::<WaypointReport>() as u128,
        })?;
        Ok(Self {
            q: try_zeros("trajectory q", len, dof)?,
            multipliers: try_zeros("trajectory multipliers", len, pairs)?,
            clearances: try_zeros("trajectory clearances", len, pairs)?,
            waypoints,
        })
    }

    /// Number of waypoints.
    pub fn len(&self) -> usize {
        self.waypoints.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.waypoints.is_empty()
    }

    /// How many waypoints converged.
    pub fn converged_count(&self) -> usize {
        self.waypoints.iter().filter(|w| w.status.is_converged()).count()
    }

    /// Whether every waypoint converged.
    pub fn all_converged(&self) -> bool {
        self.converged_count() == self.len()
    }

    /// Largest flange error over the path (m).
    pub fn max_position_error(&self) -> Real {
        self.waypoints.iter().map(|w| w.position_error).fold(0.0, Real::max)
    }

    /// Smallest clearance over the path (m), `inf` without obstacles.
    pub fn min_clearance(&self) -> Real {
        self.waypoints.iter().map(|w| w.min_clearance).fold(Real::INFINITY, Real::min)
    }

    /// The statuses, in order.
    pub fn statuses(&self) -> impl Iterator<Item = Status> + '_ {
        self.waypoints.iter().map(|w| w.status)
    }
}

/// A `rows x cols` matrix of zeros, or the error naming `what` when it cannot be allocated.
fn try_zeros(what: &str, rows: usize, cols: usize) -> Result<DMatrix<Real>, AllocationError> {
    let too_large = || AllocationError {
        what: format!("{what} ({rows} x {cols})"),
        bytes: rows as u128 * cols as u128 * std::mem::size_of::<Real>() as u128,
    };
    let count = rows.checked_mul(cols).ok_or_else(too_large)?;
    let mut values = Vec::new();
    values.try_reserve_exact(count).map_err(|_| too_large())?;
    values.resize(count, 0.0);
    Ok(DMatrix::from_vec(rows, cols, values))
}
