//! The paper's two scenarios, reconstructed (see `docs/method.md`): a circle past a sphere and a
//! rectangle under one, and the circle again with the tool held at one orientation. 100 waypoints
//! over 10 s, speed limits in the box, safety margin 0.01 m.

use std::collections::BTreeMap;

use nalgebra::{DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::Real;
use crate::collision::{Capsule, Cuboid, HalfSpace, Obstacle, Sphere};
use crate::error::{Error, InputError, SettingsError};
use crate::integrate::{IntegratorKind, IntegratorSettings};
use crate::kinematics::KinematicsData;
use crate::model::Robot;
use crate::problem::{OrientationWeights, Pair, Target};
use crate::tracking::{Solver, SolverSettings, Trajectory};

/// A tracking scene: robot, obstacles, path, start and timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `circle`, `rectangle`, `circle_pose`, `workcell` or `panda`.
    pub name: &'static str,
    /// The robot (the PA-10; the Panda for `panda`).
    pub robot: Robot,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Flange waypoint positions (world frame, m); waypoint `k` is reached at time `(k + 1) dt`.
    /// The targets ([`Scenario::targets`]) are these, as poses with [`Scenario::orientation`]
    /// when it is set.
    pub positions: Vec<Point3<Real>>,
    /// The flange orientation held through the path, if the targets are poses.
    pub orientation: Option<Rotation3<Real>>,
    /// Orientation weights of the pose targets (m/rad per tool axis; a zero frees that axis).
    pub orientation_weights: [Real; 3],
    /// Whether the arm's own links are kept apart too (at the safety margin).
    pub self_collision: bool,
    /// Start configuration (rad).
    pub q0: Vec<Real>,
    /// Time between waypoints (s).
    pub dt: Real,
    /// Clearance to keep (m).
    pub safety_margin: Real,
}

const WAYPOINTS: usize = 100;
const DT: Real = 0.1;
const SAFETY_MARGIN: Real = 0.01;

fn degrees(values: [Real; 7]) -> Vec<Real> {
    values.iter().map(|v| v.to_radians()).collect()
}

/// The circle: plane x = 0.6, centre (0.6, 0, 0.5), radius 0.2, from (0.6, 0.2, 0.5)
/// counter-clockwise from +y towards +z; a sphere of radius 0.10 at the centre.
pub fn paper_circle() -> Scenario {
    let (center, radius) = (Point3::new(0.6, 0.0, 0.5), 0.2);
    let positions = (0..WAYPOINTS)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as Real / WAYPOINTS as Real;
            Point3::new(center.x, center.y + radius * phi.cos(), center.z + radius * phi.sin())
        })
        .collect();
    Scenario {
        name: "circle",
        robot: Robot::pa10(),
        obstacles: vec![Sphere::new([0.6, 0.0, 0.5], 0.10).into()],
        positions,
        q0: degrees([10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0]),
        orientation: None,
        orientation_weights: [1.0; 3],
        self_collision: false,
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// The rectangle: plane z = 0.6, corners (0.4, -0.2) -> (0.6, -0.2) -> (0.6, 0.2) -> (0.4, 0.2)
/// -> back, 25 points per side; a sphere of radius 0.10 at (0.3, 0, 0.8).
pub fn paper_rectangle() -> Scenario {
    let corners = [[0.4, -0.2], [0.6, -0.2], [0.6, 0.2], [0.4, 0.2], [0.4, -0.2]];
    let per_side = WAYPOINTS / 4;
    let positions = corners
        .windows(2)
        .flat_map(|side| {
            let (a, b) = (side[0], side[1]);
            (0..per_side).map(move |k| {
                let s = k as Real / per_side as Real;
                Point3::new(a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), 0.6)
            })
        })
        .collect();
    Scenario {
        name: "rectangle",
        robot: Robot::pa10(),
        obstacles: vec![Sphere::new([0.3, 0.0, 0.8], 0.10).into()],
        positions,
        q0: degrees([-13.70, -4.73, -12.08, 106.25, -1.38, 67.41, 0.0]),
        orientation: None,
        orientation_weights: [1.0; 3],
        self_collision: false,
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// The circle of [`paper_circle`] with its sphere, the flange held at one orientation through the
/// path: its z axis points along +x tilted 73 deg down (towards the circle's plane from the arm's
/// side), its y axis along -y. Tilted that far, the hand must pass the sphere and the clearance
/// constraint binds (waypoints 76-77), while every waypoint stays reachable. The start is a
/// solution of the first pose, rounded to 0.01 deg as the paper's are.
pub fn paper_circle_pose() -> Scenario {
    let circle = paper_circle();
    let tilt: Real = 73.0_f64.to_radians();
    let z = Vector3::new(tilt.cos(), 0.0, -tilt.sin());
    let y = Vector3::new(0.0, -1.0, 0.0);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[y.cross(&z), y, z]));
    Scenario {
        name: "circle_pose",
        orientation: Some(rotation),
        q0: degrees([-6.94, 24.51, 34.03, 89.28, -24.22, 56.09, -146.03]),
        ..circle
    }
}

