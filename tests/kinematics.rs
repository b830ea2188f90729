//! Kinematics of the built-in PA-10: golden FK values (`docs/method.md` §1), the geometric Jacobian and the
//! point Jacobians of the link segments against central differences, and `J^T u` without `J`.
// Tests unwrap freely: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod common;

use common::Rng;
use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};
use rnnik::Robot;
use rnnik::kinematics::{
    KinematicsData, add_point_hessian_along, add_point_jacobian_transpose, forward_kinematics, jacobian,
    point_jacobian, point_position,
};

fn fk(robot: &Robot, q: &[f64]) -> KinematicsData {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    data
}

fn deg(q: [f64; 7]) -> [f64; 7] {
    q.map(f64::to_radians)
}

fn max_abs<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> f64 {
    m.iter().fold(0.0, |acc, v| acc.max(v.abs()))
}

/// Central difference (step `h`) of a position function of `q`, one column per joint.
fn numeric_point_jacobian(q: &[f64], h: f64, mut position: impl FnMut(&[f64]) -> Vector3<f64>) -> Matrix3xX<f64> {
    let mut out = Matrix3xX::zeros(q.len());
    let mut shifted = q.to_vec();
    for i in 0..q.len() {
        shifted[i] = q[i] + h;
        let plus = position(&shifted);
        shifted[i] = q[i] - h;
        let minus = position(&shifted);
        shifted[i] = q[i];
        out.column_mut(i).copy_from(&((plus - minus) / (2.0 * h)));
    }
    out
}

#[test]
fn pa10_flange_golden_values() {
    let robot = Robot::pa10();
    let zero = fk(&robot, &[0.0; 7]).tip;
    assert!((zero.translation.vector - Vector3::new(0.0, 0.0, 1.317)).amax() < 1e-12, "{}", zero.translation.vector);
    assert!((zero.rotation.matrix() - nalgebra::Matrix3::identity()).amax() < 1e-12);

    let p = fk(&robot, &deg([0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0])).tip.translation.vector;
    assert!((p - Vector3::new(0.754497, 0.0, 0.657214)).amax() < 1e-6, "{p}");
}

#[test]
fn pa10_joint_axes_origins_and_segment_points_at_zero() {
    let robot = Robot::pa10();
    let data = fk(&robot, &[0.0; 7]);
    let (z, y) = (Vector3::z(), Vector3::y());
    for (i, (axis, expected)) in data.joint_axes.iter().zip([z, y, z, y, z, y, z]).enumerate() {
        assert!((axis - expected).amax() < 1e-15, "joint {}: axis {axis}", i + 1);
    }
    let heights = [0.0, 0.317, 0.317, 0.767, 0.767, 1.247, 1.247];
    for (origin, h) in data.joint_origins.iter().zip(heights) {
        assert!((origin - Point3::new(0.0, 0.0, h)).amax() < 1e-15, "{origin}");
    }
    // Shoulder -> elbow -> wrist -> flange, named as the paper's links.
    let segments = robot.segments();
    let names: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["upper_arm", "forearm", "hand"]);
    let points = [0.317, 0.767, 1.247, 1.317];
    for (k, segment) in segments.iter().enumerate() {
        let (m, n) = (point_position(&data, &segment.start), point_position(&data, &segment.end));
        assert!((m - Point3::new(0.0, 0.0, points[k])).amax() < 1e-15, "{}: start {m}", segment.name);
        assert!((n - Point3::new(0.0, 0.0, points[k + 1])).amax() < 1e-15, "{}: end {n}", segment.name);
    }
}

#[test]
fn pa10_jacobian_matches_central_differences_on_1000_configurations() {
    let robot = Robot::pa10();
    let mut data = KinematicsData::new(&robot);
    let mut rng = Rng::new(0x6b1d_0001);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        let q = rng.configuration(&robot);
        forward_kinematics(&robot, &mut data, &q);
        jacobian(&robot, &mut data);
        let rotation = data.tip.rotation.into_inner();
        let mut numeric = Matrix6xX::zeros(7);
        for i in 0..7 {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[i] += h;
            minus[i] -= h;
            let (tp, tm) = (fk(&robot, &plus).tip, fk(&robot, &minus).tip);
            let linear = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            // dR/dq R^T is the skew matrix of the angular velocity per unit joint speed.
            let w = (tp.rotation.matrix() - tm.rotation.matrix()) / (2.0 * h) * rotation.transpose();
            let angular = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) / 2.0;
            numeric.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            numeric.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
        }
        worst = worst.max(max_abs(&(&data.jacobian - numeric)));
    }
    assert!(worst < 1e-7, "Jacobian differs from central differences by {worst:e}");
}

