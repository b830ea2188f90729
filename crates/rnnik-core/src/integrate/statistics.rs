//! What an integration did and why it stopped.

use crate::Real;

/// Counters of one integration (pinned in tests, so step-control regressions show).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Statistics {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations (each includes one problem evaluation).
    pub rhs_evals: usize,
    /// Jacobian evaluations and factorisations (linearly implicit integrators only).
    pub jacobian_evals: usize,
}

impl Statistics {
    /// Adds another run's counters.
    pub fn accumulate(&mut self, other: &Statistics) {
        self.steps += other.steps;
        self.rejected += other.rejected;
        self.rhs_evals += other.rhs_evals;
        self.jacobian_evals += other.jacobian_evals;
    }
}

/// Why an integration stopped.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum StopReason {
    /// Residual <= `tol` and position error <= `position_tol`.
    Converged,
    /// Residual <= `tol` but the flange is farther than `position_tol` from the target: an
    /// equilibrium where a limit, an obstacle or the workspace's edge keeps it away.
    Equilibrium,
    /// An equilibrium short of the target at a singular configuration (the stretched arm at the
    /// workspace's edge, say): the task Jacobian has lost rank there (its smallest singular value
    /// is below 1e-3 of its largest), so the cost's gradient vanishes before the error does.
    Singular {
        /// Smallest over largest singular value of the task Jacobian at the end.
        ratio: Real,
    },
    /// The cap on steps (accepted plus rejected) was reached.
    StepCap,
    /// The cap on right-hand-side evaluations was reached.
    EvaluationCap,
    /// The step size fell below the smallest allowed, or made no progress.
    Stalled {
        /// The step size when it stopped (s of network time).
        step: Real,
    },
    /// The call was cancelled (its [`crate::CancelToken`]); the solver turns this into
    /// [`crate::Error::Cancelled`], never into a result.
    Cancelled,
    /// The waypoint's limits admit no configuration: at joint `joint` one limit's interval
    /// misses the intersection of those before it (an acceleration box beyond the joint or
    /// speed box, say). The box pinned that joint at the nearest end and the run went on; the
    /// solver reports this instead of the integrator's reason, with the status `infeasible`.
    LimitsInfeasible {
        /// The first joint (index) whose limits do not meet; `usize::MAX` when parsed from a
        /// name, which does not carry it.
        joint: usize,
    },
}

impl StopReason {
    /// A short name: `converged`, `equilibrium`, `singular`, `step_cap`, `evaluation_cap`,
    /// `stalled`, `cancelled`, `limits_infeasible`.
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::Equilibrium => "equilibrium",
            StopReason::Singular { .. } => "singular",
            StopReason::StepCap => "step_cap",
            StopReason::EvaluationCap => "evaluation_cap",
            StopReason::Stalled { .. } => "stalled",
            StopReason::Cancelled => "cancelled",
            StopReason::LimitsInfeasible { .. } => "limits_infeasible",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for StopReason {
    type Err = crate::error::InputError;

    /// Parses a name of [`StopReason::as_str`]; `stalled` gives a step size of NaN (a name does
    /// not carry it).
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Ok(match name {
            "converged" => StopReason::Converged,
            "equilibrium" => StopReason::Equilibrium,
            "singular" => StopReason::Singular { ratio: Real::NAN },
            "step_cap" => StopReason::StepCap,
            "evaluation_cap" => StopReason::EvaluationCap,
            "stalled" => StopReason::Stalled { step: Real::NAN },
            "cancelled" => StopReason::Cancelled,
            "limits_infeasible" => StopReason::LimitsInfeasible { joint: usize::MAX },
            _ => {
                return Err(crate::error::InputError::UnknownName {
                    name: "stop_reason",
                    value: name.to_string(),
                    known: "converged, equilibrium, singular, step_cap, evaluation_cap, stalled, cancelled, limits_infeasible",
                });
            }
        })
    }
}
