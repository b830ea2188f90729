//! URDF loading: the shipped PA-10 against the built-in model, trees with branches, prismatic and
//! continuous joints, the other shipped arms, and every error case (typed, naming the culprit, no
//! panic).
// Tests unwrap freely: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};

use common::Rng;
use nalgebra::{IsometryMatrix3, Matrix6xX, Rotation3, Vector3};
use rnnik::kinematics::{KinematicsData, forward_kinematics, jacobian, point_position};
use rnnik::model::PA10_URDF;
use rnnik::{JointKind, ModelError, Robot};

const PI: f64 = std::f64::consts::PI;

fn data_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/rnnik-core/data").join(name)
}

fn load(name: &str, base: Option<&str>, tip: &str) -> Robot {
    Robot::from_urdf_file(data_path(name), base, tip).unwrap()
}

fn tip_pose(robot: &Robot, q: &[f64]) -> IsometryMatrix3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    data.tip
}

fn geometric_jacobian(robot: &Robot, q: &[f64]) -> Matrix6xX<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    jacobian(robot, &mut data);
    data.jacobian
}

/// The tip's geometric Jacobian by central differences of FK: linear rows from positions, angular
/// rows from `dR/dq R^T` (a skew matrix whose axial vector is the angular velocity).
fn numeric_jacobian(robot: &Robot, q: &[f64], h: f64) -> Matrix6xX<f64> {
    let rotation = tip_pose(robot, q).rotation.into_inner();
    let mut out = Matrix6xX::zeros(q.len());
    for i in 0..q.len() {
        let mut plus = q.to_vec();
        let mut minus = q.to_vec();
        plus[i] += h;
        minus[i] -= h;
        let (tp, tm) = (tip_pose(robot, &plus), tip_pose(robot, &minus));
        let linear = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        let w = (tp.rotation.matrix() - tm.rotation.matrix()) / (2.0 * h) * rotation.transpose();
        let angular = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) / 2.0;
        out.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        out.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
    }
    out
}

