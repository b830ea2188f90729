//! Path-wide planning: joint values for every waypoint of a path, each within its tolerances,
//! every joint step within a limit, every clearance kept and every motion between waypoints
//! certified clear, or an honest account of why none was found.
//!
//! The search (a variant of Descartes' and of bidirectional trackers'):
//! 1. **Starts**: with `q0` the path starts there; otherwise up to `branches` distinct IK
//!    solutions of waypoint 0, from cold solves at the seeded restart starts (two solutions are
//!    one branch when no joint differs by more than `same_branch`).
//! 2. **Branches**: each start is tracked forward, warm, waypoint by waypoint, in parallel, with
//!    the step limit as the box (the speed box at `dt`, or at dt = 1 with the steps as speeds),
//!    until a waypoint fails its contract: that waypoint is where the branch died.
//! 3. **Re-seeding**: while no branch is whole, the furthest waypoint any branch died at gets
//!    `reseeds` fresh IK solutions; each is tracked *backwards* to waypoint 0 (the contract is
//!    symmetric: a step limit and a swept motion hold both ways) and, if it gets there (and joins
//!    `q0` within one step when a start is given), forwards to the end. Each re-seed that dies
//!    further on moves the front; at most `max_recoveries` rounds.
//! 4. **Choice**: of the whole branches, the shortest joint path (the sum of `|q_k - q_(k-1)|`),
//!    verified by one forward pass that re-solves every waypoint at its chosen configuration
//!    and certifies every motion, so the trajectory's diagnostics are those of the path returned.
//!
//! Deterministic for a seed (the starts are the seeded Halton restarts, the branches run in a
//! fixed order whatever the thread count), bounded by its caps, never by wall time.

use super::parallel::try_map_init;
use super::restarts::restart_start;
use super::solution::Solution;
use super::solver::Solver;
use super::status::Status;
use super::swept::SweptStatus;
use super::trajectory::Trajectory;
use super::workspace::Workspace;
use crate::Real;
use crate::cancel::CancelToken;
use crate::error::{Error, InputError, SettingsError};
use crate::model::JointLimits;
use crate::problem::Target;

type Result<T> = std::result::Result<T, Error>;

/// What a plan may try, and the step limit it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// The largest step of each joint between two waypoints (rad or m, each > 0). `None`: the
    /// robot's speed limits times `dt`.
    pub max_joint_step: Option<Vec<Real>>,
    /// Time between waypoints (s); needed when `max_joint_step` is `None`. With it the
    /// acceleration limits hold too ([`Solver::acceleration_limits`]).
    pub dt: Option<Real>,
    /// The seed of the starts' Halton sequence.
    pub seed: u64,
    /// The most distinct starts at waypoint 0 (without `q0`), >= 1.
    pub branches: usize,
    /// Cold solves tried at waypoint 0 to find them, >= 1.
    pub start_attempts: usize,
    /// Fresh IK solutions tried at a waypoint where every branch died, per round.
    pub reseeds: usize,
    /// Rounds of re-seeding, at most.
    pub max_recoveries: usize,
    /// Two solutions are one branch when no joint differs by more than this (rad or m).
    pub same_branch: Real,
    /// Worker threads for the branches (`None`: one per core).
    pub threads: Option<usize>,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            max_joint_step: None,
            dt: None,
            seed: 0,
            branches: 8,
            start_attempts: 64,
            reseeds: 16,
            max_recoveries: 16,
            same_branch: 0.1,
            threads: None,
        }
    }
}

/// Where a branch started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BranchOrigin {
    /// At waypoint 0 (the given `q0`, or a cold IK solution there).
    Start,
    /// A re-seed: an IK solution at this waypoint, tracked backwards to 0 and forwards to the end.
    Reseed(usize),
}

/// What became of one branch.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BranchReport {
    /// Where it started.
    pub origin: BranchOrigin,
    /// The waypoint whose contract it could not meet (`None`: it is whole).
    pub died_at: Option<usize>,
    /// Why, in words (`None` when whole).
    pub cause: Option<String>,
    /// Its joint path length so far (the sum of `|q_k - q_(k-1)|`, rad or m).
    pub length: Real,
}

