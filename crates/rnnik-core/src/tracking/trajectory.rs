//! The result of tracking a path: joint values and diagnostics per waypoint.

use nalgebra::DMatrix;

use super::diagnostics::Diagnostics;
use super::status::Status;
use crate::Real;
use crate::error::InputError;

/// A tracked path: row `k` of `q` is the solution at waypoint `k`, reached at time `(k + 1) dt`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Joint values, `N x dof` (rad or m).
    pub q: DMatrix<Real>,
    /// Multipliers, `N x m`.
    pub multipliers: DMatrix<Real>,
    /// Signed clearances of every link-obstacle pair, `N x m` (m).
    pub clearances: DMatrix<Real>,
    /// Diagnostics per waypoint.
    pub waypoints: Vec<Diagnostics>,
    /// Time between waypoints (s) the path was tracked with, `None` without speed limits.
    pub dt: Option<Real>,
}

impl Trajectory {
    /// An empty trajectory with room for `len` waypoints.
    pub fn with_capacity(len: usize, dof: usize, constraints: usize) -> Self {
        Self {
            q: DMatrix::zeros(len, dof),
            multipliers: DMatrix::zeros(len, constraints),
            clearances: DMatrix::zeros(len, constraints),
            waypoints: Vec::with_capacity(len),
            dt: None,
        }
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

    /// Smallest clearance over the path (m), `inf` without obstacles.
    pub fn min_clearance(&self) -> Real {
        self.waypoints.iter().map(|w| w.min_clearance).fold(Real::INFINITY, Real::min)
    }

    /// The statuses, in order.
    pub fn statuses(&self) -> impl Iterator<Item = Status> + '_ {
        self.waypoints.iter().map(|w| w.status)
    }

    /// Encodes the trajectory in rnnik's format ([`crate::format`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::format::to_bytes("trajectory", self)
    }

    /// Decodes a trajectory encoded by [`Trajectory::to_bytes`].
    ///
    /// # Errors
    /// [`InputError::Format`] when the bytes are not an encoded trajectory.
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
