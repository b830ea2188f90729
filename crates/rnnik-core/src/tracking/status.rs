//! The outcome of one waypoint, as users see it.

use crate::integrate::StopReason;

/// What became of a waypoint. Only `Converged` counts as success.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Residual <= tol, position error <= position_tol, every constraint held.
    Converged,
    /// An equilibrium, but a limit or an obstacle keeps the flange away, or the target is out of reach.
    TargetNotReached,
    /// A cap on steps or right-hand-side evaluations stopped it first.
    StepCap,
    /// The integrator could not make progress.
    Stalled,
    /// A constraint is still violated at the end, or the waypoint's limits admit no
    /// configuration (stop reason `limits_infeasible`).
    Infeasible,
}

impl Status {
    /// Every status name, in declaration order.
    pub const ALL: [Status; 5] =
        [Status::Converged, Status::TargetNotReached, Status::StepCap, Status::Stalled, Status::Infeasible];

    /// `converged`, `target_not_reached`, `step_cap`, `stalled` or `infeasible`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::TargetNotReached => "target_not_reached",
            Status::StepCap => "step_cap",
            Status::Stalled => "stalled",
            Status::Infeasible => "infeasible",
        }
    }

    /// The status of a run that stopped for `stop` with the largest constraint value
    /// `max_violation` (m) against the allowance `constraint_tol` (m).
    pub fn classify(stop: StopReason, max_violation: f64, constraint_tol: f64) -> Self {
        if max_violation > constraint_tol || matches!(stop, StopReason::LimitsInfeasible { .. }) {
            return Status::Infeasible;
        }
        match stop {
            StopReason::Converged => Status::Converged,
            StopReason::Equilibrium | StopReason::Singular { .. } => Status::TargetNotReached,
            StopReason::StepCap | StopReason::EvaluationCap => Status::StepCap,
            StopReason::Stalled { .. } | StopReason::Cancelled => Status::Stalled,
            StopReason::LimitsInfeasible { .. } => Status::Infeasible,
        }
    }

    /// Whether this is [`Status::Converged`].
    pub fn is_converged(&self) -> bool {
        matches!(self, Status::Converged)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Status {
    type Err = crate::error::InputError;

    /// Parses a name of [`Status::as_str`].
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Status::ALL.into_iter().find(|s| s.as_str() == name).ok_or_else(|| crate::error::InputError::UnknownName {
            name: "status",
            value: name.to_string(),
            known: "converged, target_not_reached, step_cap, stalled, infeasible",
        })
    }
}