fn max_abs_diff<R: nalgebra::Dim, C: nalgebra::Dim, S1, S2>(
    a: &nalgebra::Matrix<f64, R, C, S1>,
    b: &nalgebra::Matrix<f64, R, C, S2>,
) -> f64
where
    S1: nalgebra::RawStorage<f64, R, C>,
    S2: nalgebra::RawStorage<f64, R, C>,
{
    assert_eq!(a.shape(), b.shape());
    a.iter().zip(b.iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Checks the tip Jacobian against central differences on `samples` seeded configurations.
fn assert_jacobian_matches_differences(robot: &Robot, seed: u64, samples: usize) {
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..samples {
        let q = rng.configuration(robot);
        worst = worst.max(max_abs_diff(&geometric_jacobian(robot, &q), &numeric_jacobian(robot, &q, 1e-6)));
    }
    assert!(worst < 1e-7, "{}: Jacobian differs from central differences by {worst:e}", robot.name());
}

fn err(xml: &str, base: Option<&str>, tip: &str) -> ModelError {
    match Robot::from_urdf_str(xml, base, tip) {
        Ok(robot) => panic!("expected an error, loaded {} joints", robot.dof()),
        Err(e) => e,
    }
}

/// A `base -> a -> b` chain: joint `j1` (base -> a) and joint `j2` (a -> b), each given as its
/// type and inner XML.
fn two_joint_urdf(j1: (&str, &str), j2: (&str, &str)) -> String {
    format!(
        r#"<robot name="t">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="{}"><parent link="base"/><child link="a"/>{}</joint>
  <joint name="j2" type="{}"><parent link="a"/><child link="b"/>{}</joint>
</robot>"#,
        j1.0, j1.1, j2.0, j2.1
    )
}

const REVOLUTE: (&str, &str) =
    ("revolute", r#"<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#);

// ---------------------------------------------------------------------------------------------
// The shipped PA-10 URDF against the built-in table.

#[test]
fn pa10_urdf_matches_builtin_fk_jacobian_and_segments_on_1000_configurations() {
    let builtin = Robot::pa10();
    let urdf = Robot::from_urdf_str(PA10_URDF, None, "flange").unwrap();
    let (mut db, mut du) = (KinematicsData::new(&builtin), KinematicsData::new(&urdf));
    let mut rng = Rng::new(0x5eed_0001);
    let (mut pos, mut rot, mut jac, mut seg): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..1000 {
        let q = rng.configuration(&builtin);
        forward_kinematics(&builtin, &mut db, &q);
        forward_kinematics(&urdf, &mut du, &q);
        jacobian(&builtin, &mut db);
        jacobian(&urdf, &mut du);
        pos = pos.max((db.tip.translation.vector - du.tip.translation.vector).amax());
        rot = rot.max(max_abs_diff(db.tip.rotation.matrix(), du.tip.rotation.matrix()));
        jac = jac.max(max_abs_diff(&db.jacobian, &du.jacobian));
        for (sb, su) in builtin.segments().iter().zip(urdf.segments()) {
            for (pb, pu) in [(&sb.start, &su.start), (&sb.end, &su.end)] {
                seg = seg.max((point_position(&db, pb) - point_position(&du, pu)).amax());
            }
        }
    }
    assert_eq!(du.jacobian.shape(), (6, 7));
    assert!(pos <= 1e-12, "flange position differs by {pos:e} m");
    assert!(rot <= 1e-12, "flange rotation differs by {rot:e}");
    assert!(jac <= 1e-12, "Jacobian differs by {jac:e}");
    assert!(seg <= 1e-12, "segment endpoints differ by {seg:e} m");
}

#[test]
fn pa10_urdf_has_the_builtin_joints_limits_and_segments() {
    let builtin = Robot::pa10();
    let urdf = Robot::from_urdf_str(PA10_URDF, None, "flange").unwrap();
    assert_eq!(urdf.name(), "pa10");
    assert_eq!(urdf.dof(), 7);
    assert_eq!(urdf.joint_names().collect::<Vec<_>>(), builtin.joint_names().collect::<Vec<_>>());
    assert!(urdf.joints().iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(urdf.lower().collect::<Vec<_>>(), builtin.lower().collect::<Vec<_>>());
    assert_eq!(urdf.upper().collect::<Vec<_>>(), builtin.upper().collect::<Vec<_>>());
    assert_eq!(urdf.velocity_limits().collect::<Vec<_>>(), vec![1.0, 1.0, 2.0, 2.0, 2.0 * PI, 2.0 * PI, 2.0 * PI]);
    assert_eq!(urdf.velocity_limits().collect::<Vec<_>>(), builtin.velocity_limits().collect::<Vec<_>>());
    assert!((urdf.upper().nth(1).unwrap() - 91f64.to_radians()).abs() < 1e-15);

    assert_eq!(urdf.segments().len(), 3);
    let names: Vec<&str> = urdf.segments().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["joint3->joint5", "joint5->joint7", "joint7->flange"]);
    for (sb, su) in builtin.segments().iter().zip(urdf.segments()) {
        assert_eq!((sb.start.carried_by, sb.end.carried_by), (su.start.carried_by, su.end.carried_by));
        assert!((sb.start.offset - su.start.offset).amax() < 1e-15);
        assert!((sb.end.offset - su.end.offset).amax() < 1e-15);
        assert_eq!(su.radius, 0.0);
    }
    assert!(max_abs_diff(&builtin.tip().to_homogeneous(), &urdf.tip().to_homogeneous()) < 1e-15);
}

#[test]
fn pa10_urdf_constructor_file_and_explicit_base_agree() {
    let from_str = Robot::from_urdf_str(PA10_URDF, None, "flange").unwrap();
    assert_eq!(load("pa10.urdf", None, "flange"), from_str);
    assert_eq!(load("pa10.urdf", Some("base_link"), "flange"), from_str);

    let named = Robot::pa10_urdf();
    let names: Vec<&str> = named.segments().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["upper_arm", "forearm", "hand"]);
    let builtin = Robot::pa10();
    assert_eq!(named.joint_names().collect::<Vec<_>>(), builtin.joint_names().collect::<Vec<_>>());
    let q = [0.1, -0.4, 0.7, 1.2, -0.3, 0.5, 2.0];
    assert!((tip_pose(&named, &q).translation.vector - tip_pose(&builtin, &q).translation.vector).amax() < 1e-12);
}

#[test]
fn pa10_urdf_sub_chains_start_at_the_base_link_given() {
    let forearm = load("pa10.urdf", Some("link3"), "flange");
    assert_eq!(forearm.joint_names().collect::<Vec<_>>(), ["joint4", "joint5", "joint6", "joint7"]);
    // At zero, link3's frame sits at the shoulder with z along the upper arm: 0.45 + 0.48 + 0.07.
    let p = tip_pose(&forearm, &[0.0; 4]).translation.vector;
    assert!((p - Vector3::new(0.0, 0.0, 1.0)).amax() < 1e-12, "{p}");
}

// ---------------------------------------------------------------------------------------------
// Trees: the gripper and camera branches.

#[test]
fn gripper_tree_with_flange_tip_loads_exactly_the_arm_chain() {
    let builtin = Robot::pa10();
    let robot = load("pa10_gripper.urdf", None, "flange");
    assert_eq!(robot.joint_names().collect::<Vec<_>>(), builtin.joint_names().collect::<Vec<_>>());
    assert_eq!(robot.segments().len(), 3);
    let mut rng = Rng::new(0x5eed_0002);
    for _ in 0..1000 {
        let q = rng.configuration(&builtin);
        let (a, b) = (tip_pose(&robot, &q), tip_pose(&builtin, &q));
        assert!(max_abs_diff(&a.to_homogeneous(), &b.to_homogeneous()) <= 1e-12);
    }
}

#[test]
fn gripper_finger_tip_adds_a_prismatic_joint_whose_jacobian_matches_differences() {
    let robot = load("pa10_gripper.urdf", None, "finger_left");
    assert_eq!(robot.dof(), 8);
    let last = &robot.joints()[7];
    assert_eq!((last.name.as_str(), last.kind), ("finger_left_joint", JointKind::Prismatic));
    assert_eq!((last.lower, last.upper, last.velocity), (0.0, 0.04, 0.1));
    // The flange and palm fixed joints are folded into the finger joint's origin: flange 0.07 up,
    // palm 0.02 up and turned 45 deg about z, finger 0.01 along the palm's y and 0.04 up.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let expected_origin = Vector3::new(-0.01 * s, 0.01 * s, 0.13);
    assert!((last.origin.translation.vector - expected_origin).amax() < 1e-15);
    let mut q = [0.0; 8];
    let p0 = tip_pose(&robot, &q).translation.vector;
    assert!((p0 - Vector3::new(-0.01 * s, 0.01 * s, 1.377)).amax() < 1e-12, "{p0}");
    q[7] = 0.03;
    let p1 = tip_pose(&robot, &q).translation.vector;
    assert!((p1 - Vector3::new(-0.04 * s, 0.04 * s, 1.377)).amax() < 1e-12, "{p1}");
    assert_jacobian_matches_differences(&robot, 0x5eed_0003, 1000);
}

#[test]
fn gripper_mimic_finger_on_the_chain_is_unsupported() {
    let e = Robot::from_urdf_file(data_path("pa10_gripper.urdf"), None, "finger_right").unwrap_err();
    assert!(matches!(&e, ModelError::UnsupportedJoint { joint, .. } if joint == "finger_right_joint"), "{e:?}");
    let message = e.to_string();
    assert!(message.contains("finger_right_joint") && message.contains("finger_left_joint"), "{message}");
}

#[test]
fn gripper_camera_branch_loads_its_own_chain() {
    let camera = load("pa10_gripper.urdf", None, "camera_link");
    assert_eq!(camera.joint_names().collect::<Vec<_>>(), ["joint1", "joint2", "joint3", "camera_pan"]);
    assert_jacobian_matches_differences(&camera, 0x5eed_0004, 200);

    let xml = std::fs::read_to_string(data_path("pa10_gripper.urdf")).unwrap();
    let e = err(&xml, Some("camera_link"), "flange");
    assert_eq!(e, ModelError::TipNotBelowBase { base: "camera_link".into(), tip: "flange".into() });
    assert!(e.to_string().contains("camera_link") && e.to_string().contains("flange"));
}

// ---------------------------------------------------------------------------------------------
// Joint types, conventions and folding.

/// A revolute (z), a prismatic along (1, 1, 0)/sqrt 2 behind a tilted origin, a revolute (y) and a
/// fixed tip offset.
const PRISMATIC_ARM: &str = r#"<robot name="slider">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="l1"/><child link="l2"/><origin xyz="0.1 0 0.05" rpy="0.3 -0.2 0.4"/><axis xyz="2 2 0"/>
    <limit lower="-0.2" upper="0.5" effort="10" velocity="0.25"/>
  </joint>
  <joint name="bend" type="revolute">
    <parent link="l2"/><child link="l3"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l3"/><child link="tool"/><origin xyz="0.05 0 0.15" rpy="0 0.5 0"/>
  </joint>
</robot>"#;

#[test]
fn prismatic_joint_fk_and_jacobian_match_central_differences() {
    let robot = Robot::from_urdf_str(PRISMATIC_ARM, None, "tool").unwrap();
    assert_eq!(robot.dof(), 3);
    let slide = &robot.joints()[1];
    assert_eq!(slide.kind, JointKind::Prismatic);
    assert!((slide.axis.into_inner() - Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt()).amax() < 1e-15);
    assert_eq!((slide.lower, slide.upper, slide.velocity), (-0.2, 0.5, 0.25));

    let mut rng = Rng::new(0x5eed_0005);
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        let q = rng.configuration(&robot);
        let mut data = KinematicsData::new(&robot);
        forward_kinematics(&robot, &mut data, &q);
        jacobian(&robot, &mut data);
        // Sliding moves the tip along the slide axis by exactly the slide distance, without turning it.
        let mut moved = q.clone();
        moved[1] += 0.1;
        let after = tip_pose(&robot, &moved);
        let axis = data.joint_axes[1];
        assert!((after.translation.vector - data.tip.translation.vector - 0.1 * axis).amax() < 1e-14);
        assert!(max_abs_diff(after.rotation.matrix(), data.tip.rotation.matrix()) < 1e-15);
        assert!((data.jacobian.fixed_view::<3, 1>(0, 1) - axis).amax() < 1e-15);
        assert_eq!(data.jacobian.fixed_view::<3, 1>(3, 1).amax(), 0.0);
        worst = worst.max(max_abs_diff(&data.jacobian, &numeric_jacobian(&robot, &q, 1e-6)));
    }
    assert!(worst < 1e-7, "Jacobian differs from central differences by {worst:e}");
}

#[test]
fn origin_rpy_means_rz_yaw_ry_pitch_rx_roll() {
    let xml = r#"<robot name="rpy">
  <link name="base"/><link name="a"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="a"/><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 1.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>
  </joint>
</robot>"#;
    let robot = Robot::from_urdf_str(xml, None, "a").unwrap();
    let origin = robot.joints()[0].origin;
    let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.1)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.5)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
    assert!(max_abs_diff(origin.rotation.matrix(), expected.matrix()) < 1e-15);
    assert_eq!(origin.translation.vector, Vector3::new(0.1, -0.2, 0.3));
}

