//! The solver: one waypoint (`solve`) or a path of them (`track`), warm-started and checked.

use std::time::Instant;

use nalgebra::{DVector, Point3};

use super::settings::SolverSettings;
use super::solution::Solution;
use super::status::Status;
use super::trajectory::{Trajectory, WaypointReport};
use super::workspace::Workspace;
use crate::Real;
use crate::collision::Obstacle;
use crate::error::{InputError, Result, check_finite};
use crate::integrate::{Integrator, IntegratorKind, Statistics};
use crate::model::Robot;
use crate::network::Network;
use crate::problem::{Bounds, Evaluation, Problem};

/// Plans joint values for flange targets with the projection network: joint position limits,
/// speed limits (when tracking with a time step) and link-obstacle clearance are kept.
///
/// A `Solver` is immutable and `Sync`; each thread solves with its own [`Workspace`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solver {
    problem: Problem,
    settings: SolverSettings,
}

impl Solver {
    /// A solver for `robot` among `obstacles` with `settings` (validated here).
    pub fn new(robot: Robot, obstacles: Vec<Obstacle>, settings: SolverSettings) -> Result<Self> {
        settings.validate()?;
        let problem = Problem::new(robot, obstacles, settings.safety_margin)?;
        Ok(Self { problem, settings })
    }

