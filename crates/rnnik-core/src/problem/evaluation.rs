//! The problem's workspace: cost, constraints and derivatives at the last evaluated configuration.

use nalgebra::{DMatrix, DVector, Matrix3xX, Point3, Vector3};

use crate::Real;
use crate::kinematics::KinematicsData;

/// Everything [`Problem::evaluate`](super::Problem::evaluate) computes at one configuration,
/// allocated once. Read-only from outside the crate: it remembers the configuration it describes,
/// so a new target at the same configuration reuses the kinematics. Constraint `j = segment * n_obstacles + obstacle`.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Joint frames of the configuration.
    pub(crate) kinematics: KinematicsData,
    /// Flange position (base frame, m).
    pub(crate) position: Point3<Real>,
    /// Target minus flange position (m).
    pub(crate) error: Vector3<Real>,
    /// Cost `f = |error|^2 / 2` (m^2).
    pub(crate) cost: Real,
    /// `grad f = -J_p^T error` (length `dof`).
    pub(crate) gradient: DVector<Real>,
    /// Position Jacobian of the flange (3 x dof), filled when derivatives are asked for.
    pub(crate) position_jacobian: Matrix3xX<Real>,
    /// `g_j = safety_margin - clearance_j` (m); `g <= 0` is feasible.
    pub(crate) constraints: DVector<Real>,
    /// Signed clearance of each link-obstacle pair (m).
    pub(crate) clearances: DVector<Real>,
    /// The configuration this evaluation describes, and whether it holds derivatives: a new
    /// target at the same configuration (the next waypoint of a track) reuses the kinematics.
    pub(crate) evaluated_at: DVector<Real>,
    pub(crate) state: EvaluationState,
    /// Column `j` is `grad g_j` (dof x m): the transposed constraint Jacobian, filled when
    /// derivatives are asked for.
    pub(crate) constraint_gradients: DMatrix<Real>,
}

/// What an [`Evaluation`] currently holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EvaluationState {
    /// Nothing yet.
    Empty,
    /// Values at `evaluated_at`, without the Jacobians.
    Values,
    /// Values and Jacobians at `evaluated_at`.
    Derivatives,
}

impl Evaluation {
    /// A workspace for `dof` joints and `constraints` link-obstacle pairs.
    pub(crate) fn new(kinematics: KinematicsData, dof: usize, constraints: usize) -> Self {
        Self {
            kinematics,
            position: Point3::origin(),
            error: Vector3::zeros(),
            cost: 0.0,
            gradient: DVector::zeros(dof),
            position_jacobian: Matrix3xX::zeros(dof),
            constraints: DVector::zeros(constraints),
            clearances: DVector::zeros(constraints),
            constraint_gradients: DMatrix::zeros(dof, constraints),
            evaluated_at: DVector::zeros(dof),
            state: EvaluationState::Empty,
        }
    }

    /// Joint frames of the evaluated configuration.
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kinematics
    }

    /// Flange position (base frame, m).
    pub fn position(&self) -> &Point3<Real> {
        &self.position
    }

    /// Target minus flange position (m).
    pub fn error(&self) -> &Vector3<Real> {
        &self.error
    }

    /// Cost `f = |error|^2 / 2` (m^2).
    pub fn cost(&self) -> Real {
        self.cost
    }

    /// `grad f` (length `dof`).
    pub fn gradient(&self) -> &DVector<Real> {
        &self.gradient
    }

    /// Position Jacobian of the flange (3 x dof), when derivatives were asked for.
    pub fn position_jacobian(&self) -> &Matrix3xX<Real> {
        &self.position_jacobian
    }

    /// `g_j = safety_margin - clearance_j` (m), length `m`.
    pub fn constraints(&self) -> &DVector<Real> {
        &self.constraints
    }

    /// Signed clearance of each link-obstacle pair (m), length `m`.
    pub fn clearances(&self) -> &DVector<Real> {
        &self.clearances
    }

    /// `dof x m`, column `j` is `grad g_j`, when derivatives were asked for.
    pub fn constraint_gradients(&self) -> &DMatrix<Real> {
        &self.constraint_gradients
    }

    /// Flange position error (m).
    pub fn position_error(&self) -> Real {
        self.error.norm()
    }

    /// Smallest signed clearance of any link to any obstacle (m); `inf` without obstacles.
    pub fn min_clearance(&self) -> Real {
        self.clearances.iter().copied().fold(Real::INFINITY, Real::min)
    }

    /// Largest constraint value `max_j g_j`, clipped at 0 (m): how far a constraint is violated.
    pub fn max_violation(&self) -> Real {
        self.constraints.iter().copied().fold(0.0, Real::max)
    }
}
