//! The orientation task: the tool frame's rotation `R(q)` onto the target's `R_d`.
//!
//! With `M = R^T R_d` (the target seen from the tool):
//! - all three weights > 0 (m/rad, per tool axis x, y, z): `r = W log(M)`, the rotation vector of
//!   `M` in the tool frame, weighted; Jacobian (in the sense of [`super`]) `W Jl^-1(log M) R^T J_w`
//!   with `J_w` the angular rows of the geometric Jacobian and `Jl^-1` the inverse left Jacobian of
//!   SO(3) (equivalently `W Jr^-1(log M) R_d^T J_w`). The orientation error is the angle `|log M|`.
//! - one weight 0: that tool axis is free, a task of its own ([`super::FreeAxis`]).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::task::{ErrorKind, Task, TaskInput, TaskRows};
use crate::Real;
use crate::error::SettingsError;
use crate::model::JointKind;
use crate::problem::Goal;

/// How a pose target's orientation is weighed: per tool axis (x, y, z), in m/rad, so that the
/// orientation residual adds to the position residual (m). At most one weight may be zero: that
/// axis is then free.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrientationWeights {
    weights: [Real; 3],
}

impl Default for OrientationWeights {
    fn default() -> Self {
        Self { weights: [1.0; 3] }
    }
}

impl OrientationWeights {
    /// Weights for the tool's x, y and z axes (m/rad), finite and >= 0, at most one of them 0.
    ///
    /// # Errors
    /// [`SettingsError::Invalid`] naming `orientation_weights` when a weight is negative or not
    /// finite, or when two or three are zero (use a position target instead).
    pub fn new(weights: [Real; 3]) -> Result<Self, SettingsError> {
        let this = Self { weights };
        this.validate()?;
        Ok(this)
    }

    /// The weights (m/rad), tool axes x, y, z.
    pub fn weights(&self) -> [Real; 3] {
        self.weights
    }

    /// The free tool axis (0, 1 or 2), if one weight is zero.
    pub fn free_axis(&self) -> Option<usize> {
        self.weights.iter().position(|&w| w == 0.0)
    }

    /// Checks the weights (see [`OrientationWeights::new`]).
    ///
    /// # Errors
    /// As [`OrientationWeights::new`].
    pub fn validate(&self) -> Result<(), SettingsError> {
        for &w in &self.weights {
            if !(w.is_finite() && w >= 0.0) {
                return Err(SettingsError::Invalid {
                    field: "orientation_weights",
                    value: w,
                    requirement: "every weight must be finite and >= 0 (m/rad)",
                });
            }
        }
        let zeros = self.weights.iter().filter(|&&w| w == 0.0).count();
        if zeros > 1 {
            return Err(SettingsError::Invalid {
                field: "orientation_weights",
                value: 0.0,
                requirement: "at most one weight may be 0 (one free tool axis); use a position target to free more",
            });
        }
        Ok(())
    }
}

/// Below this angle (rad) the closed forms switch to their series, which are exact to rounding there.
const SMALL_ANGLE: Real = 1e-6;
/// Below this `sin(theta)` (and `theta < pi / 2`) the logarithm comes from its series in the
/// skew part of the matrix (see [`log_and_coefficient`]); the first omitted term is 1e-17 of the
/// result here.
const SERIES_SINE: Real = 1e-2;
/// Below this angle (rad) the inverse left Jacobian's coefficient comes from its series (first
/// omitted term 1e-17 of it), where the closed form's two terms of order `1 / theta^2` cancel.
const SERIES_ANGLE: Real = 1e-2;

/// The rotation vector `log(m)` (axis times angle, angle in [0, pi]), exact at small angles and
/// well defined up to pi.
pub fn log_so3(m: &Rotation3<Real>) -> Vector3<Real> {
    log_and_coefficient(m).0
}

/// `log(m)`, its angle `theta`, and the coefficient of `[phi]x^2` in the inverse left Jacobian.
///
/// Near the identity (every step of a converging solve) the skew part of `m` gives it by series:
/// `a = vee(m - m^T) / 2 = sin(theta) u`, `phi = a asin(|a|) / |a|`, with `asin(x) / x` and
/// `asin(x)^2` to the order `x^6`: no square root, division or arc tangent on the way to the
/// residual, whose accuracy is that of the skew part (as through the quaternion). Elsewhere
/// through the quaternion with `atan2`, well defined up to pi, and `cot(theta / 2) = w / |v|`.
fn log_and_coefficient(m: &Rotation3<Real>) -> (Vector3<Real>, Real, Real) {
    let r = m.matrix();
    let a = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let s2 = a.norm_squared();
    if s2 < SERIES_SINE * SERIES_SINE && r.trace() > 1.0 {
        let ratio = 1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0)));
        let theta2 = s2 * (1.0 + s2 * (1.0 / 3.0 + s2 * (8.0 / 45.0)));
        return (a * ratio, theta2.sqrt(), coefficient_series(theta2));
    }
    let q = UnitQuaternion::from_rotation_matrix(m);
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    let (phi, theta, cot_half) = if s > SMALL_ANGLE {
        let theta = 2.0 * s.atan2(w);
        (v * (theta / s), theta, w / s)
    } else {
        // angle / s by its series where s is tiny.
        let phi = v * (2.0 / w * (1.0 - s * s / (3.0 * w * w)));
        (phi, phi.norm(), if s > 0.0 { w / s } else { Real::INFINITY })
    };
    (phi, theta, coefficient(theta, cot_half))
}

