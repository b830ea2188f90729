//! Integration settings: stop criteria, caps and step-control tolerances.

use crate::Real;
use crate::error::SettingsError;

/// Which integrator runs the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Explicit Dormand-Prince 5(4) with error control: the faithful baseline.
    Dopri5,
    /// Linearly implicit (one-stage Rosenbrock) steps with merit-based step control.
    #[default]
    Rosenbrock,
}

impl IntegratorKind {
    /// Every integrator, the default first.
    pub const ALL: [IntegratorKind; 2] = [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5];

    /// The names accepted by [`IntegratorKind::from_name`].
    pub const NAMES: &'static str = "dopri5, rosenbrock";

    /// A fresh integrator of this kind for `dof` joints and `constraints` constraints.
    pub fn build(&self, dof: usize, constraints: usize) -> Box<dyn super::Integrator> {
        match self {
            IntegratorKind::Dopri5 => Box::new(super::Dopri5::new(dof, constraints)),
            IntegratorKind::Rosenbrock => Box::new(super::Rosenbrock::new(dof, constraints)),
        }
    }

    /// Parses `"dopri5"` or `"rosenbrock"`.
    pub fn from_name(name: &str) -> Result<Self, SettingsError> {
        match name {
            "dopri5" => Ok(IntegratorKind::Dopri5),
            "rosenbrock" => Ok(IntegratorKind::Rosenbrock),
            _ => Err(SettingsError::UnknownIntegrator { name: name.to_string(), known: Self::NAMES }),
        }
    }

    /// The integrator's name.
    pub fn as_str(&self) -> &'static str {
        match self {
            IntegratorKind::Dopri5 => "dopri5",
            IntegratorKind::Rosenbrock => "rosenbrock",
        }
    }
}

/// Stop criteria and step control shared by every integrator.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorSettings {
    /// The integrator.
    pub kind: IntegratorKind,
    /// Stop when the network residual is at most this (m^2 scale: it bounds `|J^T r|`, not the error itself).
    pub tol: Real,
    /// ... and the tool is within this of the target position (m) ...
    pub position_tol: Real,
    /// ... and, for a pose target, within this of the target orientation (rad).
    pub orientation_tol: Real,
    /// Cap on steps, accepted plus rejected.
    pub max_steps: usize,
    /// Cap on right-hand-side evaluations.
    pub max_rhs_evals: usize,
    /// Relative tolerance of the local error estimate (Dormand-Prince). It must sit well below
    /// `tol`: an explicit step held at its stability limit leaves noise of about this size in the
    /// state, which would keep the residual above `tol` (at 1e-6 the residual stalls near 1e-7).
    pub rtol: Real,
    /// Absolute tolerance of the local error estimate (Dormand-Prince); see `rtol`.
    pub atol: Real,
    /// Smallest step size before the run counts as stalled (network time, s).
    pub min_step: Real,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::default(),
            tol: 1e-12,
            position_tol: 1e-9,
            orientation_tol: 1e-9,
            max_steps: 20_000,
            max_rhs_evals: 200_000,
            rtol: 1e-12,
            atol: 1e-13,
            min_step: 1e-14,
        }
    }
}

fn positive(field: &'static str, value: Real) -> Result<(), SettingsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SettingsError::Invalid { field, value, requirement: "must be finite and > 0" })
    }
}

impl IntegratorSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SettingsError> {
        positive("tol", self.tol)?;
        positive("position_tol", self.position_tol)?;
        positive("orientation_tol", self.orientation_tol)?;
        positive("rtol", self.rtol)?;
        positive("atol", self.atol)?;
        positive("min_step", self.min_step)?;
        if self.max_steps == 0 {
            return Err(SettingsError::Invalid { field: "max_steps", value: 0.0, requirement: "must be >= 1" });
        }
        if self.max_rhs_evals == 0 {
            return Err(SettingsError::Invalid { field: "max_rhs_evals", value: 0.0, requirement: "must be >= 1" });
        }
        Ok(())
    }
}
