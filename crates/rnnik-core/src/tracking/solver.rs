//! The solver: one waypoint (`solve`) or a path of them (`track`), warm-started and checked.

use std::time::Instant;

use nalgebra::DVector;

use super::diagnostics::Diagnostics;
use super::objectives::{self, TwoStage};
use super::restarts::restart_start;
use super::settings::SolverSettings;
use super::solution::Solution;
use super::status::Status;
use super::swept::{SweptBuffers, SweptReport, certify, joint_reach, pair_ranges};
use super::trajectory::Trajectory;
use super::workspace::Workspace;
use crate::Real;
use crate::cancel::CancelToken;
use crate::collision::{Obstacle, check_obstacle_names};
use crate::error::{Error, InputError, Result};
use crate::integrate::{Integrator, Statistics, StopReason, Tolerances};
use crate::model::Robot;
use crate::network::{Equations, Network};
use crate::problem::{Evaluation, Goal, Pair, PathSoFar, Problem, SelfCollision, Target};

/// Below this ratio of the task Jacobian's smallest to largest singular value a run stopped by
/// a cap short of the target is reported as singular: it was closing in on a singularity.
pub const CAPPED_SINGULAR_RATIO: Real = 0.05;

/// Plans joint values for tool targets (positions or poses) with the projection network: the
/// problem's limits (joint position limits, and speed limits when tracking with a time step) and
/// the clearance of every pair (link-obstacle, and link-link with self-collision on) are kept.
///
/// A `Solver` is immutable and `Sync`; each thread solves with its own [`Workspace`]. Targets are
/// anything that converts into a [`Target`]: a `Point3` (position only), an `Isometry3` or
/// `IsometryMatrix3` (a full pose), or a `Target`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "SolverParts", into = "SolverParts")]
pub struct Solver {
    problem: Problem,
    settings: SolverSettings,
    /// Per-joint motion bounds and per-pair joint ranges of the swept check.
    reach: Vec<Real>,
    ranges: Vec<(usize, usize, usize)>,
    /// The robot's acceleration limits, when the settings give none and the robot has a finite
    /// one ([`Solver::acceleration_limits`]).
    robot_acceleration: Option<Vec<Real>>,
    /// The pairs left out by name, as given (link pairs, and (link, obstacle) pairs).
    ignore_pairs: Vec<(String, String)>,
    /// The problem with the secondary objectives stacked after the tasks, when any is on: the
    /// first of a waypoint's two stages ([`super::objectives`]).
    choice: Option<Problem>,
}

/// The serialised form of a [`Solver`]: what it was built from, checked again when read back.
#[derive(serde::Serialize, serde::Deserialize)]
struct SolverParts {
    robot: Robot,
    obstacles: Vec<Obstacle>,
    settings: SolverSettings,
    ignore_pairs: Vec<(String, String)>,
}

impl From<Solver> for SolverParts {
    fn from(s: Solver) -> Self {
        let ignore_pairs = s.ignore_pairs;
        Self {
            robot: s.problem.robot().clone(),
            obstacles: s.problem.obstacles().to_vec(),
            settings: s.settings.clone(),
            ignore_pairs,
        }
    }
}

impl TryFrom<SolverParts> for Solver {
    type Error = crate::Error;

    fn try_from(p: SolverParts) -> Result<Self> {
        Solver::with_ignored_pairs(p.robot, p.obstacles, p.settings, p.ignore_pairs).map_err(crate::format::refuse)
    }
}

impl Solver {
    /// A solver for `robot` among `obstacles` with `settings` (validated here).
    ///
    /// # Errors
    /// [`crate::SettingsError`] for a bad setting, [`InputError`] for a bad obstacle or one named
    /// like a link of the robot (or `base`).
    pub fn new(robot: Robot, obstacles: Vec<Obstacle>, settings: SolverSettings) -> Result<Self> {
        Self::with_ignored_pairs(robot, obstacles, settings, Vec::new())
    }