/// The coefficient `1 / theta^2 - cot(theta / 2) / (2 theta)` of the inverse left Jacobian.
#[inline]
fn coefficient(theta: Real, cot_half: Real) -> Real {
    if theta < SERIES_ANGLE {
        coefficient_series(theta * theta)
    } else {
        1.0 / (theta * theta) - cot_half / (2.0 * theta)
    }
}

/// [`coefficient`] by its series in `theta^2`: `1/12 + theta^2 / 720 + theta^4 / 30240`.
#[inline]
fn coefficient_series(theta2: Real) -> Real {
    1.0 / 12.0 + theta2 * (1.0 / 720.0 + theta2 * (1.0 / 30240.0))
}

/// `[v]x`, the cross-product matrix.
#[inline]
pub(super) fn skew(v: &Vector3<Real>) -> Matrix3<Real> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The inverse left Jacobian of SO(3) at the rotation vector `phi`:
/// `I - [phi]x / 2 + (1 / theta^2 - cot(theta / 2) / (2 theta)) [phi]x^2`, identity at 0, with the
/// coefficient's series `1/12 + theta^2 / 720 + theta^4 / 30240` at small angles. It maps a small
/// rotation `d` applied on the left, `exp(d) exp(phi)`, to the change of `log`: `Jl^-1(phi) d`.
pub fn inverse_left_jacobian(phi: &Vector3<Real>) -> Matrix3<Real> {
    let theta = phi.norm();
    inverse_left_jacobian_with(phi, coefficient(theta, 1.0 / (0.5 * theta).tan()))
}

/// [`inverse_left_jacobian`] with the coefficient of `[phi]x^2` already known.
#[inline]
fn inverse_left_jacobian_with(phi: &Vector3<Real>, c: Real) -> Matrix3<Real> {
    let k = skew(phi);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// The full orientation task (every weight > 0): `r = W log(R^T R_d)` (3 rows, m), its error
/// the angle `|log(R^T R_d)|` (rad); see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    weights: Vector3<Real>,
}

impl Orientation {
    /// The rows for a pose target (`None` for a position target), before the columns.
    #[inline]
    pub(crate) fn angular(&self, input: &TaskInput<'_>) -> Option<Angular> {
        let goal = input.goal.rotation.as_ref()?;
        let m = input.rotation.inverse() * goal;
        let (e, theta, c) = log_and_coefficient(&m);
        let mut a = inverse_left_jacobian_with(&e, c) * input.rotation.matrix().transpose();
        for (row, weight) in self.weights.iter().enumerate() {
            a.row_mut(row).scale_mut(*weight);
        }
        Some(Angular { residual: e.component_mul(&self.weights), matrix: a, error: theta })
    }

    /// The task for `weights`, which must have no zero weight (one zero frees an axis: that is
    /// [`super::FreeAxis`]).
    pub fn new(weights: &OrientationWeights) -> Self {
        Self { weights: Vector3::from(weights.weights) }
    }
}

impl Task for Orientation {
    fn name(&self) -> &'static str {
        "orientation"
    }

    fn max_rows(&self) -> usize {
        3
    }

    fn rows(&self, goal: &Goal) -> usize {
        if goal.rotation.is_some() { 3 } else { 0 }
    }

    fn error_kind(&self) -> ErrorKind {
        ErrorKind::Orientation
    }

    #[inline]
    fn evaluate(&self, input: &TaskInput<'_>, rows: &mut TaskRows<'_>) -> Real {
        let Some(Angular { residual, matrix, error }) = self.angular(input) else { return 0.0 };
        rows.set_residual(residual.as_slice());
        angular_rows(input, &matrix, rows);
        error
    }
}

/// What an orientation task of 3 rows `A J_w` gives before its columns: the residual, `A` and
/// the error. The built-in pose stacks write the columns with the position task's, in one pass.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Angular {
    pub(crate) residual: Vector3<Real>,
    pub(crate) matrix: Matrix3<Real>,
    pub(crate) error: Real,
}

/// Writes the 3 rows' columns `A J_w`, `J_w` the angular rows of the tool's geometric
/// Jacobian (the joint axes of revolute joints, 0 for prismatic ones, world frame).
#[inline]
pub(super) fn angular_rows(input: &TaskInput<'_>, a: &Matrix3<Real>, rows: &mut TaskRows<'_>) {
    let joints = input.robot.joints().iter().zip(&input.kinematics.joint_axes);
    rows.set_columns3(joints.map(|(joint, axis)| match joint.kind {
        JointKind::Revolute => a * axis,
        JointKind::Prismatic => Vector3::zeros(),
    }));
}