/// What the search tried.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanReport {
    /// Every branch, in the order tried.
    pub branches: Vec<BranchReport>,
    /// Cold IK solves made (starts and re-seeds).
    pub cold_solves: usize,
    /// Rounds of re-seeding run.
    pub recoveries: usize,
    /// Waypoints solved in all (every branch, both directions, and the final pass).
    pub waypoints_solved: usize,
    /// The branch chosen (index into `branches`), when one is whole.
    pub chosen: Option<usize>,
    /// Its joint path length (rad or m; infinite without one).
    pub cost: Real,
    /// Why no path was found, when none was.
    pub reason: Option<String>,
}

/// A plan: the trajectory (the chosen path, or the branch that got furthest), whether the whole
/// path meets the contract, and the search's report.
#[derive(Debug, Clone)]
pub struct Plan {
    /// One row per waypoint; the diagnostics of a final forward pass over the path returned.
    pub trajectory: Trajectory,
    /// Every waypoint converged (tolerances and clearances), every step within the limit and
    /// every motion certified clear.
    pub valid: bool,
    /// What the search tried.
    pub report: PlanReport,
}

/// A branch's path so far.
struct Branch {
    q: Vec<Vec<Real>>,
    report: BranchReport,
}

impl Solver {
    /// Plans the whole path `targets` (world frame, at least 2): see the module documentation.
    /// With `q0` the path starts there (the motion from `q0` to waypoint 0 is held to the step
    /// limit and certified like the others).
    ///
    /// # Errors
    /// [`InputError`] for fewer than 2 waypoints, a non-finite waypoint, a bad `q0`, a step limit
    /// that is not > 0 or of the wrong length, or neither a step limit nor `dt`;
    /// [`SettingsError`] for a cap of 0; [`Error::Cancelled`].
    pub fn plan<T: Copy + Into<Target>>(
        &self,
        targets: &[T],
        q0: Option<&[Real]>,
        settings: &PlanSettings,
        cancel: Option<&CancelToken>,
    ) -> Result<Plan> {
        let targets: Vec<Target> = targets.iter().map(|&t| t.into()).collect();
        self.check_plan(&targets, q0, settings)?;
        let (planner, dt) = self.step_solver(settings)?;
        let n = targets.len();
        let mut report = PlanReport { cost: Real::INFINITY, ..Default::default() };
        let mut workspace = planner.workspace();
        workspace.set_cancel(cancel.cloned());
        let starts = match q0 {
            Some(q) => vec![q.to_vec()],
            None => {
                let starts = planner.distinct_solutions(&mut workspace, &targets[0], settings, 0, &mut report)?;
                if starts.is_empty() {
                    report.reason = Some(format!(
                        "no IK solution of waypoint 0 that keeps the clearances among {} cold solves",
                        settings.start_attempts
                    ));
                    return Ok(Plan {
                        trajectory: Trajectory::with_capacity(0, self.robot().dof(), 0),
                        valid: false,
                        report,
                    });
                }
                starts
            }
        };
        // 2. Every start tracked forward, in parallel, in a fixed order.
        let forward: Vec<Branch> = try_map_init(
            starts.len(),
            settings.threads,
            || {
                let mut w = planner.workspace();
                w.set_cancel(cancel.cloned());
                (w, planner.empty_solution())
            },
            |(w, solution), k| planner.follow(w, solution, &targets, &starts[k], 0, n, dt, BranchOrigin::Start),
        )?;
        let mut branches = forward;
        // 3. Re-seeding at the furthest waypoint a branch died at.
        let mut solution = planner.empty_solution();
        while !branches.iter().any(|b| b.report.died_at.is_none()) && report.recoveries < settings.max_recoveries {
            let front = branches.iter().filter_map(|b| b.report.died_at).max().unwrap_or(0);
            let round = report.recoveries;
            report.recoveries += 1;
            let seeds =
                planner.distinct_solutions(&mut workspace, &targets[front], settings, round + 1, &mut report)?;
            for seed in seeds {
                let mut branch = planner.reseeded(&mut workspace, &mut solution, &targets, &seed, front, q0, dt)?;
                if branch.report.died_at.is_none() {
                    branch.report.length = path_length(q0, &branch.q);
                    branches.push(branch);
                    break;
                }
                branches.push(branch);
            }
        }
        // 4. The shortest whole branch, verified by a forward pass; else the furthest one.
        let whole = branches
            .iter()
            .enumerate()
            .filter(|(_, b)| b.report.died_at.is_none())
            .min_by(|(_, a), (_, b)| a.report.length.total_cmp(&b.report.length))
            .map(|(i, _)| i);
        let shown = whole.unwrap_or_else(|| {
            branches.iter().enumerate().max_by_key(|(i, b)| (b.q.len(), usize::MAX - i)).map_or(0, |(i, _)| i)
        });
        let path = &branches[shown].q;
        let (trajectory, verified) = planner.verify(&mut workspace, &targets, q0, path, dt)?;
        let tried: usize = branches.iter().map(|b| b.q.len() + usize::from(b.report.died_at.is_some())).sum();
        report.waypoints_solved = tried + path.len();
        let valid = whole.is_some() && verified;
        if valid {
            report.chosen = whole;
            report.cost = branches[shown].report.length;
        } else {
            let furthest = branches.iter().filter_map(|b| b.report.died_at).max();
            report.reason = Some(match (whole, furthest) {
                (Some(_), _) => "the chosen path failed its final check".to_string(),
                (None, Some(k)) => format!(
                    "every branch died by waypoint {k} ({} branches, {} re-seeding rounds); the furthest: {}",
                    branches.len(),
                    report.recoveries,
                    branches
                        .iter()
                        .find(|b| b.report.died_at == Some(k))
                        .and_then(|b| b.report.cause.clone())
                        .unwrap_or_default()
                ),
                (None, None) => "no branch was tracked".to_string(),
            });
        }
        report.branches = branches.into_iter().map(|b| b.report).collect();
        Ok(Plan { trajectory, valid, report })
    }