    /// [`Solver::new`] whose self-collision (when `settings.self_collision` is on) leaves out the
    /// unordered link pairs in `ignore_pairs` (names from the robot's segments, or `base`).
    ///
    /// # Errors
    /// As [`Solver::new`], and [`crate::ModelError::UnknownSegment`] for an unknown link name.
    pub fn with_ignored_pairs(
        robot: Robot,
        obstacles: Vec<Obstacle>,
        settings: SolverSettings,
        ignore_pairs: Vec<(String, String)>,
    ) -> Result<Self> {
        settings.validate_for(robot.dof())?;
        settings.objectives.validate(&robot)?;
        // A pair is named by its two bodies: an obstacle named like a link would make them ambiguous.
        let bodies = robot
            .segments()
            .iter()
            .map(|s| s.name.as_str())
            .chain([crate::model::BASE_COLUMN])
            .chain(robot.bodies().iter().chain(robot.fixed_bodies()).map(|b| b.link.as_str()));
        check_obstacle_names(&obstacles, bodies)?;
        let mut problem = Problem::new(robot, obstacles, settings.safety_margin)?
            .with_orientation_weights(settings.orientation_weights)
            .without_obstacle_pairs(&ignore_pairs)?;
        if settings.self_collision {
            problem = problem
                .with_self_collision(SelfCollision { margin: settings.self_margin, ignore: ignore_pairs.clone() })?;
        }
        let reach = joint_reach(problem.robot());
        let ranges = pair_ranges(&problem);
        let choice = settings
            .objectives
            .any()
            .then(|| problem.clone().with_objectives(objectives::scaled(&settings.objectives)));
        let robot = problem.robot();
        let robot_acceleration =
            robot.acceleration_limits().any(Real::is_finite).then(|| robot.acceleration_limits().collect());
        Ok(Self { problem, settings, reach, ranges, robot_acceleration, ignore_pairs, choice })
    }