#[test]
fn fixed_joints_fold_into_the_next_origin_and_the_tip() {
    let xml = r#"<robot name="fold">
  <link name="w"/><link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="tip"/>
  <joint name="f0" type="fixed"><parent link="w"/><child link="base"/><origin xyz="0 0 1"/></joint>
  <joint name="f1" type="fixed"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/></joint>
  <joint name="m1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="f2" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="f3" type="fixed"><parent link="c"/><child link="d"/><origin xyz="0.3 0 0"/></joint>
  <joint name="m2" type="continuous"><parent link="d"/><child link="e"/><axis xyz="1 0 0"/></joint>
  <joint name="f4" type="fixed"><parent link="e"/><child link="tip"/><origin xyz="0 0 0.05"/></joint>
</robot>"#;
    let robot = Robot::from_urdf_str(xml, Some("base"), "tip").unwrap();
    assert_eq!(robot.joint_names().collect::<Vec<_>>(), ["m1", "m2"]);
    assert!((robot.joints()[0].origin.translation.vector - Vector3::new(0.0, 0.0, 0.3)).amax() < 1e-15);
    // f2 then f3: 0.2 along x, then 0.3 along the turned frame's x (the base y).
    assert!((robot.joints()[1].origin.translation.vector - Vector3::new(0.2, 0.3, 0.0)).amax() < 1e-15);
    assert!((robot.tip().translation.vector - Vector3::new(0.0, 0.0, 0.05)).amax() < 1e-15);
    // From the root `w`, f0 adds a metre in front of everything.
    let from_root = Robot::from_urdf_str(xml, None, "tip").unwrap();
    let p = tip_pose(&from_root, &[0.0, 0.0]).translation.vector;
    assert!((p - Vector3::new(0.2, 0.3, 1.35)).amax() < 1e-15, "{p}");
}

