//! The result of tracking a path: joint values and diagnostics per waypoint.

use nalgebra::DMatrix;

use super::diagnostics::Diagnostics;
use super::status::Status;
use crate::Real;
use crate::error::{AllocationError, InputError, TimingError};
use crate::timing::{Retimed, TimedTrajectory, TimingLimits, default_joint_names};

/// A tracked path: row `k` of `q` is the solution at waypoint `k`, reached at time `(k + 1) dt`.
///
/// Memory per waypoint: `8 (dof + 2 m)` bytes for the three matrices plus
/// `size_of::<Diagnostics>()` (168 bytes) for the diagnostics, with `m` the number of
/// pairs (link-obstacle and link-link). With [`SolverSettings::pair_clearances`](super::SolverSettings) off the
/// two `N x m` matrices have no columns (`8 dof + 168` bytes a waypoint) and each waypoint keeps
/// the smallest clearance only: 10,000 spheres around the PA-10's 3 links take 480 kB a waypoint
/// with pairs and 224 bytes without.
///
/// Decoding ([`Trajectory::from_bytes`], any serde reader) checks what [`Trajectory::check`]
/// checks, so a decoded trajectory's matrices always have one row per waypoint.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Unchecked")]
pub struct Trajectory {
    /// Joint values, `N x dof` (rad or m).
    #[serde(serialize_with = "crate::format::matrix::serialize")]
    pub q: DMatrix<Real>,
    /// Multipliers, `N x m` (`N x 0` without per-pair results).
    #[serde(serialize_with = "crate::format::matrix::serialize")]
    pub multipliers: DMatrix<Real>,
    /// Signed clearances of every link-obstacle pair, `N x m` (m) (`N x 0` without per-pair
    /// results).
    #[serde(serialize_with = "crate::format::matrix::serialize")]
    pub clearances: DMatrix<Real>,
    /// Diagnostics per waypoint.
    pub waypoints: Vec<Diagnostics>,
    /// Time between waypoints (s) the path was tracked with, `None` without speed limits.
    pub dt: Option<Real>,
}

/// A trajectory as decoded, before [`Trajectory::check`]: the same fields in the same order.
#[derive(serde::Deserialize)]
struct Unchecked {
    #[serde(with = "crate::format::matrix")]
    q: DMatrix<Real>,
    #[serde(with = "crate::format::matrix")]
    multipliers: DMatrix<Real>,
    #[serde(with = "crate::format::matrix")]
    clearances: DMatrix<Real>,
    waypoints: Vec<Diagnostics>,
    dt: Option<Real>,
}

impl TryFrom<Unchecked> for Trajectory {
    type Error = String;

    fn try_from(u: Unchecked) -> Result<Self, String> {
        let trajectory = Trajectory {
            q: u.q,
            multipliers: u.multipliers,
            clearances: u.clearances,
            waypoints: u.waypoints,
            dt: u.dt,
        };
        trajectory.check().map_err(crate::format::refuse)?;
        Ok(trajectory)
    }
}

