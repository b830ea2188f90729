//! The result of one waypoint solve, with the diagnostics that show what it satisfies.

use nalgebra::{DVector, IsometryMatrix3, Point3};

use super::diagnostics::Diagnostics;
use crate::Real;

/// Joint values and the evidence for them. The scalar diagnostics are one [`Diagnostics`]
/// record, reached as fields of the solution (`solution.status`, `solution.position_error`) by
/// `Deref`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Unchecked")]
pub struct Solution {
    /// Joint values (rad or m), length `dof`.
    pub q: DVector<Real>,
    /// Constraint multipliers `y >= 0`, one per pair ([`Solver::pairs`](super::Solver::pairs) order).
    pub multipliers: DVector<Real>,
    /// Signed clearance of each pair (m), same order.
    pub clearances: DVector<Real>,
    /// Tool pose reached (world frame).
    pub pose: IsometryMatrix3<Real>,
    /// Status, errors, clearances, KKT measures, counters.
    pub diagnostics: Diagnostics,
}

/// A solution as decoded, before its shapes are checked: the same fields in the same order.
#[derive(serde::Deserialize)]
struct Unchecked {
    q: DVector<Real>,
    multipliers: DVector<Real>,
    clearances: DVector<Real>,
    pose: IsometryMatrix3<Real>,
    diagnostics: Diagnostics,
}

impl TryFrom<Unchecked> for Solution {
    type Error = String;

    fn try_from(u: Unchecked) -> Result<Self, String> {
        if u.multipliers.len() != u.clearances.len() {
            return Err(crate::format::refuse(format!(
                "{} multipliers for {} clearances: one per pair in both",
                u.multipliers.len(),
                u.clearances.len()
            )));
        }
        Ok(Solution {
            q: u.q,
            multipliers: u.multipliers,
            clearances: u.clearances,
            pose: u.pose,
            diagnostics: u.diagnostics,
        })
    }
}

impl std::ops::Deref for Solution {
    type Target = Diagnostics;

    fn deref(&self) -> &Diagnostics {
        &self.diagnostics
    }
}

impl Solution {
    /// An empty solution sized for `dof` joints and `constraints` pairs, to be filled by
    /// [`Solver::solve_with`](super::Solver::solve_with).
    pub fn new(dof: usize, constraints: usize) -> Self {
        Self {
            q: DVector::zeros(dof),
            multipliers: DVector::zeros(constraints),
            clearances: DVector::zeros(constraints),
            pose: IsometryMatrix3::identity(),
            diagnostics: Diagnostics::default(),
        }
    }

    /// Tool position reached (world frame, m).
    pub fn position(&self) -> Point3<Real> {
        Point3::from(self.pose.translation.vector)
    }

    /// Encodes the solution in rnnik's format ([`crate::format`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::format::to_bytes("solution", self)
    }

    /// Decodes a solution encoded by [`Solution::to_bytes`] (one multiplier per clearance).
    ///
    /// # Errors
    /// [`crate::InputError::Format`] when the bytes are not an encoded solution, or hold an
    /// inconsistent one.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, crate::InputError> {
        crate::format::from_bytes("solution", bytes)
    }
}
