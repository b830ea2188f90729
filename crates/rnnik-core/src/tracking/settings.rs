//! Solver settings: the network's constants, the constraint allowance and the integrator's.

use crate::Real;
use crate::error::SettingsError;
use crate::integrate::IntegratorSettings;
use crate::problem::{Objectives, OrientationWeights};

/// The most restarts a cold solve may make.
pub const MAX_RESTARTS: usize = 10_000;

/// Everything that tunes a [`Solver`](super::Solver). Plain data with a `Default`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverSettings {
    /// Network gain `lambda` (1/s of network time).
    pub gain: Real,
    /// Network scaling `alpha` (> 0); any value gives the same equilibria. The linearly implicit
    /// integrator (the default) builds its steps with `alpha` capped at 1, so above 1 it changes
    /// nothing there; below 1 results agree to rounding (measured on 200 targets: the same
    /// statuses from 1e-8 to 1e3).
    pub alpha: Real,
    /// Clearance kept between every link and every obstacle (m): the paper's `ds`.
    pub safety_margin: Real,
    /// How far a constraint may be violated at the end and still count as held (m).
    pub constraint_tol: Real,
    /// A constraint with `g >= -active_tol` counts as active (m) in the diagnostics.
    pub active_tol: Real,
    /// How pose targets weigh orientation (m/rad per tool axis; one zero frees that axis).
    pub orientation_weights: OrientationWeights,
    /// Restarts of a cold solve ([`Solver::solve`](super::Solver::solve), [`Solver::solve_many`](super::Solver::solve_many);
    /// never a track) that ends unconverged: restart `k` starts from point `k` of a scrambled
    /// Halton sequence over the joint limits, the same for every target.
    pub restarts: usize,
    /// Scrambles the restart sequence (any value; the same seed gives the same starts).
    pub seed: u64,
    /// Keep the arm's own links apart (pairs chosen as [`Problem::with_self_collision`](crate::problem::Problem::with_self_collision) says).
    pub self_collision: bool,
    /// Clearance kept between the arm's links when `self_collision` is on (m).
    pub self_margin: Real,
    /// Certify the clearance between consecutive waypoints of a track (see
    /// [`Diagnostics::swept_clearance`](super::Diagnostics::swept_clearance)).
    pub swept_check: bool,
    /// Integrator choice, stop criteria and caps.
    pub integrator: IntegratorSettings,
    /// Whether a [`Trajectory`](super::Trajectory) keeps the clearance and multiplier of every
    /// pair (link-obstacle, then link-link) at every waypoint (`N x m` each, 16 m bytes a waypoint), or only the
    /// smallest clearance in each waypoint's report. Solves and their results are the same
    /// either way; off, huge scenes tracked along long paths fit in memory.
    pub pair_clearances: bool,
    /// Every joint's acceleration limit (rad/s^2 or m/s^2, one per joint, each > 0; `inf` frees
    /// a joint), held by a track with a time step from its second waypoint on:
    /// `|q_k - 2 q_(k-1) + q_(k-2)| <= a dt^2`, the start counting as `q_(-1)`. The first
    /// waypoint has no acceleration bound (the start's velocity is not known, so it is not
    /// assumed to be at rest). `None`: no acceleration limits.
    #[serde(default)]
    pub acceleration_limits: Option<Vec<Real>>,
    /// Secondary objectives (posture, least motion) choosing among redundant solutions, never
    /// at the cost of the tasks' accuracy (off by default; see [`Objectives`]).
    #[serde(default)]
    pub objectives: Objectives,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            gain: 1.0,
            alpha: 1.0,
            safety_margin: 0.01,
            constraint_tol: 1e-9,
            active_tol: 1e-6,
            orientation_weights: OrientationWeights::default(),
            restarts: 0,
            seed: 0,
            self_collision: false,
            self_margin: 0.01,
            swept_check: false,
            integrator: IntegratorSettings::default(),
            pair_clearances: true,
            acceleration_limits: None,
            objectives: Objectives::default(),
        }
    }
}

impl SolverSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let checks: [(&'static str, Real, bool, &'static str); 5] = [
            ("gain", self.gain, self.gain.is_finite() && self.gain > 0.0, "must be finite and > 0"),
            ("alpha", self.alpha, self.alpha.is_finite() && self.alpha > 0.0, "must be finite and > 0"),
            (
                "safety_margin",
                self.safety_margin,
                self.safety_margin.is_finite() && self.safety_margin >= 0.0,
                "must be finite and >= 0 (m)",
            ),
            (
                "constraint_tol",
                self.constraint_tol,
                self.constraint_tol.is_finite() && self.constraint_tol >= 0.0,
                "must be finite and >= 0 (m)",
            ),
            (
                "active_tol",
                self.active_tol,
                self.active_tol.is_finite() && self.active_tol >= 0.0,
                "must be finite and >= 0 (m)",
            ),
        ];
        for (field, value, ok, requirement) in checks {
            if !ok {
                return Err(SettingsError::Invalid { field, value, requirement });
            }
        }
        self.orientation_weights.validate()?;
        if !(self.self_margin.is_finite() && self.self_margin >= 0.0) {
            return Err(SettingsError::Invalid {
                field: "self_margin",
                value: self.self_margin,
                requirement: "must be finite and >= 0 (m)",
            });
        }
        if self.restarts > MAX_RESTARTS {
            return Err(SettingsError::Invalid {
                field: "restarts",
                value: self.restarts as Real,
                requirement: "must be at most 10000",
            });
        }
        if let Some(limits) = &self.acceleration_limits {
            for (index, &value) in limits.iter().enumerate() {
                if value.is_nan() || value <= 0.0 {
                    return Err(SettingsError::InvalidEntry {
                        field: "acceleration_limits",
                        index,
                        value,
                        requirement: "must be > 0 (rad/s^2 or m/s^2; inf for none)",
                    });
                }
            }
        }
        self.objectives.validate_weights()?;
        self.integrator.validate()
    }

    /// [`SolverSettings::validate`], and the per-joint settings' lengths against `dof`.
    ///
    /// # Errors
    /// The first bad field, as [`SolverSettings::validate`]; [`SettingsError::WrongLength`] for
    /// a per-joint setting without one value per joint.
    pub fn validate_for(&self, dof: usize) -> Result<(), SettingsError> {
        self.validate()?;
        if let Some(limits) = &self.acceleration_limits
            && limits.len() != dof
        {
            return Err(SettingsError::WrongLength { field: "acceleration_limits", got: limits.len(), expected: dof });
        }
        Ok(())
    }
}