impl Scenario {
    /// The targets: the positions, as poses with [`Scenario::orientation`] when it is set.
    pub fn targets(&self) -> Vec<Target> {
        match &self.orientation {
            None => self.positions.iter().map(|&p| Target::Position(p)).collect(),
            Some(r) => {
                let q = UnitQuaternion::from_rotation_matrix(r);
                self.positions
                    .iter()
                    .map(|p| Target::Pose(Isometry3::from_parts(Translation3::from(p.coords), q)))
                    .collect()
            }
        }
    }

    /// The solver settings the scene is planned with: its safety margin (for obstacles and, with
    /// [`Scenario::self_collision`], between the arm's links), its orientation weights, defaults
    /// otherwise.
    ///
    /// # Errors
    /// [`SettingsError`] for orientation weights [`OrientationWeights::new`] refuses.
    pub fn settings(&self) -> Result<SolverSettings, SettingsError> {
        Ok(SolverSettings {
            safety_margin: self.safety_margin,
            self_margin: self.safety_margin,
            self_collision: self.self_collision,
            orientation_weights: OrientationWeights::new(self.orientation_weights)?,
            ..SolverSettings::default()
        })
    }
}

/// A workcell: the PA-10 with capsule links (radius 0.04 m, the hand 0.03 m, the base column
/// 0.05 m) on the floor (a half-space at z = 0), a table (a box, top at z = 0.30 m) in front of
/// it, a shelf (a thin box, underside at z = 0.825 m) above the shoulder and a pole (a capsule of
/// radius 0.03 m from z = 0.30 to 1.0 m at x = 0.33, y = 0.16). The tool points straight down,
/// free to turn about its own axis (orientation weights 1, 1, 0), along a circle of radius
/// 0.18 m at z = 0.36 m above the table, 100 waypoints over 10 s, self-collision on. Planned
/// without the obstacles the forearm cuts into the pole (measured: -0.008 m); with them the pole's
/// constraint binds at the margin.
pub fn workcell() -> Scenario {
    let at = |x: Real, y: Real, z: Real| Isometry3::translation(x, y, z);
    let obstacles = vec![
        Obstacle::new(HalfSpace::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])).with_name("floor"),
        Obstacle::new(Cuboid::new([0.25, 0.45, 0.02], at(0.70, 0.0, 0.28))).with_name("table"),
        Obstacle::new(Cuboid::new([0.15, 0.30, 0.01], at(0.05, 0.0, 0.835))).with_name("shelf"),
        Obstacle::new(Capsule::new([0.33, 0.16, 0.30], [0.33, 0.16, 1.0], 0.03)).with_name("pole"),
    ];
    let mut robot = Robot::pa10();
    // Every name below is one of the PA-10's own links: these cannot fail.
    let radii = [("upper_arm", 0.04), ("forearm", 0.04), ("hand", 0.03), (crate::model::BASE_COLUMN, 0.05)];
    for (link, radius) in radii {
        if let Err(e) = robot.set_segment_radius(link, radius) {
            unreachable!("the PA-10 has link {link}: {e}");
        }
    }
    let (center, radius) = (Point3::new(0.60, 0.0, 0.36), 0.18);
    let positions = (0..WAYPOINTS)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as Real / WAYPOINTS as Real;
            Point3::new(center.x + radius * phi.cos(), center.y + radius * phi.sin(), center.z)
        })
        .collect();
    let down = Rotation3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)));
    Scenario {
        name: "workcell",
        robot,
        obstacles,
        positions,
        orientation: Some(down),
        orientation_weights: [1.0, 1.0, 0.0],
        self_collision: true,
        q0: degrees([0.0, 48.52, 0.0, 64.16, 0.0, 67.32, 0.0]),
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// The Franka Panda with the convex hulls of its collision meshes as link bodies, over a table
/// between two boxes, under a shelf: the hand held pointing down moves 0.3 m along x, 0.25 m
/// above the table, while the elbow, left to itself, rises into the shelf (its hull 5.9 mm into
/// it). Self-collision on; the start misses waypoint 0 by 3.4e-5 m (joint angles to 0.01 deg).
pub fn panda_table() -> Scenario {
    let at = |x: Real, y: Real, z: Real| Isometry3::translation(x, y, z);
    let obstacles = vec![
        Obstacle::new(Cuboid::new([0.4, 0.6, 0.02], at(0.55, 0.0, -0.02))).with_name("table"),
        Obstacle::new(Cuboid::new([0.08, 0.08, 0.15], at(0.5, 0.25, 0.15))).with_name("box_left"),
        Obstacle::new(Cuboid::new([0.08, 0.08, 0.15], at(0.5, -0.25, 0.15))).with_name("box_right"),
        Obstacle::new(Cuboid::new([0.08, 0.2, 0.02], at(0.12, 0.0, 0.745))).with_name("shelf"),
    ];
    let positions =
        (0..WAYPOINTS).map(|k| Point3::new(0.35 + 0.3 * k as Real / (WAYPOINTS - 1) as Real, 0.0, 0.25)).collect();
    let down = Rotation3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)));
    Scenario {
        name: "panda",
        robot: Robot::panda(crate::model::CollisionMode::Hulls),
        obstacles,
        positions,
        orientation: Some(down),
        orientation_weights: [1.0, 1.0, 1.0],
        self_collision: true,
        q0: degrees([-0.4, -29.45, 0.43, -159.96, 0.27, 130.51, 44.79]),
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// Every scenario: the paper's circle and rectangle, the pose circle, the workcell, the Panda.
pub fn all_scenarios() -> [Scenario; 5] {
    [paper_circle(), paper_rectangle(), paper_circle_pose(), workcell(), panda_table()]
}

/// One value of a [`ScenarioMetrics`] record, as [`ScenarioMetrics::entries`] lists them.
#[derive(Debug, Clone, PartialEq)]
pub enum MetricValue {
    /// A name (the scenario's, the integrator's).
    Text(String),
    /// A count.
    Count(usize),
    /// A number; NaN or infinite where nothing was measured.
    Number(Real),
    /// A number per obstacle kind, by kind name.
    ByKind(BTreeMap<&'static str, Real>),
}

/// The metrics of a scenario planned with its obstacles, measured against the same path planned
/// without them. The one definition both the `scenarios` example and the Python package print.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioMetrics {
    /// The scenario's name.
    pub scenario: String,
    /// Waypoints tracked.
    pub waypoints: usize,
    /// Waypoints that converged.
    pub converged: usize,
    /// Largest position error (m).
    pub max_position_error: Real,
    /// Largest orientation error (rad; 0 for position targets).
    pub max_orientation_error: Real,
    /// Smallest clearance of any pair (m).
    pub min_clearance: Real,
    /// Smallest link-obstacle clearance to each kind of obstacle shape (`sphere`, `box`, ...),
    /// measured exactly at every waypoint (m).
    pub min_clearance_by_kind: BTreeMap<&'static str, Real>,
    /// Smallest link-link clearance (m; inf without self-collision).
    pub min_self_clearance: Real,
    /// Motions between waypoints the swept check did not certify clear.
    pub swept_unclear: usize,
    /// Smallest certified clearance along the motions (m; NaN when nothing was checked).
    pub min_swept_clearance: Real,
    /// The safety margin (m).
    pub safety_margin: Real,
    /// Largest distance outside the joint position limits (rad or m).
    pub max_limit_violation: Real,
    /// Largest `|q_k - q_(k-1)| / (v_max dt)`, the step from `q0` to the first waypoint included.
    pub max_speed_ratio: Real,
    /// Smallest clearance of the path planned without the obstacles, to them (m).
    pub unconstrained_min_clearance: Real,
    /// Largest position error of that path (m).
    pub unconstrained_max_position_error: Real,
    /// The integrator's name.
    pub integrator: &'static str,
    /// Median right-hand-side evaluations a waypoint.
    pub rhs_evals_median: Real,
    /// Most right-hand-side evaluations at a waypoint.
    pub rhs_evals_max: Real,
    /// Median solve time a waypoint (us); wall time, so it varies run to run.
    pub median_solve_us: Real,
}

/// The median (the mean of the two middle values for an even count); NaN for none.
fn median(values: &mut [Real]) -> Real {
    if values.is_empty() {
        return Real::NAN;
    }
    values.sort_by(Real::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 { values[mid] } else { 0.5 * (values[mid - 1] + values[mid]) }
}

/// A trajectory's configurations as rows, checked against the robot's joint count.
fn rows(trajectory: &Trajectory, dof: usize, name: &'static str) -> Result<Vec<Vec<Real>>, InputError> {
    if trajectory.q.ncols() != dof {
        return Err(InputError::SizeMismatch { name, got: trajectory.q.ncols(), expected: dof });
    }
    Ok(trajectory.q.row_iter().map(|row| row.iter().copied().collect()).collect())
}

impl ScenarioMetrics {
    /// The keys of [`ScenarioMetrics::entries`], in its order.
    pub const KEYS: [&'static str; 19] = [
        "scenario",
        "waypoints",
        "converged",
        "max_position_error",
        "max_orientation_error",
        "min_clearance",
        "min_clearance_by_kind",
        "min_self_clearance",
        "swept_unclear",
        "min_swept_clearance",
        "safety_margin",
        "max_limit_violation",
        "max_speed_ratio",
        "unconstrained_min_clearance",
        "unconstrained_max_position_error",
        "integrator",
        "rhs_evals_median",
        "rhs_evals_max",
        "median_solve_us",
    ];

    /// Measures `trajectory` (planned by `solver` from `q0`, waypoints `dt` s apart) and
    /// `unconstrained` (the same targets planned without obstacles), the latter against
    /// `solver`'s obstacles with the clearance function its constraints use.
    ///
    /// # Errors
    /// [`InputError`] when a trajectory's joint count or `q0`'s length is not the robot's, or
    /// `dt` is not finite and > 0.
    pub fn measure(
        scenario: impl Into<String>,
        solver: &Solver,
        q0: &[Real],
        dt: Real,
        trajectory: &Trajectory,
        unconstrained: &Trajectory,
    ) -> Result<Self, InputError> {
        let robot = solver.robot();
        let dof = robot.dof();
        if q0.len() != dof {
            return Err(InputError::SizeMismatch { name: "q0", got: q0.len(), expected: dof });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::OutOfRange { name: "dt", value: dt, requirement: "must be finite and > 0 (s)" });
        }
        let planned = rows(trajectory, dof, "trajectory")?;
        let free = rows(unconstrained, dof, "unconstrained")?;
        let problem = solver.problem();
        let mut kinematics = KinematicsData::new(robot);
        let mut clearances = DVector::zeros(problem.constraint_count());

        let mut unconstrained_min = Real::INFINITY;
        for q in &free {
            problem.clearances(&mut kinematics, q, &mut clearances);
            unconstrained_min = clearances.iter().copied().fold(unconstrained_min, Real::min);
        }
        let mut by_kind = BTreeMap::new();
        for q in &planned {
            problem.clearances(&mut kinematics, q, &mut clearances);
            for (pair, &clearance) in problem.pairs().iter().zip(clearances.iter()) {
                if let Pair::LinkObstacle { obstacle, .. } = *pair {
                    let entry = by_kind.entry(problem.obstacles()[obstacle].kind()).or_insert(Real::INFINITY);
                    *entry = entry.min(clearance);
                }
            }
        }

        let joints = robot.joints();
        let mut limit_violation: Real = 0.0;
        let mut speed_ratio: Real = 0.0;
        let mut previous = q0;
        for q in &planned {
            for ((joint, &value), &before) in joints.iter().zip(q).zip(previous) {
                limit_violation = limit_violation.max(joint.lower - value).max(value - joint.upper);
                speed_ratio = speed_ratio.max((value - before).abs() / (joint.velocity * dt));
            }
            previous = q;
        }

        let (swept_unclear, min_swept_clearance) = trajectory.swept_summary();
        let mut rhs: Vec<Real> = trajectory.waypoints.iter().map(|w| w.stats.rhs_evals as Real).collect();
        let rhs_evals_max = rhs.iter().copied().fold(0.0, Real::max);
        let mut times: Vec<Real> = trajectory.waypoints.iter().map(|w| w.solve_time * 1e6).collect();
        Ok(Self {
            scenario: scenario.into(),
            waypoints: trajectory.len(),
            converged: trajectory.converged_count(),
            max_position_error: trajectory.max_position_error(),
            max_orientation_error: trajectory.max_orientation_error(),
            min_clearance: trajectory.min_clearance(),
            min_clearance_by_kind: by_kind,
            min_self_clearance: trajectory.min_self_clearance(),
            swept_unclear,
            min_swept_clearance,
            safety_margin: problem.safety_margin(),
            max_limit_violation: limit_violation,
            max_speed_ratio: speed_ratio,
            unconstrained_min_clearance: unconstrained_min,
            unconstrained_max_position_error: unconstrained.max_position_error(),
            integrator: solver.settings().integrator.kind.as_str(),
            rhs_evals_median: median(&mut rhs),
            rhs_evals_max,
            median_solve_us: median(&mut times),
        })
    }

    /// Every metric with its key, in the order of [`ScenarioMetrics::KEYS`].
    pub fn entries(&self) -> [(&'static str, MetricValue); 19] {
        use MetricValue::{ByKind, Count, Number, Text};
        let values = [
            Text(self.scenario.clone()),
            Count(self.waypoints),
            Count(self.converged),
            Number(self.max_position_error),
            Number(self.max_orientation_error),
            Number(self.min_clearance),
            ByKind(self.min_clearance_by_kind.clone()),
            Number(self.min_self_clearance),
            Count(self.swept_unclear),
            Number(self.min_swept_clearance),
            Number(self.safety_margin),
            Number(self.max_limit_violation),
            Number(self.max_speed_ratio),
            Number(self.unconstrained_min_clearance),
            Number(self.unconstrained_max_position_error),
            Text(self.integrator.to_string()),
            Number(self.rhs_evals_median),
            Number(self.rhs_evals_max),
            Number(self.median_solve_us),
        ];
        let mut keys = Self::KEYS.into_iter();
        values.map(|value| (keys.next().unwrap_or_default(), value))
    }
}

/// A scenario planned with its obstacles and without them, and the metrics of the two.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// The path planned with the obstacles (and the swept check).
    pub trajectory: Trajectory,
    /// The same targets planned without obstacles or self-collision.
    pub unconstrained: Trajectory,
    /// Their metrics.
    pub metrics: ScenarioMetrics,
}

impl Scenario {
    /// Plans the scenario with `kind`: with its obstacles, its settings and the swept check; and
    /// again without obstacles, self-collision or the swept check, to measure against them.
    ///
    /// # Errors
    /// What [`Solver::new`] and [`Solver::track`] return.
    pub fn run(&self, kind: IntegratorKind) -> Result<ScenarioRun, Error> {
        let settings = SolverSettings {
            swept_check: true,
            integrator: IntegratorSettings { kind, ..Default::default() },
            ..self.settings()?
        };
        let solver = Solver::new(self.robot.clone(), self.obstacles.clone(), settings.clone())?;
        let targets = self.targets();
        let trajectory = solver.track(&targets, &self.q0, Some(self.dt))?;
        let free_settings = SolverSettings { self_collision: false, swept_check: false, ..settings };
        let free = Solver::new(self.robot.clone(), Vec::new(), free_settings)?;
        let unconstrained = free.track(&targets, &self.q0, Some(self.dt))?;
        let metrics = ScenarioMetrics::measure(self.name, &solver, &self.q0, self.dt, &trajectory, &unconstrained)?;
        Ok(ScenarioRun { trajectory, unconstrained, metrics })
    }
}