    /// Encodes the solver (robot, obstacles, settings) in rnnik's format ([`crate::format`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::format::to_bytes("solver", self)
    }

    /// Decodes a solver encoded by [`Solver::to_bytes`], validating it as [`Solver::new`] does.
    ///
    /// # Errors
    /// [`InputError::Format`] when the bytes are not an encoded solver or what they hold is invalid.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        Ok(crate::format::from_bytes("solver", bytes)?)
    }

    /// The clearance constraints, in the order of every per-pair vector of a result.
    pub fn pairs(&self) -> &[Pair] {
        self.problem.pairs()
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

    /// Every joint's acceleration limit a track holds (rad/s^2 or m/s^2), when it holds any:
    /// [`SolverSettings::acceleration_limits`], else the robot's own
    /// ([`Robot::with_limits`](crate::Robot::with_limits)) when any of them is finite.
    pub fn acceleration_limits(&self) -> Option<&[Real]> {
        self.settings.acceleration_limits.as_deref().or(self.robot_acceleration.as_deref())
    }

    /// A fresh workspace for this solver (allocate once per thread, reuse for every solve).
    pub fn workspace(&self) -> Workspace {
        Workspace::new(&self.problem, self.choice.as_ref(), self.settings.integrator.kind)
    }

    /// An empty solution of the right size, for [`Solver::solve_with`].
    pub fn empty_solution(&self) -> Solution {
        Solution::new(self.problem.dof(), self.problem.constraint_count())
    }

    /// Solves for one `target` (world frame) from `q0` (rad or m, inside the joint limits) with
    /// the joint limits as the box, restarting as [`SolverSettings::restarts`] says when an attempt
    /// ends unconverged. Allocates a workspace; in a loop use [`Solver::solve_with`].
    ///
    /// # Errors
    /// [`InputError`] for a non-finite target or a bad start.
    pub fn solve(&self, target: impl Into<Target>, q0: &[Real]) -> Result<Solution> {
        let mut workspace = self.workspace();
        let mut solution = self.empty_solution();
        self.solve_with(&mut workspace, target, q0, &mut solution)?;
        Ok(solution)
    }

    /// [`Solver::solve`] into a reused workspace and solution, without allocating.
    ///
    /// # Errors
    /// As [`Solver::solve`].
    pub fn solve_with(
        &self,
        workspace: &mut Workspace,
        target: impl Into<Target>,
        q0: &[Real],
        out: &mut Solution,
    ) -> Result<()> {
        let target = target.into();
        target.check("target", 0)?;
        self.robot().check_configuration("q0", q0)?;
        self.solve_checked(workspace, &target, q0, out)
    }

    /// A cold solve with its restarts, the inputs already checked.
    fn solve_checked(&self, workspace: &mut Workspace, target: &Target, q0: &[Real], out: &mut Solution) -> Result<()> {
        let started = Instant::now();
        self.prepare(workspace, out);
        let goal = Goal::from(target);
        // Every attempt but the last is exploratory: a restart follows it.
        let exploratory = |k: usize| k < self.settings.restarts;
        self.attempt(workspace, &goal, q0, out, exploratory(0))?;
        let mut stats = out.diagnostics.stats;
        let mut attempts = 1;
        if !out.converged() && self.settings.restarts > 0 {
            let mut attempt = std::mem::replace(&mut workspace.attempt, Solution::new(0, 0));
            let mut start = std::mem::take(&mut workspace.start);
            for k in 1..=self.settings.restarts {
                restart_start(self.robot(), self.settings.seed, k, &mut start);
                let outcome = self.attempt(workspace, &goal, &start, &mut attempt, exploratory(k));
                if outcome.is_err() {
                    workspace.attempt = attempt;
                    workspace.start = start;
                    return outcome;
                }
                stats.accumulate(&attempt.diagnostics.stats);
                attempts += 1;
                if attempt.converged() || better(&attempt, out, self.settings.constraint_tol) {
                    std::mem::swap(&mut attempt, out);
                }
                if out.converged() {
                    break;
                }
            }
            workspace.attempt = attempt;
            workspace.start = start;
        }
        out.diagnostics.stats = stats;
        out.diagnostics.attempts = attempts;
        out.diagnostics.solve_time = started.elapsed().as_secs_f64();
        Ok(())
    }

    /// One attempt from `q0`, a cold start: no step size carried over from an earlier run.
    fn attempt(
        &self,
        workspace: &mut Workspace,
        goal: &Goal,
        q0: &[Real],
        out: &mut Solution,
        exploratory: bool,
    ) -> Result<()> {
        workspace.integrator.reset();
        self.problem.fill_box(&PathSoFar::start(self.robot()), &mut workspace.bounds);
        let n = self.problem.dof();
        workspace.z.as_mut_slice()[..n].copy_from_slice(q0);
        workspace.z.as_mut_slice()[n..].fill(0.0);
        self.run(workspace, goal, out, exploratory)
    }

    /// Tracks `waypoints` (world frame) from `q0`: every waypoint is solved, the first included,
    /// each warm-started from the previous solution (`q0` for the first), never restarted (a jump
    /// would break the speed limits). With `dt` (s between waypoints) the box also holds the speed
    /// limits, `|q_k - q_{k-1}| <= v_max dt`, and with [`SolverSettings::acceleration_limits`]
    /// the acceleration limits from the second waypoint on, `|q_k - 2 q_{k-1} + q_{k-2}| <= a
    /// dt^2` (the start is `q_{-1}`). A waypoint whose limits do not meet gets the status
    /// `infeasible` with the stop reason [`StopReason::LimitsInfeasible`] naming the joint.
    ///
    /// # Errors
    /// [`InputError`] for a non-finite waypoint, a bad start or `dt <= 0`.
    pub fn track<T: Copy + Into<Target>>(&self, waypoints: &[T], q0: &[Real], dt: Option<Real>) -> Result<Trajectory> {
        let mut workspace = self.workspace();
        let mut trajectory = Trajectory::try_with_capacity(waypoints.len(), self.problem.dof(), self.pair_columns())?;
        self.track_with(&mut workspace, waypoints, q0, dt, &mut trajectory)?;
        Ok(trajectory)
    }

    /// [`Solver::track`] into a reused workspace and trajectory; allocates only when `out` is too
    /// small for the path, never per waypoint.
    ///
    /// # Errors
    /// As [`Solver::track`].
    pub fn track_with<T: Copy + Into<Target>>(
        &self,
        workspace: &mut Workspace,
        waypoints: &[T],
        q0: &[Real],
        dt: Option<Real>,
        out: &mut Trajectory,
    ) -> Result<()> {
        for (index, waypoint) in waypoints.iter().enumerate() {
            let target: Target = (*waypoint).into();
            target.check("waypoints", index)?;
        }
        self.robot().check_configuration("q0", q0)?;
        if let Some(dt) = dt
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(
                InputError::OutOfRange { name: "dt", value: dt, requirement: "must be finite and > 0 (s)" }.into()
            );
        }
        let (n, m) = (self.problem.dof(), self.pair_columns());
        let len = waypoints.len();
        if out.q.shape() != (len, n) || out.multipliers.shape() != (len, m) || out.clearances.shape() != (len, m) {
            *out = Trajectory::try_with_capacity(len, n, m)?;
        }
        out.waypoints.clear();
        if out.waypoints.capacity() < len {
            *out = Trajectory::try_with_capacity(len, n, m)?;
        }
        out.dt = dt;
        // The per-waypoint solution lives in the workspace, so tracking allocates nothing per call.
        let mut solution = std::mem::replace(&mut workspace.solution, Solution::new(0, 0));
        self.prepare(workspace, &mut solution);
        self.start_track(workspace, q0);
        for (k, waypoint) in waypoints.iter().enumerate() {
            if let Err(e) = self.track_waypoint(workspace, k, &(*waypoint).into(), dt, &mut solution) {
                workspace.solution = solution;
                return Err(e);
            }
            out.q.row_mut(k).tr_copy_from(&solution.q);
            if m > 0 {
                out.multipliers.row_mut(k).tr_copy_from(&solution.multipliers);
                out.clearances.row_mut(k).tr_copy_from(&solution.clearances);
            }
            out.waypoints.push(solution.diagnostics);
        }
        workspace.solution = solution;
        Ok(())
    }

    /// One cold attempt at `target` from `q0` (checked), exploratory (it gives up early, as a
    /// restart would follow), into `out`.
    ///
    /// # Errors
    /// [`Error::Cancelled`].
    pub(crate) fn cold_attempt(
        &self,
        workspace: &mut Workspace,
        target: &Target,
        q0: &[Real],
        out: &mut Solution,
    ) -> Result<()> {
        self.prepare(workspace, out);
        self.attempt(workspace, &Goal::from(target), q0, out, true)
    }

    /// Puts a track's start `q0` (checked) into `workspace`: the state, the previous
    /// configuration, no step size carried over.
    pub(crate) fn start_track(&self, workspace: &mut Workspace, q0: &[Real]) {
        let n = self.problem.dof();
        workspace.integrator.reset();
        workspace.z.as_mut_slice()[..n].copy_from_slice(q0);
        workspace.z.as_mut_slice()[n..].fill(0.0);
        workspace.previous.copy_from_slice(q0);
    }

    /// Solves waypoint `k` of a track (started by [`Solver::start_track`], warm from the waypoint
    /// before) into `solution`, sized for this solver: the box from the path so far, the run,
    /// the swept check when on; then moves the path on.
    ///
    /// # Errors
    /// [`Error::Cancelled`] when the workspace's token is cancelled.
    pub(crate) fn track_waypoint(
        &self,
        workspace: &mut Workspace,
        k: usize,
        target: &Target,
        dt: Option<Real>,
        solution: &mut Solution,
    ) -> Result<()> {
        if workspace.cancel.as_ref().is_some_and(CancelToken::is_cancelled) {
            return Err(Error::Cancelled);
        }
        let started = Instant::now();
        let path = PathSoFar {
            robot: self.robot(),
            previous: Some(&workspace.previous),
            before_previous: (k > 0).then_some(&workspace.before_previous[..]),
            dt,
            acceleration: self.acceleration_limits(),
        };
        self.problem.fill_box(&path, &mut workspace.bounds);
        self.run(workspace, &Goal::from(target), solution, false)?;
        if let Some(cancel) = &workspace.cancel {
            cancel.add_done();
        }
        solution.diagnostics.attempts = 1;
        // The solve's own time: the swept check below is certification, not solving.
        solution.diagnostics.solve_time = started.elapsed().as_secs_f64();
        if self.settings.swept_check {
            let report = certify(
                &self.problem,
                &self.reach,
                &self.ranges,
                &mut workspace.swept,
                &workspace.previous,
                solution.q.as_slice(),
            );
            solution.diagnostics.record_swept(&report);
        }
        std::mem::swap(&mut workspace.previous, &mut workspace.before_previous);
        workspace.previous.copy_from_slice(solution.q.as_slice());
        Ok(())
    }

    /// Solves every target (world frame) independently, as [`Solver::solve`] does (restarts
    /// included), in parallel across `threads` worker threads (`None`: one per core; at most
    /// [`MAX_THREADS`](super::MAX_THREADS), and never more than there are targets), on a pool that
    /// a process forked after a batch rebuilds for itself. `q0s` is either one configuration
    /// (`dof` values, the seed of every solve) or one per target (`targets.len() * dof` values,
    /// row-major). Results come in input order and are bit-identical to solving one by one,
    /// whatever the thread count or batch split.
    ///
    /// # Errors
    /// [`InputError`] for a bad target or start (before anything is solved),
    /// [`crate::SettingsError`] for a thread count out of range.
    pub fn solve_many<T: Copy + Into<Target> + Sync>(
        &self,
        targets: &[T],
        q0s: &[Real],
        threads: Option<usize>,
    ) -> Result<Vec<Solution>> {
        self.solve_many_with(targets, q0s, threads, None)
    }

    /// [`Solver::solve_many`] that stops with [`Error::Cancelled`] soon after `cancel` is
    /// cancelled (every worker checks it before each target and inside long integrations) and
    /// counts finished targets in it.
    ///
    /// # Errors
    /// As [`Solver::solve_many`], and [`Error::Cancelled`].
    pub fn solve_many_with<T: Copy + Into<Target> + Sync>(
        &self,
        targets: &[T],
        q0s: &[Real],
        threads: Option<usize>,
        cancel: Option<&CancelToken>,
    ) -> Result<Vec<Solution>> {
        self.check_batch(targets, q0s)?;
        let n = self.problem.dof();
        let shared_seed = q0s.len() == n;
        let seed = |k: usize| if shared_seed { q0s } else { &q0s[k * n..(k + 1) * n] };
        super::parallel::try_map_init(
            targets.len(),
            threads,
            || {
                let mut workspace = self.workspace();
                workspace.set_cancel(cancel.cloned());
                (workspace, self.empty_solution())
            },
            |(workspace, solution), k| {
                if cancel.is_some_and(CancelToken::is_cancelled) {
                    return Err(Error::Cancelled);
                }
                self.solve_checked(workspace, &targets[k].into(), seed(k), solution)?;
                if let Some(cancel) = cancel {
                    cancel.add_done();
                }
                Ok(solution.clone())
            },
        )
    }

    /// Certifies the clearance (obstacles and self) along each straight joint-space motion of a
    /// path: one report per consecutive pair of rows of `qs` (`rows x dof`, row-major), as the
    /// swept check of a track does (see [`SweptReport`]).
    ///
    /// # Errors
    /// [`InputError`] for a wrong length, a non-finite value or a configuration outside the limits.
    pub fn certify_path(&self, qs: &[Real]) -> Result<Vec<SweptReport>> {
        let n = self.problem.dof();
        if qs.len() % n != 0 {
            return Err(InputError::SizeMismatch { name: "qs", got: qs.len(), expected: (qs.len() / n + 1) * n }.into());
        }
        for row in qs.chunks_exact(n) {
            self.robot().check_configuration("qs", row)?;
        }
        let mut buffers = SweptBuffers::new(&self.problem);
        Ok(qs
            .chunks_exact(n)
            .zip(qs.chunks_exact(n).skip(1))
            .map(|(a, b)| certify(&self.problem, &self.reach, &self.ranges, &mut buffers, a, b))
            .collect())
    }

    /// Columns of a trajectory's per-pair matrices: every pair, or none (see
    /// [`SolverSettings::pair_clearances`]).
    fn pair_columns(&self) -> usize {
        if self.settings.pair_clearances { self.problem.constraint_count() } else { 0 }
    }

    /// Makes `workspace` and `out` fit this solver (allocates only when they do not).
    fn prepare(&self, workspace: &mut Workspace, out: &mut Solution) {
        if !workspace.fits(&self.problem, self.choice.as_ref(), self.settings.integrator.kind) {
            *workspace = self.workspace();
        }
        if out.q.len() != self.problem.dof() || out.multipliers.len() != self.problem.constraint_count() {
            *out = self.empty_solution();
        }
    }

    /// Runs the network from the state in the workspace and fills `out` with the diagnostics
    /// (all but `attempts` and `solve_time`, which the caller owns). An `exploratory` run (a cold
    /// attempt a restart follows) takes Gauss-Newton steps only and gives up once it has taken
    /// [`EXPLORATORY_STEPS`] steps still farther than [`EXPLORATORY_ERROR`] from the target.
    fn run(&self, workspace: &mut Workspace, goal: &Goal, out: &mut Solution, exploratory: bool) -> Result<()> {
        let Workspace { eval, bounds, z, dz, integrator, cancel, stage_start, .. } = workspace;
        let network = Network {
            problem: &self.problem,
            bounds,
            goal: *goal,
            gain: self.settings.gain,
            alpha: self.settings.alpha,
        };
        // The start may lie outside this waypoint's box only through rounding; the network needs it inside.
        network.project(z);
        let integrated = Network { alpha: network.alpha.min(integrator.max_alpha()), ..network };
        let mut settings = self.settings.integrator;
        let mut tolerances = Tolerances::new(&self.settings.integrator, cancel.as_ref());
        if exploratory {
            settings.curvature = false;
            tolerances.give_up_after = EXPLORATORY_STEPS;
            tolerances.give_up_error = EXPLORATORY_ERROR;
        }
        let mut stats = Statistics::default();
        let mut stop = match &self.choice {
            Some(choice) => {
                let stages = TwoStage { choice, start: stage_start };
                objectives::integrate(stages, &integrated, integrator, eval, z, dz, &settings, &tolerances, &mut stats)
            }
            _ => integrator.integrate(&integrated, eval, z, dz, &settings, &tolerances, &mut stats),
        };
        if stop == StopReason::Cancelled {
            return Err(Error::Cancelled);
        }
        // A cap reached near a singular configuration short of the target: the singularity is
        // why (an explicit integrator creeps towards the workspace's edge, where the cost's
        // gradient vanishes, until its caps stop it; measured on the PA-10's boundary: a ratio
        // of 0.004 with 1.7e-4 m still to go).
        if matches!(stop, StopReason::StepCap | StopReason::EvaluationCap)
            && eval.position_error() > self.settings.integrator.position_tol
        {
            let ratio = eval.conditioning();
            if ratio < CAPPED_SINGULAR_RATIO {
                stop = StopReason::Singular { ratio };
            }
        }
        // Limits that admit nothing are the cause whatever the network did in the pinned box.
        if let Some(joint) = bounds.missed {
            stop = StopReason::LimitsInfeasible { joint };
        }
        let n = self.problem.dof();
        out.q.copy_from_slice(&z.as_slice()[..n]);
        out.multipliers.copy_from_slice(&z.as_slice()[n..]);
        out.clearances.copy_from(&eval.clearances);
        out.pose = eval.kinematics.tip;
        let d = &mut out.diagnostics;
        d.stop = stop;
        d.stats = stats;
        d.position_error = eval.position_error();
        d.orientation_error = eval.orientation_error();
        d.min_clearance = eval.min_clearance();
        d.min_self_clearance = eval.min_self_clearance();
        d.residual = network.residual(dz);
        d.max_violation = eval.max_violation();
        self.kkt_measures(&network, eval, z, d);
        d.status = Status::classify(stop, d.max_violation, self.settings.constraint_tol);
        Ok(())
    }

    /// Stationarity, complementarity and the active count at the final state, from the
    /// evaluation there (alpha = 1, independent of the network's scaling).
    fn kkt_measures(&self, network: &Network<'_>, eval: &Evaluation, z: &DVector<Real>, out: &mut Diagnostics) {
        let y = &z.as_slice()[self.problem.dof()..];
        out.stationarity = network.stationarity(eval, z);
        out.complementarity = y.iter().zip(eval.constraints.iter()).map(|(yj, gj)| yj * gj.abs()).fold(0.0, Real::max);
        out.active_constraints = eval.constraints.iter().filter(|&&g| g >= -self.settings.active_tol).count();
    }

    /// Runs the input checks of [`Solver::solve_many`] without solving, so a caller that splits a
    /// batch (across processes or machines) can reject bad input before any part of it starts.
    ///
    /// # Errors
    /// [`InputError::SizeMismatch`] when `q0s` holds neither `dof` nor `targets.len() * dof`
    /// values; a non-finite target or start; a start outside the joint limits.
    pub fn check_batch<T: Copy + Into<Target>>(&self, targets: &[T], q0s: &[Real]) -> Result<()> {
        let n = self.problem.dof();
        let shared_seed = q0s.len() == n;
        if !shared_seed && q0s.len() != targets.len() * n {
            return Err(InputError::SizeMismatch { name: "q0s", got: q0s.len(), expected: targets.len() * n }.into());
        }
        for (k, target) in targets.iter().enumerate() {
            let target: Target = (*target).into();
            target.check("targets", k)?;
            let seed = if shared_seed { q0s } else { &q0s[k * n..(k + 1) * n] };
            self.robot().check_configuration("q0s", seed)?;
        }
        Ok(())
    }
}

/// Steps after which an exploratory attempt (one a restart follows) that is still farther than
/// [`EXPLORATORY_ERROR`] from its target gives up: a fresh start is cheaper than its
/// continuation. Measured on 1,000 cold Panda poses from mid-range with 16 restarts: a converging
/// attempt takes a median of 11 steps; attempts that fail wander for hundreds (some thousands)
/// before their equilibrium. Giving up at 25 steps beyond 1 mm, without the curvature model,
/// cut the instructions per solve by 45 % with 998 of 1,000 converged as before.
const EXPLORATORY_STEPS: usize = 25;
/// See [`EXPLORATORY_STEPS`] (m).
const EXPLORATORY_ERROR: Real = 1e-3;

/// Whether `a` is a better unconverged result than `b`: feasible before infeasible, then the
/// smaller error (position error in m plus orientation error in rad).
fn better(a: &Solution, b: &Solution, constraint_tol: Real) -> bool {
    let feasible = |s: &Solution| s.max_violation <= constraint_tol;
    match (feasible(a), feasible(b)) {
        (true, false) => true,
        (false, true) => false,
        _ => a.position_error + a.orientation_error < b.position_error + b.orientation_error,
    }
}
