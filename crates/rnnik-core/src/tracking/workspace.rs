//! The reusable per-thread workspace of a solver: nothing in a solve allocates outside it.

use nalgebra::DVector;

use super::solution::Solution;
use super::swept::SweptBuffers;
use crate::Real;
use crate::cancel::CancelToken;
use crate::integrate::{AnyIntegrator, IntegratorKind};
use crate::problem::{Bounds, Evaluation, Problem};

/// Scratch memory for [`Solver`](super::Solver): the problem evaluation, the box, the network
/// state and the integrator with its buffers. Make one per thread with
/// [`Solver::workspace`](super::Solver::workspace) and reuse it for every solve.
#[derive(Debug)]
pub struct Workspace {
    pub(crate) eval: Evaluation,
    pub(crate) bounds: Bounds,
    pub(crate) z: DVector<Real>,
    pub(crate) dz: DVector<Real>,
    pub(crate) integrator: AnyIntegrator,
    pub(crate) kind: IntegratorKind,
    /// Scratch solution for the waypoints of a track.
    pub(crate) solution: Solution,
    /// Scratch solution for the attempts of a restarted solve.
    pub(crate) attempt: Solution,
    /// A restart's start configuration.
    pub(crate) start: Vec<Real>,
    pub(crate) dof: usize,
    pub(crate) constraints: usize,
    /// Checked once per waypoint and by the integrator, when set.
    pub(crate) cancel: Option<CancelToken>,
    /// The swept-clearance check's buffers.
    pub(crate) swept: SweptBuffers,
    /// The previous waypoint's joint values (a track's start before its first waypoint), for
    /// the limits and the swept check.
    pub(crate) previous: Vec<Real>,
    /// The joint values before `previous`, for the limits.
    pub(crate) before_previous: Vec<Real>,
    /// A waypoint's start while its objectives are chosen (`dof + constraints` values).
    pub(crate) stage_start: DVector<Real>,
}

impl Workspace {
    /// A workspace for `problem` solved with the integrator `kind`.
    pub(crate) fn new(problem: &Problem, choice: Option<&Problem>, kind: IntegratorKind) -> Self {
        let (dof, constraints) = (problem.dof(), problem.constraint_count());
        Self {
            // With objectives, one evaluation sized for their taller stack serves both stages.
            eval: choice.unwrap_or(problem).evaluation(),
            bounds: Bounds::joint_limits(problem.robot()),
            z: DVector::zeros(dof + constraints),
            dz: DVector::zeros(dof + constraints),
            integrator: kind.build(dof, constraints),
            kind,
            solution: Solution::new(dof, constraints),
            attempt: Solution::new(dof, constraints),
            start: vec![0.0; dof],
            dof,
            constraints,
            cancel: None,
            swept: SweptBuffers::new(problem),
            previous: vec![0.0; dof],
            before_previous: vec![0.0; dof],
            stage_start: DVector::zeros(dof + constraints),
        }
    }

    /// Makes every later solve and track with this workspace stop with
    /// [`Error::Cancelled`](crate::Error::Cancelled) once `token` is cancelled (checked once per
    /// waypoint and every [`CHECK_EVERY`](crate::cancel::CHECK_EVERY) integrator steps), and count
    /// its finished waypoints in the token; `None` removes the token.
    pub fn set_cancel(&mut self, token: Option<CancelToken>) {
        self.cancel = token;
    }

    /// Whether the workspace was made for a problem of this size and this integrator.
    pub(crate) fn fits(&self, problem: &Problem, choice: Option<&Problem>, kind: IntegratorKind) -> bool {
        self.dof == problem.dof()
            && self.constraints == problem.constraint_count()
            && self.kind == kind
            && self.eval.fits(choice.unwrap_or(problem))
    }
}