    fn check_plan(&self, targets: &[Target], q0: Option<&[Real]>, settings: &PlanSettings) -> Result<()> {
        if targets.len() < 2 {
            return Err(InputError::OutOfRange {
                name: "targets",
                value: targets.len() as Real,
                requirement: "must hold at least 2 waypoints",
            }
            .into());
        }
        for (index, target) in targets.iter().enumerate() {
            target.check("targets", index)?;
        }
        if let Some(q0) = q0 {
            self.robot().check_configuration("q0", q0)?;
        }
        let dof = self.robot().dof();
        match (&settings.max_joint_step, settings.dt) {
            (Some(step), _) => {
                if step.len() != dof {
                    return Err(
                        InputError::SizeMismatch { name: "max_joint_step", got: step.len(), expected: dof }.into()
                    );
                }
                if let Some(&value) = step.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                    return Err(InputError::OutOfRange {
                        name: "max_joint_step",
                        value,
                        requirement: "must be finite and > 0 for every joint (rad or m)",
                    }
                    .into());
                }
            }
            (None, Some(dt)) if dt.is_finite() && dt > 0.0 => {}
            (None, Some(dt)) => {
                return Err(InputError::OutOfRange {
                    name: "dt",
                    value: dt,
                    requirement: "must be finite and > 0 (s)",
                }
                .into());
            }
            (None, None) => {
                return Err(InputError::OutOfRange {
                    name: "max_joint_step",
                    value: Real::NAN,
                    requirement: "or dt must be given: the largest joint step between waypoints",
                }
                .into());
            }
        }
        for (field, value) in [("branches", settings.branches), ("start_attempts", settings.start_attempts)] {
            if value == 0 {
                return Err(SettingsError::Invalid { field, value: 0.0, requirement: "must be >= 1" }.into());
            }
        }
        if !(settings.same_branch.is_finite() && settings.same_branch >= 0.0) {
            return Err(SettingsError::Invalid {
                field: "same_branch",
                value: settings.same_branch,
                requirement: "must be finite and >= 0 (rad or m)",
            }
            .into());
        }
        Ok(())
    }

    /// The solver the plan tracks with, and its `dt`: this one with the swept check on and, for
    /// a step limit, the steps as speed limits at dt = 1 (acceleration limits then do not apply:
    /// the path has no time yet).
    fn step_solver(&self, settings: &PlanSettings) -> Result<(Solver, Real)> {
        let mut solver_settings = self.settings().clone();
        solver_settings.swept_check = true;
        let mut robot = self.robot().clone();
        let dt = match (&settings.max_joint_step, settings.dt) {
            (Some(step), _) => {
                let dof = robot.dof();
                robot = robot.with_limits(&JointLimits {
                    velocity: Some(step.clone()),
                    acceleration: Some(vec![Real::INFINITY; dof]),
                    ..Default::default()
                })?;
                solver_settings.acceleration_limits = None;
                1.0
            }
            (None, Some(dt)) => dt,
            (None, None) => unreachable!("checked by check_plan"),
        };
        let ignore = self.problem().self_collision().map(|r| r.ignore.clone()).unwrap_or_default();
        let solver = Solver::with_ignored_pairs(robot, self.problem().obstacles().to_vec(), solver_settings, ignore)?;
        Ok((solver, dt))
    }

    /// Up to `settings.branches` (or `settings.reseeds` for a re-seeding round) distinct IK
    /// solutions of `target` that converge with every clearance kept, from cold solves at the
    /// seeded restart starts (round `round` takes its own part of the sequence).
    fn distinct_solutions(
        &self,
        workspace: &mut Workspace,
        target: &Target,
        settings: &PlanSettings,
        round: usize,
        report: &mut PlanReport,
    ) -> Result<Vec<Vec<Real>>> {
        let (wanted, tries) = if round == 0 {
            (settings.branches, settings.start_attempts)
        } else {
            (settings.reseeds, settings.reseeds * 4)
        };
        let dof = self.robot().dof();
        let mut start = vec![0.0; dof];
        let mut solution = self.empty_solution();
        let mut found: Vec<Vec<Real>> = Vec::new();
        for i in 0..tries {
            if found.len() >= wanted {
                break;
            }
            restart_start(self.robot(), settings.seed, 1 + round * settings.start_attempts.max(tries) + i, &mut start);
            self.cold_attempt(workspace, target, &start, &mut solution)?;
            report.cold_solves += 1;
            if solution.status != Status::Converged {
                continue;
            }
            let q = solution.q.as_slice();
            let distinct = found.iter().all(|other| {
                other.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, Real::max) > settings.same_branch
            });
            if distinct {
                found.push(q.to_vec());
            }
        }
        Ok(found)
    }

    /// Tracks `targets[from..to]` (or backwards, `to < from`, down to `to`) from `q` (a start
    /// before `targets[from]`, or the solution at it), stopping at the first waypoint that fails
    /// its contract.
    #[allow(clippy::too_many_arguments)]
    fn follow(
        &self,
        workspace: &mut Workspace,
        solution: &mut Solution,
        targets: &[Target],
        q: &[Real],
        from: usize,
        to: usize,
        dt: Real,
        origin: BranchOrigin,
    ) -> Result<Branch> {
        let mut branch =
            Branch { q: Vec::new(), report: BranchReport { origin, died_at: None, cause: None, length: 0.0 } };
        self.start_track(workspace, q);
        let order: Vec<usize> = if from <= to { (from..to).collect() } else { (to..=from).rev().collect() };
        for (step, &k) in order.iter().enumerate() {
            self.track_waypoint(workspace, step, &targets[k], Some(dt), solution)?;
            if let Some(cause) = broken(solution) {
                branch.report.died_at = Some(k);
                branch.report.cause = Some(format!("waypoint {k}: {cause}"));
                return Ok(branch);
            }
            branch.q.push(solution.q.as_slice().to_vec());
        }
        branch.report.length = path_length(None, &branch.q);
        Ok(branch)
    }

    /// A re-seed at waypoint `front` from its IK solution `seed`: backwards to waypoint 0, then
    /// (joined to `q0` within one step, when given) forwards from `front` to the end.
    #[allow(clippy::too_many_arguments)]
    fn reseeded(
        &self,
        workspace: &mut Workspace,
        solution: &mut Solution,
        targets: &[Target],
        seed: &[Real],
        front: usize,
        q0: Option<&[Real]>,
        dt: Real,
    ) -> Result<Branch> {
        let origin = BranchOrigin::Reseed(front);
        let back = self.follow(workspace, solution, targets, seed, front, 0, dt, origin)?;
        if back.report.died_at.is_some() {
            return Ok(back);
        }
        let mut q: Vec<Vec<Real>> = back.q.into_iter().rev().collect();
        if let Some(q0) = q0 {
            // The prefix must start at q0: one more motion, q0 to this branch's waypoint 0, which
            // must stay where it is when re-solved from there within one step of q0.
            self.start_track(workspace, q0);
            workspace.z.as_mut_slice()[..q0.len()].copy_from_slice(&q[0]);
            self.track_waypoint(workspace, 0, &targets[0], Some(dt), solution)?;
            let joined = broken(solution).is_none() && solution.q.iter().zip(&q[0]).all(|(a, b)| (a - b).abs() <= 1e-6);
            if !joined {
                return Ok(Branch {
                    q,
                    report: BranchReport {
                        origin,
                        died_at: Some(0),
                        cause: Some("waypoint 0: the re-seeded prefix does not join q0 within one step".into()),
                        length: 0.0,
                    },
                });
            }
        }
        let ahead = self.follow(workspace, solution, targets, &q[front], front + 1, targets.len(), dt, origin)?;
        q.extend(ahead.q);
        Ok(Branch { q, report: BranchReport { length: 0.0, ..ahead.report } })
    }

    /// The forward pass over a chosen `path` (one row per waypoint reached): every waypoint
    /// re-solved warm from its own configuration, every motion certified from the one before
    /// (`q0`, or the path's first configuration). Returns the trajectory and whether every
    /// waypoint of `targets` met its contract.
    fn verify(
        &self,
        workspace: &mut Workspace,
        targets: &[Target],
        q0: Option<&[Real]>,
        path: &[Vec<Real>],
        dt: Real,
    ) -> Result<(Trajectory, bool)> {
        let (n, m) = (self.robot().dof(), self.problem().constraint_count());
        let mut out = Trajectory::try_with_capacity(path.len(), n, m)?;
        out.dt = Some(dt);
        let mut solution = self.empty_solution();
        let mut whole = path.len() == targets.len();
        let Some(first) = path.first() else { return Ok((out, false)) };
        self.start_track(workspace, q0.unwrap_or(first));
        for (k, q) in path.iter().enumerate() {
            // Warm from the chosen configuration itself, the motion from the previous one.
            workspace.z.as_mut_slice()[..n].copy_from_slice(q);
            self.track_waypoint(workspace, k, &targets[k], Some(dt), &mut solution)?;
            whole &= broken(&solution).is_none();
            out.q.row_mut(k).tr_copy_from(&solution.q);
            if m > 0 {
                out.multipliers.row_mut(k).tr_copy_from(&solution.multipliers);
                out.clearances.row_mut(k).tr_copy_from(&solution.clearances);
            }
            out.waypoints.push(solution.diagnostics);
        }
        Ok((out, whole))
    }
}

/// Why a tracked waypoint breaks the plan's contract, if it does.
fn broken(solution: &Solution) -> Option<String> {
    if solution.status != Status::Converged {
        return Some(format!(
            "{} ({}; position error {:.3e} m, smallest clearance {:.3e} m)",
            solution.status.as_str(),
            solution.stop.as_str(),
            solution.position_error,
            solution.min_clearance.min(solution.min_self_clearance)
        ));
    }
    if solution.swept_status != SweptStatus::Clear {
        return Some(format!(
            "the motion into it is not certified clear ({}, bound {:.3e} m)",
            solution.swept_status.as_str(),
            solution.swept_clearance
        ));
    }
    None
}

/// The joint path length: the sum of `|q_k - q_(k-1)|` from `q0` (when given) on.
fn path_length(q0: Option<&[Real]>, q: &[Vec<Real>]) -> Real {
    let distance = |a: &[Real], b: &[Real]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<Real>().sqrt();
    let start = q0.map_or(0.0, |q0| q.first().map_or(0.0, |first| distance(q0, first)));
    start + q.windows(2).map(|w| distance(&w[0], &w[1])).sum::<Real>()
}