#[test]
fn pa10_segment_point_jacobians_match_central_differences_on_300_configurations() {
    let robot = Robot::pa10();
    let mut data = KinematicsData::new(&robot);
    let (mut jm, mut jn) = (Matrix3xX::zeros(7), Matrix3xX::zeros(7));
    let mut rng = Rng::new(0x6b1d_0002);
    let h = 1e-6;
    let t = 0.3;
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let q = rng.configuration(&robot);
        forward_kinematics(&robot, &mut data, &q);
        for segment in robot.segments() {
            let (m, n) = (point_position(&data, &segment.start), point_position(&data, &segment.end));
            point_jacobian(&robot, &data, &m, segment.start.carried_by, &mut jm);
            point_jacobian(&robot, &data, &n, segment.end.carried_by, &mut jn);
            let robot = &robot;
            let position = |point| move |qq: &[f64]| point_position(&fk(robot, qq), point).coords;
            let numeric_m = numeric_point_jacobian(&q, h, position(&segment.start));
            let numeric_n = numeric_point_jacobian(&q, h, position(&segment.end));
            // A point a fraction t along the segment moves as (1 - t) m + t n (docs/method.md §2).
            let numeric_t = numeric_point_jacobian(&q, h, |qq| {
                let d = fk(robot, qq);
                (1.0 - t) * point_position(&d, &segment.start).coords + t * point_position(&d, &segment.end).coords
            });
            let jt = (1.0 - t) * &jm + t * &jn;
            for (analytic, numeric) in [(&jm, &numeric_m), (&jn, &numeric_n), (&jt, &numeric_t)] {
                worst = worst.max(max_abs(&(analytic - numeric)));
            }
            // Columns of joints that do not carry the point are exactly zero.
            assert!(jm.columns(segment.start.carried_by, 7 - segment.start.carried_by).iter().all(|&v| v == 0.0));
        }
    }
    assert!(worst < 1e-7, "point Jacobians differ from central differences by {worst:e}");
}

#[test]
fn add_point_jacobian_transpose_equals_jt_u() {
    let robot = Robot::pa10();
    let mut data = KinematicsData::new(&robot);
    let mut jp = Matrix3xX::zeros(7);
    let mut rng = Rng::new(0x6b1d_0003);
    for _ in 0..1000 {
        let q = rng.configuration(&robot);
        forward_kinematics(&robot, &mut data, &q);
        let p = Point3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(0.0, 1.5));
        let u = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let scale = rng.range(-2.0, 2.0);
        let carried_by = (rng.next_u64() % 8) as usize;
        let before: Vec<f64> = (0..7).map(|_| rng.range(-1.0, 1.0)).collect();
        let mut out = before.clone();
        add_point_jacobian_transpose(&robot, &data, &p, carried_by, &u, scale, &mut out);
        point_jacobian(&robot, &data, &p, carried_by, &mut jp);
        let expected = jp.transpose() * u * scale;
        for i in 0..7 {
            assert!((out[i] - before[i] - expected[i]).abs() < 1e-14, "joint {i}, carried_by {carried_by}");
        }
    }
}

#[test]
fn point_hessian_along_matches_differences_of_the_jacobian() {
    // Revolute PA-10 and a chain with a prismatic joint (the gripper finger).
    let gripper = Robot::from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/crates/rnnik-core/data/pa10_gripper.urdf"),
        None,
        "finger_left",
    )
    .unwrap();
    for robot in [Robot::pa10(), gripper] {
        let n = robot.dof();
        let mut rng = Rng::new(31);
        for _ in 0..200 {
            let q = rng.configuration(&robot);
            let u = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let data = fk(&robot, &q);
            let p = Point3::from(data.tip.translation.vector);
            let mut analytic = nalgebra::DMatrix::zeros(n, n);
            add_point_hessian_along(&robot, &data, &p, n, &u, 1.0, &mut analytic);
            // Row i of the Hessian of u.p is the derivative of (J^T u)_i.
            let gradient = |q: &[f64]| {
                let data = fk(&robot, q);
                let p = Point3::from(data.tip.translation.vector);
                let mut g = vec![0.0; n];
                add_point_jacobian_transpose(&robot, &data, &p, n, &u, 1.0, &mut g);
                g
            };
            let h = 1e-6;
            for j in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let (gp, gm) = (gradient(&qp), gradient(&qm));
                for i in 0..n {
                    let numeric = (gp[i] - gm[i]) / (2.0 * h);
                    assert!(
                        (numeric - analytic[(i, j)]).abs() < 1e-7,
                        "{}: H[{i},{j}] {numeric} vs {}",
                        robot.name(),
                        analytic[(i, j)]
                    );
                }
            }
        }
    }
}
