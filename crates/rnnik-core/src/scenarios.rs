//! The paper's two scenarios, reconstructed (see `docs/method.md`): a circle past a sphere and a
//! rectangle under one, and the circle again with the tool held at one orientation. 100 waypoints
//! over 10 s, speed limits in the box, safety margin 0.01 m.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::Real;
use crate::collision::{Capsule, Cuboid, HalfSpace, Obstacle, Sphere};
use crate::error::SettingsError;
use crate::model::Robot;
use crate::problem::{OrientationWeights, Target};
use crate::tracking::SolverSettings;

/// A tracking scene: robot, obstacles, path, start and timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `circle`, `rectangle`, `circle_pose` or `workcell`.
    pub name: &'static str,
    /// The robot (the PA-10).
    pub robot: Robot,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Flange waypoint positions (world frame, m); waypoint `k` is reached at time `(k + 1) dt`.
    pub waypoints: Vec<Point3<Real>>,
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
    let waypoints = (0..WAYPOINTS)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as Real / WAYPOINTS as Real;
            Point3::new(center.x, center.y + radius * phi.cos(), center.z + radius * phi.sin())
        })
        .collect();
    Scenario {
        name: "circle",
        robot: Robot::pa10(),
        obstacles: vec![Sphere::new([0.6, 0.0, 0.5], 0.10).into()],
        waypoints,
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
    let waypoints = corners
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
        waypoints,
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
    /// The targets: the waypoints, as poses with [`Scenario::orientation`] when it is set.
    pub fn targets(&self) -> Vec<Target> {
        match &self.orientation {
            None => self.waypoints.iter().map(|&p| Target::Position(p)).collect(),
            Some(r) => {
                let q = UnitQuaternion::from_rotation_matrix(r);
                self.waypoints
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
    let waypoints = (0..WAYPOINTS)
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
        waypoints,
        orientation: Some(down),
        orientation_weights: [1.0, 1.0, 0.0],
        self_collision: true,
        q0: degrees([0.0, 48.52, 0.0, 64.16, 0.0, 67.32, 0.0]),
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// Every scenario: the paper's circle and rectangle, the pose circle, the workcell.
pub fn paper_scenarios() -> [Scenario; 4] {
    [paper_circle(), paper_rectangle(), paper_circle_pose(), workcell()]
}