impl Trajectory {
    /// Checks the shapes a tracked path has: `q`, `multipliers` and `clearances` with one row per
    /// waypoint, the two per-pair matrices of one width, and `dt` (when given) finite and > 0.
    ///
    /// # Errors
    /// What is inconsistent, as a sentence.
    pub fn check(&self) -> Result<(), String> {
        let n = self.waypoints.len();
        for (name, m) in [("q", &self.q), ("multipliers", &self.multipliers), ("clearances", &self.clearances)] {
            if m.nrows() != n {
                return Err(format!("`{name}` has {} rows for {n} waypoints", m.nrows()));
            }
        }
        if self.multipliers.ncols() != self.clearances.ncols() {
            return Err(format!(
                "`multipliers` has {} columns and `clearances` {}: one per pair in both",
                self.multipliers.ncols(),
                self.clearances.ncols()
            ));
        }
        if let Some(dt) = self.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
            return Err(format!("`dt` = {dt} must be finite and > 0"));
        }
        Ok(())
    }

    /// An empty trajectory with room for `len` waypoints. Aborts the process when the memory is
    /// not to be had, as any `Vec` does: for sizes that come from a user, use
    /// [`Trajectory::try_with_capacity`].
    pub fn with_capacity(len: usize, dof: usize, constraints: usize) -> Self {
        Self {
            q: DMatrix::zeros(len, dof),
            multipliers: DMatrix::zeros(len, constraints),
            clearances: DMatrix::zeros(len, constraints),
            waypoints: Vec::with_capacity(len),
            dt: None,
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
            bytes: len as u128 * std::mem::size_of::<Diagnostics>() as u128,
        })?;
        Ok(Self {
            q: try_zeros("trajectory q", len, dof)?,
            multipliers: try_zeros("trajectory multipliers", len, pairs)?,
            clearances: try_zeros("trajectory clearances", len, pairs)?,
            waypoints,
            dt: None,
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

    /// Largest tool position error over the path (m).
    pub fn max_position_error(&self) -> Real {
        self.waypoints.iter().map(|w| w.position_error).fold(0.0, Real::max)
    }

    /// Largest orientation error over the path (rad; 0 for position targets).
    pub fn max_orientation_error(&self) -> Real {
        self.waypoints.iter().map(|w| w.orientation_error).fold(0.0, Real::max)
    }

    /// Smallest link-link clearance over the path (m), `inf` without self-collision.
    pub fn min_self_clearance(&self) -> Real {
        self.waypoints.iter().map(|w| w.min_self_clearance).fold(Real::INFINITY, Real::min)
    }

    /// Smallest clearance over the path (m), `inf` without obstacles.
    pub fn min_clearance(&self) -> Real {
        self.waypoints.iter().map(|w| w.min_clearance).fold(Real::INFINITY, Real::min)
    }

    /// How many waypoints' motions the swept check did not certify clear (`contact` or
    /// `undecided`), and the smallest certified bound (m; NaN without the check).
    pub fn swept_summary(&self) -> (usize, Real) {
        let unclear = self
            .waypoints
            .iter()
            .filter(|w| matches!(w.swept_status, super::SweptStatus::Contact | super::SweptStatus::Undecided))
            .count();
        let worst = self.waypoints.iter().map(|w| w.swept_clearance).filter(|b| !b.is_nan()).fold(Real::NAN, Real::min);
        (unclear, worst)
    }

    /// The statuses, in order.
    pub fn statuses(&self) -> impl Iterator<Item = Status> + '_ {
        self.waypoints.iter().map(|w| w.status)
    }

    /// The joint path `q` (the waypoints' solutions, row 0 first; a track's start is not part
    /// of it) retimed time-optimally under per-joint `velocity_limits` and
    /// `acceleration_limits` (rad/s and rad/s^2, or m/s and m/s^2; each > 0, `inf` for none),
    /// starting and ending at rest: see [`Retimed::new`](crate::timing::Retimed::new). Joints
    /// are named `joint_1`, ...; rename them through [`TimedTrajectory::joint_names`].
    ///
    /// # Errors
    /// [`TimingError`]: a wrong number of limits, a limit not > 0, a path of fewer than 2
    /// distinct configurations, a non-finite value.
    pub fn retime(
        &self,
        velocity_limits: &[Real],
        acceleration_limits: &[Real],
    ) -> Result<TimedTrajectory, TimingError> {
        let dof = self.q.ncols();
        let rows: Vec<Real> = self.q.row_iter().flat_map(|r| r.iter().copied().collect::<Vec<_>>()).collect();
        let limits = TimingLimits { velocity: velocity_limits.to_vec(), acceleration: acceleration_limits.to_vec() };
        Ok(Retimed::new(&rows, dof, default_joint_names(dof), &limits, None)?.trajectory)
    }

    /// Encodes the trajectory in rnnik's format ([`crate::format`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::format::to_bytes("trajectory", self)
    }

    /// Decodes a trajectory encoded by [`Trajectory::to_bytes`], checked as [`Trajectory::check`]
    /// says.
    ///
    /// # Errors
    /// [`InputError::Format`] when the bytes are not an encoded trajectory, or hold an
    /// inconsistent one.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, InputError> {
        crate::format::from_bytes("trajectory", bytes)
    }

    /// Writes the trajectory to `path` in rnnik's format.
    ///
    /// # Errors
    /// [`InputError::Io`] when the file cannot be written.
    pub fn save(&self, path: &std::path::Path) -> Result<(), InputError> {
        std::fs::write(path, self.to_bytes())
            .map_err(|e| InputError::Io { path: path.to_path_buf(), reason: e.to_string() })
    }

    /// Reads a trajectory written by [`Trajectory::save`].
    ///
    /// # Errors
    /// [`InputError::Io`] when the file cannot be read, [`InputError::Format`] when it does not
    /// hold a trajectory.
    pub fn load(path: &std::path::Path) -> Result<Self, InputError> {
        let bytes =
            std::fs::read(path).map_err(|e| InputError::Io { path: path.to_path_buf(), reason: e.to_string() })?;
        Self::from_bytes(&bytes)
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
