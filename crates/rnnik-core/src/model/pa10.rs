//! The built-in Mitsubishi PA-10-7C (standard DH, `docs/method.md` §1).

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};

use super::joint::{Joint, JointKind};
use super::robot::Robot;
use crate::Real;

/// One row of the PA-10's DH table: alpha (rad), d (m), range (deg, symmetric), speed (rad/s).
struct DhRow {
    alpha: Real,
    d: Real,
    range_deg: Real,
    speed: Real,
}

const HALF_PI: Real = std::f64::consts::FRAC_PI_2;
const TWO_PI: Real = std::f64::consts::TAU;

const PA10_TABLE: [DhRow; 7] = [
    DhRow { alpha: -HALF_PI, d: 0.317, range_deg: 177.0, speed: 1.0 },
    DhRow { alpha: HALF_PI, d: 0.0, range_deg: 91.0, speed: 1.0 },
    DhRow { alpha: -HALF_PI, d: 0.450, range_deg: 174.0, speed: 2.0 },
    DhRow { alpha: HALF_PI, d: 0.0, range_deg: 137.0, speed: 2.0 },
    DhRow { alpha: -HALF_PI, d: 0.480, range_deg: 255.0, speed: TWO_PI },
    DhRow { alpha: HALF_PI, d: 0.0, range_deg: 165.0, speed: TWO_PI },
    DhRow { alpha: 0.0, d: 0.070, range_deg: 360.0, speed: TWO_PI },
];

/// `Tz(d) Rx(alpha)`: the fixed part of a DH row (all `a_i` are 0 on the PA-10).
fn dh_fixed(row: &DhRow) -> IsometryMatrix3<Real> {
    IsometryMatrix3::from_parts(
        Translation3::new(0.0, 0.0, row.d),
        Rotation3::from_axis_angle(&Vector3::x_axis(), row.alpha),
    )
}

impl Robot {
    /// The Mitsubishi PA-10-7C: 7 revolute joints, base frame on the mounting plate with z up,
    /// flange at (0, 0, 1.317) m when every joint is 0. Link segments: `upper_arm` (shoulder ->
    /// elbow), `forearm` (elbow -> wrist), `hand` (wrist -> flange).
    pub fn pa10() -> Self {
        // A_i = Rz(theta_i) Tz(d_i) Rx(alpha_i): joint i turns about z of the frame that the
        // previous row's fixed part left, so each joint's origin is the previous row's Tz Rx.
        let mut joints = Vec::with_capacity(PA10_TABLE.len());
        let mut origin = IsometryMatrix3::identity();
        for (i, row) in PA10_TABLE.iter().enumerate() {
            let range = row.range_deg.to_radians();
            joints.push(Joint {
                name: format!("joint{}", i + 1),
                kind: JointKind::Revolute,
                origin,
                axis: Vector3::z_axis(),
                lower: -range,
                upper: range,
                velocity: row.speed,
                acceleration: Real::INFINITY,
            });
            origin = dh_fixed(row);
        }
        let names: Vec<String> = (1..=7).map(|i| format!("joint{i}")).chain(std::iter::once("flange".into())).collect();
        let mut robot = match Robot::from_chain("pa10", joints, origin, &names) {
            Ok(robot) => robot,
            // The table above is constant and valid; reaching this is a bug in the table.
            Err(e) => unreachable!("the built-in PA-10 table is invalid: {e}"),
        };
        robot.rename_segments(&["upper_arm", "forearm", "hand"]);
        robot
    }
}
