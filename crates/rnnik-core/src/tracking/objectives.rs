//! Secondary objectives kept second: a waypoint with objectives is solved in two stages.
//!
//! 1. **Choice.** From the run's start, a few steps of the network on the problem whose cost
//!    stacks the objectives' rows after the tasks' (`1/2 |r|^2 + sum_o 1/2 w_o |q - q_o|^2`),
//!    under the same box and clearance constraints. A linearly implicit step of that cost moves
//!    the configuration along the tasks' self-motion towards the objectives' optimum (the task
//!    rows do not resist a motion they do not see) while it moves towards the target, so its
//!    answer is the objectives' choice among the redundant solutions near the start.
//! 2. **Finish.** From that answer, the network on the tasks alone with the solver's own stop
//!    test: the answer is held to `position_tol` and `orientation_tol` exactly as a waypoint
//!    without objectives is. Its Gauss-Newton steps are the least-norm corrections of the task
//!    error, which leave the self-motion the first stage chose (to first order) where it is.
//! 3. **Fallback.** When the finish ends unconverged, the waypoint is solved again from its own
//!    start on the tasks alone, as it would have been without objectives: objectives never cost
//!    a waypoint its convergence.
//!
//! Why not a null-space term `-N grad phi` in the network (`N = I - J^+ J`): its equilibria are
//! those of the hierarchy, but the stop test would then wait for the objective's stationarity
//! on the self-motion manifold, which a linearisation without `dN/dq` reaches only linearly
//! (the rate is the manifold's curvature times the distance to `q_ref`, about 1), and `J^+`
//! is undefined at the singular configurations the solver must still report. Why not weights
//! that decay with the task error: near the target (every warm-started waypoint of a track) the
//! weight has decayed and the objective does nothing. The two stages reuse the task stack (an
//! objective is a task of one file), both integrators and the stop test unchanged.

use nalgebra::DVector;

use crate::Real;
use crate::integrate::{AnyIntegrator, Integrator, IntegratorSettings, Statistics, StopReason, StopTest, Tolerances};
use crate::network::{Equations, Network};
use crate::problem::{Evaluation, Objectives, Problem};

/// The objectives' weights in the choice stage's cost are the settings' times this (m^2 per
/// rad^2 of weight 1), and its steps are taken at network time `1 / (CHOICE_SCALE lambda
/// alpha)`. Against the task rows' `J^T J` (squared singular values of 1e-2 to 1 m^2/rad^2 on
/// the PA-10 away from singularities) the scaled weight is negligible, so a step leaves the
/// tasks' directions to Gauss-Newton and acts on the self-motion alone: the regularised
/// null-space projector `(J^T J + e I)^-1 e I -> I - J^+ J` as `e -> 0`. There a step of that
/// size moves `w / (1 + w)` of the way to the objectives' optimum (`w` the summed weights).
pub(crate) const CHOICE_SCALE: Real = 1e-7;

/// Accepted steps of the choice stage for a warm start (the waypoints of a track after the
/// first): one, the step a track's waypoint takes first anyway.
pub(crate) const WARM_CHOICE_STEPS: usize = 1;
/// Accepted steps of the choice stage for a cold start (a cold solve, a track's first
/// waypoint), whose first steps are damped far from the target: enough for the step to grow
/// to the full size.
pub(crate) const COLD_CHOICE_STEPS: usize = 8;
/// Tries (accepted or rejected steps) the choice stage may take per accepted step it is allowed.
pub(crate) const CHOICE_TRIES: usize = 4;

/// The choice stage's stop test: `steps` accepted steps, at most `CHOICE_TRIES` tries each, or
/// what the solver's own test says first (a cancellation, a cap, an equilibrium).
struct ChoiceBudget<'a> {
    tolerances: &'a Tolerances<'a>,
    steps: usize,
}

impl StopTest for ChoiceBudget<'_> {
    fn accepted<E: Equations + ?Sized>(
        &self,
        equations: &E,
        eval: &Evaluation,
        z: &DVector<Real>,
        dz: &DVector<Real>,
        stats: &Statistics,
    ) -> Option<StopReason> {
        if stats.steps >= self.steps {
            return Some(StopReason::StepCap);
        }
        self.tolerances.accepted(equations, eval, z, dz, stats)
    }

    fn rejected(&self, stats: &Statistics) -> Option<StopReason> {
        if stats.rejected >= CHOICE_TRIES * self.steps {
            return Some(StopReason::StepCap);
        }
        self.tolerances.rejected(stats)
    }
}

/// The objectives of the choice stage's cost: `objectives` with the weights times [`CHOICE_SCALE`].
pub(crate) fn scaled(objectives: &Objectives) -> Objectives {
    Objectives {
        posture_weight: CHOICE_SCALE * objectives.posture_weight,
        least_motion_weight: CHOICE_SCALE * objectives.least_motion_weight,
        posture: objectives.posture.clone(),
    }
}

/// What the two stages need beyond the primary network's own state.
pub(crate) struct TwoStage<'a> {
    /// The problem with the objectives stacked after the tasks (its pairs are the primary's).
    pub(crate) choice: &'a Problem,
    /// The run's start, kept for the fallback.
    pub(crate) start: &'a mut DVector<Real>,
}

/// Runs the two stages (see the module docs) from the state in `z`, the primary network being
/// `network`; returns the stop reason of the run that stands and accumulates every stage's
/// statistics into `stats`. `eval` (made for the choice problem, the taller stack: the primary
/// problem evaluates into it as well, so that a change of stage at one configuration only
/// re-evaluates the tasks), `z` and `dz` end as a run without objectives leaves them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate(
    stages: TwoStage<'_>,
    network: &Network<'_>,
    integrator: &mut AnyIntegrator,
    eval: &mut Evaluation,
    z: &mut DVector<Real>,
    dz: &mut DVector<Real>,
    settings: &IntegratorSettings,
    tolerances: &Tolerances<'_>,
    stats: &mut Statistics,
) -> StopReason {
    let TwoStage { choice, start } = stages;
    let n = network.problem.dof();
    start.copy_from(z);
    // Least motion measures from where the waypoint starts: the previous solution of a track,
    // the start of a cold solve.
    eval.set_previous(&z.as_slice()[..n]);
    let chooser = Network { problem: choice, ..*network };
    let carried = integrator.carried_step();
    // A warm start takes its first step at the size of CHOICE_SCALE (see there); a cold one
    // lets the integrator damp its first steps far from the target.
    let steps = if carried.is_some() {
        integrator.carry_step(Some(1.0 / (CHOICE_SCALE * chooser.gain * chooser.alpha)));
        WARM_CHOICE_STEPS
    } else {
        COLD_CHOICE_STEPS
    };
    let budget = ChoiceBudget { tolerances, steps };
    let mut choice_stats = Statistics::default();
    let chosen = integrator.integrate(&chooser, eval, z, dz, settings, &budget, &mut choice_stats);
    stats.accumulate(&choice_stats);
    if chosen == StopReason::Cancelled {
        return chosen;
    }
    integrator.carry_step(carried);
    let mut finish = Statistics::default();
    let stop = integrator.integrate(network, eval, z, dz, settings, tolerances, &mut finish);
    stats.accumulate(&finish);
    if matches!(stop, StopReason::Converged | StopReason::Cancelled) {
        return stop;
    }
    z.copy_from(start);
    integrator.carry_step(carried);
    let mut fallback = Statistics::default();
    let stop = integrator.integrate(network, eval, z, dz, settings, tolerances, &mut fallback);
    stats.accumulate(&fallback);
    stop
}