    /// The problem solved (robot, obstacles, safety margin).
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.problem.robot()
    }

    /// The settings.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// A fresh workspace for this solver (allocate once per thread, reuse for every solve).
    pub fn workspace(&self) -> Workspace {
        Workspace::new(&self.problem)
    }

    /// An empty solution of the right size, for [`Solver::solve_with`].
    pub fn empty_solution(&self) -> Solution {
        Solution::new(self.problem.dof(), self.problem.constraint_count())
    }

    /// Solves for one flange `target` (base frame, m) from `q0` (rad or m, inside the joint
    /// limits) with the joint limits as the box. Allocates a workspace; in a loop use
    /// [`Solver::solve_with`].
    pub fn solve(&self, target: &Point3<Real>, q0: &[Real]) -> Result<Solution> {
        let mut workspace = self.workspace();
        let mut solution = self.empty_solution();
        self.solve_with(&mut workspace, target, q0, &mut solution)?;
        Ok(solution)
    }

    /// [`Solver::solve`] into a reused workspace and solution, without allocating.
    pub fn solve_with(
        &self,
        workspace: &mut Workspace,
        target: &Point3<Real>,
        q0: &[Real],
        out: &mut Solution,
    ) -> Result<()> {
        self.check_target("target", target)?;
        self.robot().check_configuration("q0", q0)?;
        self.prepare(workspace, out);
        // A cold solve depends on its inputs alone: no step size carried over from an earlier one.
        workspace.dopri5.reset();
        workspace.rosenbrock.reset();
        workspace.bounds.set_joint_limits(self.robot());
        let n = self.problem.dof();
        workspace.z.as_mut_slice()[..n].copy_from_slice(q0);
        workspace.z.as_mut_slice()[n..].fill(0.0);
        self.run(workspace, target, out);
        Ok(())
    }

    /// Tracks `waypoints` (base frame, m) from `q0`: every waypoint is solved, the first included,
    /// each warm-started from the previous solution (`q0` for the first). With `dt` (s between
    /// waypoints) the box also holds the speed limits: `|q_k - q_{k-1}| <= v_max dt`.
    pub fn track(&self, waypoints: &[Point3<Real>], q0: &[Real], dt: Option<Real>) -> Result<Trajectory> {
        let mut workspace = self.workspace();
        let mut trajectory =
            Trajectory::with_capacity(waypoints.len(), self.problem.dof(), self.problem.constraint_count());
        self.track_with(&mut workspace, waypoints, q0, dt, &mut trajectory)?;
        Ok(trajectory)
    }

    /// [`Solver::track`] into a reused workspace and trajectory; allocates only when `out` is too
    /// small for the path, never per waypoint.
    pub fn track_with(
        &self,
        workspace: &mut Workspace,
        waypoints: &[Point3<Real>],
        q0: &[Real],
        dt: Option<Real>,
        out: &mut Trajectory,
    ) -> Result<()> {
        for (index, waypoint) in waypoints.iter().enumerate() {
            if let Some(bad) = waypoint.iter().position(|v| !v.is_finite()) {
                return Err(
                    InputError::NonFinite { name: "waypoints", index: 3 * index + bad, value: waypoint[bad] }.into()
                );
            }
        }
        self.robot().check_configuration("q0", q0)?;
        if let Some(dt) = dt
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(
                InputError::OutOfRange { name: "dt", value: dt, requirement: "must be finite and > 0 (s)" }.into()
            );
        }
        let (n, m) = (self.problem.dof(), self.problem.constraint_count());
        let len = waypoints.len();
        if out.q.shape() != (len, n) || out.multipliers.shape() != (len, m) {
            *out = Trajectory::with_capacity(len, n, m);
        }
        out.waypoints.clear();
        out.waypoints.reserve(len);
        // The per-waypoint solution lives in the workspace, so tracking allocates nothing per call.
        let mut solution = std::mem::replace(&mut workspace.solution, Solution::new(0, 0));
        self.prepare(workspace, &mut solution);
        workspace.dopri5.reset();
        workspace.rosenbrock.reset();
        workspace.z.as_mut_slice()[..n].copy_from_slice(q0);
        workspace.z.as_mut_slice()[n..].fill(0.0);
        for (k, target) in waypoints.iter().enumerate() {
            // The box for this waypoint comes from the previous solution, which `z` still holds.
            match dt {
                Some(dt) => workspace.bounds.set_speed_box(self.robot(), &workspace.z.as_slice()[..n], dt),
                None => workspace.bounds.set_joint_limits(self.robot()),
            }
            self.run(workspace, target, &mut solution);
            out.q.row_mut(k).tr_copy_from(&solution.q);
            out.multipliers.row_mut(k).tr_copy_from(&solution.multipliers);
            out.clearances.row_mut(k).tr_copy_from(&solution.clearances);
            out.waypoints.push(WaypointReport::of(&solution));
        }
        workspace.solution = solution;
        Ok(())
    }

    /// Solves every target (base frame, m) independently, in parallel across `threads` worker
    /// threads (`None`: rayon's global pool, one per core). `q0s` is either one configuration
    /// (`dof` values, the seed of every solve) or one per target (`targets.len() * dof` values,
    /// row-major). Results come in input order and are bit-identical to solving one by one,
    /// whatever the thread count.
    pub fn solve_many(&self, targets: &[Point3<Real>], q0s: &[Real], threads: Option<usize>) -> Result<Vec<Solution>> {
        use rayon::prelude::*;
        self.check_batch(targets, q0s)?;
        let n = self.problem.dof();
        let shared_seed = q0s.len() == n;
        let seed = |k: usize| if shared_seed { q0s } else { &q0s[k * n..(k + 1) * n] };
        let work = || {
            targets
                .par_iter()
                .enumerate()
                .map_init(
                    || (self.workspace(), self.empty_solution()),
                    |(workspace, solution), (k, target)| {
                        self.solve_with(workspace, target, seed(k), solution).map(|()| solution.clone())
                    },
                )
                .collect::<Result<Vec<_>>>()
        };
        match threads {
            None => work(),
            Some(count) => {
                if count == 0 {
                    return Err(
                        InputError::OutOfRange { name: "threads", value: 0.0, requirement: "must be >= 1" }.into()
                    );
                }
                match rayon::ThreadPoolBuilder::new().num_threads(count).build() {
                    Ok(pool) => pool.install(work),
                    // No threads could be started: solve on this one, with the same results.
                    Err(_) => {
                        let (mut workspace, mut solution) = (self.workspace(), self.empty_solution());
                        (0..targets.len())
                            .map(|k| {
                                self.solve_with(&mut workspace, &targets[k], seed(k), &mut solution)
                                    .map(|()| solution.clone())
                            })
                            .collect()
                    }
                }
            }
        }
    }

    fn check_target(&self, name: &'static str, target: &Point3<Real>) -> Result<(), InputError> {
        check_finite(name, target.coords.as_slice(), 3)
    }

    /// Makes `workspace` and `out` fit this solver (allocates only when they do not).
    fn prepare(&self, workspace: &mut Workspace, out: &mut Solution) {
        if !workspace.fits(&self.problem) {
            *workspace = self.workspace();
        }
        if out.q.len() != self.problem.dof() || out.multipliers.len() != self.problem.constraint_count() {
            *out = self.empty_solution();
        }
    }

    /// Runs the network from the state in the workspace and fills `out` with the diagnostics.
    fn run(&self, workspace: &mut Workspace, target: &Point3<Real>, out: &mut Solution) {
        let started = Instant::now();
        let Workspace { eval, bounds, z, dz, dopri5, rosenbrock, .. } = workspace;
        let network = Network {
            problem: &self.problem,
            bounds,
            target: *target,
            gain: self.settings.gain,
            alpha: self.settings.alpha,
        };
        // The start may lie outside this waypoint's box only through rounding; the network needs it inside.
        network.project(z);
        let integrator: &mut dyn Integrator = match self.settings.integrator.kind {
            IntegratorKind::Dopri5 => dopri5,
            IntegratorKind::Rosenbrock => rosenbrock,
        };
        let mut stats = Statistics::default();
        let stop = integrator.integrate(&network, eval, z, dz, &self.settings.integrator, &mut stats);
        let n = self.problem.dof();
        out.q.copy_from_slice(&z.as_slice()[..n]);
        out.multipliers.copy_from_slice(&z.as_slice()[n..]);
        out.clearances.copy_from(&eval.clearances);
        out.stop = stop;
        out.stats = stats;
        out.position = eval.position;
        out.position_error = eval.position_error();
        out.min_clearance = eval.min_clearance();
        out.residual = network.residual(dz);
        out.max_violation = eval.max_violation();
        self.kkt_measures(eval, bounds, z, out);
        out.status = Status::classify(stop, out.max_violation, self.settings.constraint_tol);
        out.solve_time = started.elapsed().as_secs_f64();
    }

    /// Stationarity, complementarity and the active count at the final state, from the
    /// evaluation there (alpha = 1, independent of the network's scaling).
    fn kkt_measures(&self, eval: &Evaluation, bounds: &Bounds, z: &DVector<Real>, out: &mut Solution) {
        let n = self.problem.dof();
        let (x, y) = z.as_slice().split_at(n);
        let grads = eval.constraint_gradients.as_slice();
        let mut stationarity = 0.0;
        for i in 0..n {
            let mut w = eval.gradient[i];
            for (j, &yj) in y.iter().enumerate() {
                w += grads[j * n + i] * yj;
            }
            let step = (x[i] - w).clamp(bounds.lower[i], bounds.upper[i]) - x[i];
            stationarity += step * step;
        }
        out.stationarity = Real::sqrt(stationarity);
        out.complementarity = y.iter().zip(eval.constraints.iter()).map(|(yj, gj)| yj * gj.abs()).fold(0.0, Real::max);
        out.active_constraints = eval.constraints.iter().filter(|&&g| g >= -self.settings.active_tol).count();
    }

    /// Runs the input checks of [`Solver::solve_many`] without solving, so a caller that splits a
    /// batch (across processes or machines) can reject bad input before any part of it starts.
    ///
    /// # Errors
    /// [`InputError::SizeMismatch`] when `q0s` holds neither `dof` nor `targets.len() * dof`
    /// values; a non-finite target or start; a start outside the joint limits.
    pub fn check_batch(&self, targets: &[Point3<Real>], q0s: &[Real]) -> Result<()> {
        let n = self.problem.dof();
        let shared_seed = q0s.len() == n;
        if !shared_seed && q0s.len() != targets.len() * n {
            return Err(InputError::SizeMismatch { name: "q0s", got: q0s.len(), expected: targets.len() * n }.into());
        }
        for (k, target) in targets.iter().enumerate() {
            self.check_target("targets", target)?;
            let seed = if shared_seed { q0s } else { &q0s[k * n..(k + 1) * n] };
            self.robot().check_configuration("q0s", seed)?;
        }
        Ok(())
    }
}
