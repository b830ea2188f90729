//! The paper's two scenarios, reconstructed (DESIGN §5): a circle past a sphere and a rectangle
//! under one. 100 waypoints over 10 s, speed limits in the box, safety margin 0.01 m.

use nalgebra::Point3;

use crate::Real;
use crate::collision::{Obstacle, Sphere};
use crate::model::Robot;

/// A tracking scene: robot, obstacles, path, start and timing.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `circle` or `rectangle`.
    pub name: &'static str,
    /// The robot (the PA-10).
    pub robot: Robot,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Flange waypoints (base frame, m); waypoint `k` is reached at time `(k + 1) dt`.
    pub waypoints: Vec<Point3<Real>>,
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
        dt: DT,
        safety_margin: SAFETY_MARGIN,
    }
}

/// Both scenarios, circle first.
pub fn paper_scenarios() -> [Scenario; 2] {
    [paper_circle(), paper_rectangle()]
}