#[test]
fn continuous_joints_have_no_position_limits() {
    let with_limit = two_joint_urdf(REVOLUTE, ("continuous", r#"<axis xyz="0 1 0"/><limit effort="1" velocity="3"/>"#));
    let robot = Robot::from_urdf_str(&with_limit, None, "b").unwrap();
    let j = &robot.joints()[1];
    assert_eq!((j.kind, j.lower, j.upper, j.velocity), (JointKind::Revolute, f64::NEG_INFINITY, f64::INFINITY, 3.0));

    let bare = two_joint_urdf(REVOLUTE, ("continuous", r#"<axis xyz="0 1 0"/>"#));
    let j = Robot::from_urdf_str(&bare, None, "b").unwrap().joints()[1].clone();
    assert_eq!((j.lower, j.upper, j.velocity), (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY));
}

#[test]
fn zero_velocity_means_no_speed_limit() {
    let xml = two_joint_urdf(REVOLUTE, ("prismatic", r#"<limit lower="-0.1" upper="0.1" effort="0" velocity="0"/>"#));
    let robot = Robot::from_urdf_str(&xml, None, "b").unwrap();
    let j = &robot.joints()[1];
    assert_eq!((j.lower, j.upper, j.velocity), (-0.1, 0.1, f64::INFINITY));
    // URDF's default axis is x.
    assert_eq!(j.axis.into_inner(), Vector3::x());
}

#[test]
fn urdf_1_2_omitted_limit_attributes_mean_no_limit() {
    let xml = two_joint_urdf(REVOLUTE, ("prismatic", "<limit/>")).replace(r#"name="t""#, r#"name="t" version="1.2""#);
    let robot = Robot::from_urdf_str(&xml, None, "b").unwrap();
    let j = &robot.joints()[1];
    assert_eq!((j.lower, j.upper, j.velocity), (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY));
}

#[test]
fn branches_of_unsupported_types_off_the_chain_are_ignored() {
    let xml = r#"<robot name="t">
  <link name="base"/><link name="a"/><link name="free"/><link name="table"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="f" type="floating"><parent link="base"/><child link="free"/></joint>
  <joint name="p" type="planar"><parent link="a"/><child link="table"/></joint>
</robot>"#;
    assert_eq!(Robot::from_urdf_str(xml, None, "a").unwrap().dof(), 1);
}

// ---------------------------------------------------------------------------------------------
// The other shipped arms.

#[test]
fn ur5_like_loads_with_six_joints_and_its_zero_pose() {
    let robot = load("ur5_like.urdf", None, "tool0");
    assert_eq!(robot.dof(), 6);
    assert_eq!(robot.name(), "ur5_like");
    // From `base_link` the chain is the same; only the link list differs (no `world` link).
    let from_base = load("ur5_like.urdf", Some("base_link"), "tool0");
    assert_eq!(
        (from_base.joints(), from_base.tip(), from_base.segments()),
        (robot.joints(), robot.tip(), robot.segments())
    );
    assert_eq!(robot.links()[0].name, "world");
    assert_eq!(from_base.links()[0].name, "base_link");
    let p = tip_pose(&robot, &[0.0; 6]).translation.vector;
    assert!((p - Vector3::new(0.81725, 0.19145, -0.005491)).amax() < 1e-12, "{p}");
    // Every joint origin is distinct and mobile except the first, which sits on the base axis.
    assert_eq!(robot.segments().len(), 6);
    assert!(robot.velocity_limits().all(|v| v == 3.15));
    assert_jacobian_matches_differences(&robot, 0x5eed_0006, 500);
}

#[test]
fn snake12_loads_with_twelve_joints() {
    let robot = load("snake12.urdf", None, "tip");
    assert_eq!(robot.dof(), 12);
    assert_eq!(robot.segments().len(), 12);
    for (i, joint) in robot.joints().iter().enumerate() {
        let expected = if i % 2 == 0 { Vector3::y() } else { Vector3::z() };
        assert_eq!(joint.axis.into_inner(), expected, "{}", joint.name);
        assert!((joint.upper - 150f64.to_radians()).abs() < 1e-15 && joint.lower == -joint.upper);
        assert_eq!(joint.velocity, 2.0);
    }
    let p = tip_pose(&robot, &[0.0; 12]).translation.vector;
    assert!((p - Vector3::new(0.0, 0.0, 1.3)).amax() < 1e-12, "{p}");
    assert_jacobian_matches_differences(&robot, 0x5eed_0007, 300);
}

// ---------------------------------------------------------------------------------------------
// Errors: typed, naming the joint or link, never a panic.

#[test]
fn malformed_xml_is_malformed_urdf() {
    for xml in ["", "garbage", "<robot", "<robot name=\"x\"><link name=\"a\"></robot>", "\u{0}\u{1}<<>>"] {
        assert!(matches!(err(xml, None, "a"), ModelError::MalformedUrdf { .. }), "{xml:?}");
    }
    // Text that is not XML: the reader's message with its line and column.
    let e = err("<robot name=\"x\">\n  <link name=\"a\">\n</robot>", None, "a");
    assert!(matches!(&e, ModelError::MalformedUrdf { reason } if reason.contains("at 3:1")), "{e:?}");
}

#[test]
fn unreadable_numbers_name_the_element_joint_attribute_and_line() {
    // A vector with the wrong number of values (line 4 of the document).
    let xml =
        two_joint_urdf(REVOLUTE, ("revolute", r#"<origin xyz="0 0"/><limit lower="-1" upper="1" velocity="1"/>"#));
    let e = err(&xml, None, "b");
    let expected = ModelError::InvalidUrdfValue {
        line: 4,
        element: "origin",
        owner: "joint `j2`".into(),
        attribute: "xyz",
        value: "0 0".into(),
        expected: "3 numbers",
    };
    assert_eq!(e, expected);
    assert_eq!(e.to_string(), r#"URDF line 4: <origin> of joint `j2` has xyz="0 0", which is not 3 numbers"#);
    // A limit that is no number, in the first joint.
    let j1 = ("revolute", r#"<axis xyz="0 0 1"/><limit lower="-1.0x" upper="1" velocity="1"/>"#);
    let e = err(&two_joint_urdf(j1, REVOLUTE), None, "b");
    assert!(
        matches!(&e, ModelError::InvalidUrdfValue { line: 3, element, owner, attribute, value, .. }
            if *element == "limit" && owner == "joint `j1`" && *attribute == "lower" && value == "-1.0x"),
        "{e:?}"
    );
    // In a link, on a later line of a multi-line document.
    let xml = PA10_URDF.replacen(r#"<cylinder radius="0.07""#, r#"<cylinder radius="0.07m""#, 1);
    let e = err(&xml, None, "flange");
    let ModelError::InvalidUrdfValue { line, owner, attribute, .. } = &e else { panic!("{e:?}") };
    let expected_line = PA10_URDF[..PA10_URDF.find(r#"<cylinder radius="0.07""#).unwrap()].lines().count() as u32;
    assert_eq!((*line, owner.as_str(), *attribute), (expected_line, "link `link2`", "radius"), "{e}");
}

#[test]
fn an_explicit_zero_limit_is_reported_as_such_not_as_missing() {
    let zero = ("revolute", r#"<axis xyz="0 1 0"/><limit lower="0" upper="0" effort="0" velocity="0"/>"#);
    let e = err(&two_joint_urdf(REVOLUTE, zero), None, "b");
    assert_eq!(e, ModelError::ZeroRangeLimits { joint: "j2".into(), kind: "revolute".into(), line: 4 });
    assert!(e.to_string().contains("lower = upper = 0") && e.to_string().contains("`j2`"), "{e}");
    // Without lower and upper the limits are still missing.
    let bare = ("prismatic", r#"<axis xyz="0 1 0"/><limit effort="0" velocity="0"/>"#);
    let e = err(&two_joint_urdf(REVOLUTE, bare), None, "b");
    assert_eq!(e, ModelError::MissingLimits { joint: "j2".into(), kind: "prismatic".into() });
}

#[test]
fn a_tip_without_a_joint_above_it_says_so() {
    let xml = r#"<robot name="t"><link name="base"/><link name="a"/><link name="island"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>"#;
    let e = err(xml, None, "island");
    assert_eq!(e, ModelError::TipWithoutChain { tip: "island".into(), isolated: true });
    assert!(e.to_string().contains("`island` is connected to no joint"), "{e}");
    let e = err(xml, None, "base");
    assert_eq!(e, ModelError::TipWithoutChain { tip: "base".into(), isolated: false });
    assert!(e.to_string().contains("root of the URDF tree"), "{e}");
}

#[test]
fn truncated_pa10_urdf_is_malformed_urdf_at_every_length() {
    let end = PA10_URDF.find("</robot>").unwrap() + "</robot>".len();
    for cut in (0..end).filter(|&c| PA10_URDF.is_char_boundary(c)) {
        let e = err(&PA10_URDF[..cut], None, "flange");
        assert!(matches!(e, ModelError::MalformedUrdf { .. }), "cut at {cut}: {e:?}");
    }
}

#[test]
fn mutated_urdf_never_panics() {
    let mut rng = Rng::new(0x5eed_0008);
    let bytes = PA10_URDF.as_bytes();
    const ALPHABET: &[u8] = b"<>/=\"' abc0123456789.-+eEnNaAiIfF\n";
    for _ in 0..2000 {
        let mut mutated = bytes.to_vec();
        for _ in 0..1 + rng.next_u64() % 4 {
            let at = (rng.next_u64() % mutated.len() as u64) as usize;
            mutated[at] = ALPHABET[(rng.next_u64() % ALPHABET.len() as u64) as usize];
        }
        let text = String::from_utf8(mutated).unwrap();
        if let Ok(robot) = Robot::from_urdf_str(&text, None, "flange") {
            assert!(robot.dof() >= 1);
        }
    }
}

#[test]
fn unknown_links_are_named_with_the_links_available() {
    let e = err(PA10_URDF, None, "wrist");
    assert!(matches!(&e, ModelError::UnknownLink { link, .. } if link == "wrist"), "{e:?}");
    let message = e.to_string();
    assert!(message.contains("`wrist`") && message.contains("base_link") && message.contains("flange"), "{message}");
    let e = err(PA10_URDF, Some("plinth"), "flange");
    assert!(matches!(&e, ModelError::UnknownLink { link, .. } if link == "plinth"), "{e:?}");
    assert!(e.to_string().contains("plinth"));
}

#[test]
fn tip_above_base_is_tip_not_below_base() {
    let e = err(PA10_URDF, Some("link5"), "link3");
    assert_eq!(e, ModelError::TipNotBelowBase { base: "link5".into(), tip: "link3".into() });
    assert!(e.to_string().contains("link5") && e.to_string().contains("link3"));
}

#[test]
fn floating_planar_and_spherical_joints_on_the_chain_are_unsupported() {
    for kind in ["floating", "planar", "spherical"] {
        let e = err(&two_joint_urdf(REVOLUTE, (kind, "")), None, "b");
        assert_eq!(e, ModelError::UnsupportedJoint { joint: "j2".into(), kind: kind.into() });
        assert!(e.to_string().contains("`j2`") && e.to_string().contains(kind));
    }
}

#[test]
fn nan_and_inverted_limits_are_invalid_limits() {
    let cases = [
        (r#"lower="nan" upper="1" velocity="1""#, "lower"),
        (r#"lower="-1" upper="NaN" velocity="1""#, "upper"),
        (r#"lower="1" upper="-1" velocity="1""#, "inverted"),
        (r#"lower="-1" upper="1" velocity="nan""#, "velocity"),
        (r#"lower="-1" upper="1" velocity="-2""#, "negative velocity"),
        (r#"lower="inf" upper="inf" velocity="1""#, "infinite lower"),
    ];
    for (limit, what) in cases {
        let j2 = format!(r#"<axis xyz="0 1 0"/><limit {limit}/>"#);
        let e = err(&two_joint_urdf(REVOLUTE, ("revolute", &j2)), None, "b");
        let ModelError::InvalidLimits { joint, lower, upper, velocity } = &e else {
            panic!("{what}: expected InvalidLimits, got {e:?}");
        };
        assert_eq!(joint, "j2", "{what}");
        match what {
            "lower" => assert!(lower.is_nan()),
            "upper" => assert!(upper.is_nan()),
            "velocity" => assert!(velocity.is_nan()),
            _ => {}
        }
        assert!(e.to_string().contains("`j2`"), "{what}: {e}");
    }
}

#[test]
fn revolute_and_prismatic_joints_without_limits_are_missing_limits() {
    for kind in ["revolute", "prismatic"] {
        let e = err(&two_joint_urdf(REVOLUTE, (kind, r#"<axis xyz="0 1 0"/>"#)), None, "b");
        assert_eq!(e, ModelError::MissingLimits { joint: "j2".into(), kind: kind.into() });
        assert!(e.to_string().contains("`j2`"));
    }
}

#[test]
fn non_finite_origins_are_invalid_geometry_naming_the_joint() {
    let nan_xyz = r#"<origin xyz="0 nan 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#;
    let inf_rpy = r#"<origin rpy="0 inf 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#;
    for inner in [nan_xyz, inf_rpy] {
        let e = err(&two_joint_urdf(REVOLUTE, ("revolute", inner)), None, "b");
        assert!(matches!(&e, ModelError::InvalidGeometry { joint, field: "origin", .. } if joint == "j2"), "{e:?}");
        assert!(e.to_string().contains("`j2`"));
    }
    // A fixed joint's bad origin is reported against the fixed joint, not the one it folds into.
    let e = err(&two_joint_urdf(("fixed", r#"<origin xyz="nan 0 0"/>"#), REVOLUTE), None, "b");
    assert!(matches!(&e, ModelError::InvalidGeometry { joint, field: "origin", .. } if joint == "j1"), "{e:?}");
}

#[test]
fn zero_or_non_finite_axes_are_invalid_geometry() {
    for axis in ["0 0 0", "nan 0 1", "0 inf 0", "1e-300 0 0"] {
        let inner = format!(r#"<axis xyz="{axis}"/><limit lower="-1" upper="1" velocity="1"/>"#);
        let e = err(&two_joint_urdf(REVOLUTE, ("revolute", &inner)), None, "b");
        assert!(
            matches!(&e, ModelError::InvalidGeometry { joint, field: "axis", .. } if joint == "j2"),
            "{axis}: {e:?}"
        );
        assert!(e.to_string().contains("`j2`"));
    }
}

#[test]
fn chains_without_movable_joints_are_no_joints() {
    let fixed = ("fixed", r#"<origin xyz="0 0 0.1"/>"#);
    let e = err(&two_joint_urdf(fixed, fixed), None, "b");
    assert_eq!(e, ModelError::NoJoints { base: "base".into(), tip: "b".into() });
    assert!(e.to_string().contains("`base`") && e.to_string().contains("`b`"));
    let e = err(PA10_URDF, Some("link4"), "link4");
    assert_eq!(e, ModelError::NoJoints { base: "link4".into(), tip: "link4".into() });
    // Only the fixed flange joint between link7 and the flange.
    assert!(matches!(err(PA10_URDF, Some("link7"), "flange"), ModelError::NoJoints { .. }));
}

#[test]
fn non_tree_urdfs_are_malformed_and_name_the_culprit() {
    let two_parents = r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="c"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let cycle = r#"<robot name="t"><link name="a"/><link name="b"/>
  <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="ba" type="revolute"><parent link="b"/><child link="a"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>"#;
    let dangling = r#"<robot name="t"><link name="a"/>
  <joint name="ax" type="fixed"><parent link="a"/><child link="x"/></joint></robot>"#;
    let twice_link = r#"<robot name="t"><link name="a"/><link name="a"/></robot>"#;
    let twice_joint = two_joint_urdf(REVOLUTE, REVOLUTE).replace(r#"name="j2""#, r#"name="j1""#);
    for (xml, tip, culprit) in [
        (two_parents, "c", "`c`"),
        (cycle, "b", "`b`"),
        (dangling, "a", "`x`"),
        (twice_link, "a", "`a`"),
        (&twice_joint, "b", "`j1`"),
    ] {
        let e = err(xml, None, tip);
        assert!(matches!(e, ModelError::MalformedUrdf { .. }), "{culprit}: {e:?}");
        assert!(e.to_string().contains(culprit), "{e}");
    }
}

#[test]
fn unreadable_and_malformed_files_name_the_path() {
    let missing = Path::new("/nonexistent/rnnik/robot.urdf");
    let e = Robot::from_urdf_file(missing, None, "flange").unwrap_err();
    assert!(matches!(&e, ModelError::UrdfIo { path, .. } if path == missing), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/rnnik/robot.urdf"), "{e}");

    let bad = std::env::temp_dir().join(format!("rnnik-urdf-test-{}.urdf", std::process::id()));
    std::fs::write(&bad, &PA10_URDF[..200]).unwrap();
    let e = Robot::from_urdf_file(&bad, None, "flange").unwrap_err();
    std::fs::remove_file(&bad).unwrap();
    assert!(matches!(&e, ModelError::MalformedUrdf { reason } if reason.contains(&*bad.to_string_lossy())), "{e:?}");
}

#[test]
fn deeply_nested_xml_is_malformed_urdf_not_a_stack_overflow() {
    let nested = |depth: usize| {
        format!(
            "<robot name=\"x\"><link name=\"a\"/><link name=\"b\">{}{}</link>\
             <joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
            "<v k='>'><!-- <w> --><![CDATA[<x>]]>".repeat(depth),
            "</v>".repeat(depth)
        )
    };
    // Well within the limit the document loads (the comment, CDATA and quoted `>` do not count).
    assert_eq!(Robot::from_urdf_str(&nested(100), None, "b").unwrap().dof(), 1);
    for depth in [129, 10_000, 1_000_000] {
        let e = err(&nested(depth), None, "b");
        assert!(matches!(&e, ModelError::MalformedUrdf { reason } if reason.contains("nest")), "{depth}: {e:?}");
    }
}
