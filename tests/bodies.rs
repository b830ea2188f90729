//! Link bodies: from the URDF's `<collision>` elements (hulls, fitted capsules), from the user,
//! locked joints, SRDF exclusions, joint limits, and the shipped Panda and iiwa.

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{IsometryMatrix3, Point3, Rotation3, Translation3, Vector3};
use rnnik::kinematics::{KinematicsData, body_frame, forward_kinematics};
use rnnik::model::{ExclusionReason, PANDA_URDF};
use rnnik::{
    BodyShape, CollisionGeometry, CollisionMode, JointLimits, ModelError, Robot, Shape, Sphere, TriMesh, UrdfOptions,
    UrdfSource,
};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/rnnik-core/data").join(path)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rnnik-bodies-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn tf(xyz: [f64; 3], rpy: [f64; 3]) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::from(Vector3::from(xyz)),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn rz(q: f64) -> IsometryMatrix3<f64> {
    tf([0.0; 3], [0.0, 0.0, q])
}

/// A mesh's vertices (m) read from a shipped file, in its own frame.
fn vertices(path: &str) -> Vec<Point3<f64>> {
    TriMesh::from_file(&data(path), Default::default(), false, 1.0).unwrap().vertices.to_vec()
}

/// The largest signed distance of `points` from the hull of `hull` (<= 0 inside).
fn outside_hull(hull: &[Point3<f64>], points: &[Point3<f64>]) -> f64 {
    use parry3d_f64::math::Vector;
    let input: Vec<Vector> = hull.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let (v, faces) = parry3d_f64::transformation::convex_hull(&input);
    let v: Vec<Point3<f64>> = v.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect();
    let mut worst = f64::NEG_INFINITY;
    for p in points {
        let inside = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| v[i as usize]);
                let n = (b - a).cross(&(c - a)).normalize();
                n.dot(&(p - a))
            })
            .fold(f64::NEG_INFINITY, f64::max);
        worst = worst.max(inside);
    }
    worst
}

fn distance_to_segment(a: &Point3<f64>, b: &Point3<f64>, p: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// Each Panda collision element: its body, its index in the body, the mesh, and the transform
/// from the mesh's frame to the body's link frame (from the URDF by hand: the fingers hang from
/// the hand at z 0.0584, moved 0.04 m along +y and -y, the right one turned half round z).
fn panda_elements() -> Vec<(&'static str, usize, &'static str, IsometryMatrix3<f64>)> {
    let mut out: Vec<(&'static str, usize, &'static str, IsometryMatrix3<f64>)> = [
        ("panda_link0", "link0"),
        ("panda_link1", "link1"),
        ("panda_link2", "link2"),
        ("panda_link3", "link3"),
        ("panda_link4", "link4"),
        ("panda_link5", "link5"),
        ("panda_link6", "link6"),
        ("panda_link7", "link7"),
        ("panda_hand", "hand"),
    ]
    .into_iter()
    .map(|(link, mesh)| (link, 0, mesh, IsometryMatrix3::identity()))
    .collect();
    out.push(("panda_hand", 1, "finger", tf([0.0, 0.04, 0.0584], [0.0; 3])));
    out.push(("panda_hand", 2, "finger", tf([0.0, -0.04, 0.0584], [0.0; 3]) * rz(std::f64::consts::PI)));
    out
}

fn body<'a>(robot: &'a Robot, link: &str) -> &'a rnnik::LinkBody {
    robot.bodies().iter().chain(robot.fixed_bodies()).find(|b| b.link == link).unwrap()
}

#[test]
fn panda_hulls_contain_every_vertex_of_their_meshes() {
    let robot = Robot::panda(CollisionMode::Hulls);
    assert_eq!(robot.collision_geometry(), CollisionGeometry::Hulls);
    assert_eq!(robot.dof(), 7);
    assert_eq!(robot.fixed_bodies().len(), 1);
    assert_eq!(robot.bodies().len(), 8);
    for (link, index, mesh, link_from_mesh) in panda_elements() {
        let BodyShape::ConvexHull(hull) = &body(&robot, link).shapes[index] else { panic!("{link} {index}") };
        let pose = IsometryMatrix3::from_parts(hull.pose.translation, hull.pose.rotation.to_rotation_matrix());
        let hull_points: Vec<Point3<f64>> = hull.points.iter().map(|p| pose * p).collect();
        let mesh_points: Vec<Point3<f64>> =
            vertices(&format!("panda/meshes/collision/{mesh}.obj")).iter().map(|p| link_from_mesh * p).collect();
        let worst = outside_hull(&hull_points, &mesh_points);
        assert!(worst <= 1e-9, "{link} {index}: a vertex {worst} m outside the hull");
        // And the hull is tight: some vertex lies on it.
        assert!(worst > -1e-9, "{link} {index}: {worst}");
    }
}

#[test]
fn panda_capsules_contain_every_vertex_and_report_their_volume_ratios() {
    let robot = Robot::panda(CollisionMode::Capsules);
    assert_eq!(robot.collision_geometry(), CollisionGeometry::Capsules);
    for (link, index, mesh, link_from_mesh) in panda_elements() {
        let BodyShape::Capsule(c) = &body(&robot, link).shapes[index] else { panic!("{link} {index}") };
        for v in vertices(&format!("panda/meshes/collision/{mesh}.obj")) {
            let d = distance_to_segment(&c.a, &c.b, &(link_from_mesh * v));
            assert!(d <= c.radius + 1e-9, "{link} {index}: vertex at {d} m from the axis, radius {}", c.radius);
        }
    }
    let fits = robot.capsule_fits();
    assert_eq!(fits.len(), 11);
    for fit in fits {
        println!("{:12} {:18} capsule/hull volume {:.3}", fit.link, fit.source_link, fit.ratio());
        assert!(fit.ratio() >= 1.0 && fit.ratio() < 2.6, "{fit:?}");
    }
    let mean = fits.iter().map(|f| f.ratio()).sum::<f64>() / fits.len() as f64;
    println!("mean ratio {mean:.3}");
    assert!(mean < 2.0, "{mean}");
}

/// The Panda's grasp target by hand from the URDF's numbers.
fn panda_grasp_target(q: &[f64; 7]) -> IsometryMatrix3<f64> {
    // The URDF's rounded quarter turn, not pi/2.
    #[allow(clippy::approx_constant)]
    let h = 1.57079632679;
    let origins = [
        tf([0.0, 0.0, 0.333], [0.0; 3]),
        tf([0.0; 3], [-h, 0.0, 0.0]),
        tf([0.0, -0.316, 0.0], [h, 0.0, 0.0]),
        tf([0.0825, 0.0, 0.0], [h, 0.0, 0.0]),
        tf([-0.0825, 0.384, 0.0], [-h, 0.0, 0.0]),
        tf([0.0; 3], [h, 0.0, 0.0]),
        tf([0.088, 0.0, 0.0], [h, 0.0, 0.0]),
    ];
    let mut t = IsometryMatrix3::identity();
    for (origin, qi) in origins.iter().zip(q) {
        t = t * origin * rz(*qi);
    }
    t * tf([0.0, 0.0, 0.107], [0.0; 3]) * rz(-std::f64::consts::FRAC_PI_4) * tf([0.0, 0.0, 0.105], [0.0; 3])
}

#[test]
fn panda_grasp_target_matches_the_urdf_composed_by_hand() {
    let robot = Robot::panda(CollisionMode::Segments);
    let mut data = KinematicsData::new(&robot);
    let configurations = [
        [0.0; 7],
        [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7],
        [-2.5, 1.6, -2.8, -0.1, 2.9, 3.5, -2.9],
        [1.0, 0.0, -1.0, -1.5, 1.0, 0.5, 0.0],
    ];
    for q in &configurations {
        forward_kinematics(&robot, &mut data, q);
        let want = panda_grasp_target(q);
        assert!((data.tip.to_homogeneous() - want.to_homogeneous()).amax() < 1e-12, "{q:?}");
    }
    forward_kinematics(&robot, &mut data, &[0.0; 7]);
    // 1e-11: the URDF's quarter turns are rounded to 1.57079632679.
    assert!((data.tip.translation.vector - Vector3::new(0.088, 0.0, 0.821)).amax() < 1e-11);
    assert_eq!(robot.joint_names().collect::<Vec<_>>(), (1..=7).map(|i| format!("panda_joint{i}")).collect::<Vec<_>>());
}

#[test]
fn every_placed_shape_lies_within_its_bodys_reach_of_the_carrying_frame() {
    for robot in [Robot::panda(CollisionMode::Hulls), Robot::panda(CollisionMode::Capsules)] {
        let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7];
        let mut data = KinematicsData::new(&robot);
        forward_kinematics(&robot, &mut data, &q);
        let placed = robot.link_bodies(&q).unwrap();
        let bodies: Vec<_> = robot.fixed_bodies().iter().chain(robot.bodies()).collect();
        assert_eq!(placed.len(), bodies.len());
        for ((name, shapes), body) in placed.iter().zip(&bodies) {
            assert_eq!(name, &body.link);
            let frame = body_frame(&data, body);
            let origin = match body.carried_by {
                0 => Point3::from(data.base.translation.vector),
                k => Point3::from(data.moving_frames[k - 1].translation.vector),
            };
            for (shape, local) in shapes.iter().zip(&body.shapes) {
                assert_eq!(shape, &local.placed(&frame));
                let far = match shape {
                    Shape::ConvexHull(h) => h.points.iter().map(|p| (h.pose * p - origin).norm()).fold(0.0, f64::max),
                    Shape::Capsule(c) => (c.a - origin).norm().max((c.b - origin).norm()) + c.radius,
                    other => panic!("{other:?}"),
                };
                assert!(far <= body.reach + 1e-12 && far > 0.5 * body.reach, "{name}: {far} vs {}", body.reach);
            }
        }
    }
}

/// The Panda URDF with `joint` made fixed at `value` (its origin composed with the rotation).
fn panda_with_fixed(xml: &str, joint: &str, value: f64) -> String {
    let start = xml.find(&format!("<joint name=\"{joint}\" type=\"revolute\">")).unwrap();
    let end = start + xml[start..].find("</joint>").unwrap();
    let block = &xml[start..end];
    let origin_at = block.find("<origin").unwrap();
    let origin_line = &block[origin_at..origin_at + block[origin_at..].find("/>").unwrap() + 2];
    let numbers = |attr: &str| -> [f64; 3] {
        let s = origin_line.split(&format!("{attr}=\"")).nth(1).unwrap();
        let v: Vec<f64> = s[..s.find('"').unwrap()].split_whitespace().map(|w| w.parse().unwrap()).collect();
        [v[0], v[1], v[2]]
    };
    let (xyz, rpy) = (numbers("xyz"), numbers("rpy"));
    let (r, p, y) = (Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
        * Rotation3::from_euler_angles(0.0, 0.0, value))
    .euler_angles();
    let parent = block.split("<parent link=\"").nth(1).unwrap().split('"').next().unwrap();
    let child = block.split("<child link=\"").nth(1).unwrap().split('"').next().unwrap();
    let fixed = format!(
        "<joint name=\"{joint}\" type=\"fixed\"><origin rpy=\"{r:e} {p:e} {y:e}\" xyz=\"{:e} {:e} {:e}\"/><parent link=\"{parent}\"/><child link=\"{child}\"/>",
        xyz[0], xyz[1], xyz[2]
    );
    format!("{}{}{}", &xml[..start], fixed, &xml[end..])
}

#[test]
fn locked_joints_match_a_urdf_with_those_joints_fixed() {
    let locks = [("panda_joint4", -1.2), ("panda_joint7", 0.4)];
    let mut fixed_xml = PANDA_URDF.to_string();
    for (joint, value) in locks {
        fixed_xml = panda_with_fixed(&fixed_xml, joint, value);
    }
    let dir = scratch("locked");
    let fixed_path = dir.join("panda_fixed.urdf");
    std::fs::write(&fixed_path, &fixed_xml).unwrap();
    let mut options = UrdfOptions {
        collision: CollisionMode::Hulls,
        package_dirs: vec![data("panda")],
        ..UrdfOptions::new("panda_grasptarget")
    };
    options.locked.insert("panda_finger_joint1".into(), 0.04);
    options.locked.insert("panda_finger_joint2".into(), 0.04);
    let reference = Robot::from_urdf_with(UrdfSource::File(&fixed_path), &options).unwrap();
    for (joint, value) in locks {
        options.locked.insert(joint.into(), value);
    }
    let locked = Robot::from_urdf_with(UrdfSource::File(&data("panda/panda.urdf")), &options).unwrap();
    assert_eq!(locked.dof(), 5);
    assert_eq!(locked.joint_names().collect::<Vec<_>>(), reference.joint_names().collect::<Vec<_>>());
    let (mut a, mut b) = (KinematicsData::new(&locked), KinematicsData::new(&reference));
    for q in [[0.0; 5], [0.3, -0.5, 0.2, 0.4, 1.8], [-2.0, 1.0, 2.5, -2.0, 3.0]] {
        forward_kinematics(&locked, &mut a, &q);
        forward_kinematics(&reference, &mut b, &q);
        assert!((a.tip.to_homogeneous() - b.tip.to_homogeneous()).amax() < 1e-12, "{q:?}");
        let (pa, pb) = (locked.link_bodies(&q).unwrap(), reference.link_bodies(&q).unwrap());
        assert_eq!(pa.len(), 9);
        for ((na, sa), (nb, sb)) in pa.iter().zip(&pb) {
            assert_eq!(na, nb);
            for (x, y) in sa.iter().zip(sb) {
                let (Shape::ConvexHull(x), Shape::ConvexHull(y)) = (x, y) else { panic!() };
                let worst = x
                    .points
                    .iter()
                    .zip(y.points.iter())
                    .map(|(p, r)| (x.pose * p - y.pose * r).norm())
                    .fold(0.0, f64::max);
                assert!(worst < 1e-12, "{na}: {worst}");
            }
        }
    }
    // The segment model works on the locked robot too.
    let segments_only = Robot::from_urdf_with(
        UrdfSource::File(&data("panda/panda.urdf")),
        &UrdfOptions { collision: CollisionMode::Segments, ..options.clone() },
    )
    .unwrap();
    for (a, b) in segments_only.segments().iter().zip(reference.segments()) {
        assert_eq!((&a.name, a.start.carried_by, a.end.carried_by), (&b.name, b.start.carried_by, b.end.carried_by));
        assert!((a.start.offset - b.start.offset).amax() < 1e-12 && (a.end.offset - b.end.offset).amax() < 1e-12);
    }
    assert_eq!(segments_only.segments().len(), reference.segments().len());
    assert!(segments_only.bodies().is_empty());
}

#[test]
fn locked_values_outside_the_limits_and_joints_off_the_tree_are_refused_by_name() {
    let cases: [(&str, f64, &str); 4] = [
        ("panda_joint4", 0.5, "outside the joint's limits"),
        ("panda_finger_joint1", 0.05, "outside the joint's limits"),
        ("panda_joint8", 0.0, "`fixed` joint cannot be locked"),
        ("no_such_joint", 0.0, "no such joint"),
    ];
    for (joint, value, words) in cases {
        let mut options = UrdfOptions::new("panda_grasptarget");
        options.locked.insert(joint.into(), value);
        let e = Robot::from_urdf_with(UrdfSource::Xml(PANDA_URDF), &options).unwrap_err();
        let ModelError::LockedJoint { joint: j, value: v, reason } = &e else { panic!("{e:?}") };
        assert_eq!((j.as_str(), *v), (joint, value));
        assert!(reason.contains(words), "{e}");
        assert!(e.to_string().contains(joint), "{e}");
    }
    // A joint above the base link is in the URDF but on neither the chain nor a branch of it.
    let mut options = UrdfOptions { base_link: Some("panda_link2".into()), ..UrdfOptions::new("panda_link5") };
    options.locked.insert("panda_joint1".into(), 0.0);
    let e = Robot::from_urdf_with(UrdfSource::Xml(PANDA_URDF), &options).unwrap_err();
    assert!(e.to_string().contains("neither on the chain nor on a branch"), "{e}");
}

#[test]
fn srdf_exclusions_are_the_adjacent_links_and_the_listed_pairs() {
    let dir = scratch("srdf");
    let srdf = dir.join("panda.srdf");
    std::fs::write(
        &srdf,
        r#"<?xml version="1.0"?>
<robot name="panda">
  <disable_collisions link1="panda_link0" link2="panda_link2" reason="Never"/>
  <disable_collisions link1="panda_link1" link2="panda_link0" reason="Adjacent"/>
  <disable_collisions link1="panda_leftfinger" link2="panda_link7" reason="Default"/>
  <disable_collisions link1="panda_leftfinger" link2="panda_hand" reason="Adjacent"/>
  <disable_collisions link1="panda_link5" link2="panda_link7"/>
</robot>"#,
    )
    .unwrap();
    let options = UrdfOptions { srdf: Some(srdf.clone()), ..UrdfOptions::new("panda_grasptarget") };
    let robot = Robot::from_urdf_with(UrdfSource::Xml(PANDA_URDF), &options).unwrap();
    let got: Vec<(String, String, String)> =
        robot.excluded_pairs().iter().map(|p| (p.a.clone(), p.b.clone(), p.reason.to_string())).collect();
    let chain = [
        "panda_link0",
        "panda_link1",
        "panda_link2",
        "panda_link3",
        "panda_link4",
        "panda_link5",
        "panda_link6",
        "panda_link7",
        "panda_link8",
        "panda_hand",
        "panda_grasptarget",
    ];
    let mut want: Vec<(String, String, String)> =
        chain.windows(2).map(|w| (w[0].to_string(), w[1].to_string(), "adjacent".to_string())).collect();
    // The finger is folded into the hand: finger-hand is within one body, finger-link7 is hand-link7.
    for (a, b, r) in [
        ("panda_link0", "panda_link2", "srdf: Never"),
        ("panda_link7", "panda_hand", "srdf: Default"),
        ("panda_link5", "panda_link7", "srdf: "),
    ] {
        want.push((a.into(), b.into(), r.into()));
    }
    assert_eq!(got, want);
    assert_eq!(robot.excluded_pairs()[10].reason, ExclusionReason::Srdf("Never".into()));

    std::fs::write(&srdf, r#"<robot name="p"><disable_collisions link1="panda_link0" link2="gripper_base"/></robot>"#)
        .unwrap();
    let e = Robot::from_urdf_with(UrdfSource::Xml(PANDA_URDF), &options).unwrap_err();
    assert!(matches!(&e, ModelError::UnknownSrdfLink { link, line: 1, .. } if link == "gripper_base"), "{e:?}");
    assert!(e.to_string().contains("panda.srdf"), "{e}");
    for (text, words) in [
        ("<robot><disable_collisions link1=\"panda_link0\"", "not well-formed"),
        ("<robot><disable_collisions link1=\"panda_link0\"/></robot>", "has no `link2`"),
        ("<group/>", "not <robot>"),
    ] {
        std::fs::write(&srdf, text).unwrap();
        let e = Robot::from_urdf_with(UrdfSource::Xml(PANDA_URDF), &options).unwrap_err();
        assert!(matches!(e, ModelError::MalformedSrdf { .. }) && e.to_string().contains(words), "{e}");
        assert!(e.to_string().contains("panda.srdf"), "{e}");
    }
}

/// A one-link arm whose moving link has the `<collision>` given.
fn one_link(collision: &str) -> String {
    format!(
        r#"<robot name="one"><link name="base"/><link name="arm"><collision><origin xyz="0.1 0 0.2" rpy="0 0.5 0"/><geometry>{collision}</geometry></collision></link>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>"#
    )
}

fn load_one(dir: &Path, collision: &str, mode: CollisionMode) -> Result<Robot, ModelError> {
    let path = dir.join("one.urdf");
    std::fs::write(&path, one_link(collision)).unwrap();
    Robot::from_urdf_with(UrdfSource::File(&path), &UrdfOptions { collision: mode, ..UrdfOptions::new("arm") })
}

const TETRAHEDRON: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

#[test]
fn mesh_scale_and_origin_are_applied_before_the_hull_and_the_capsule() {
    let dir = scratch("scale");
    std::fs::create_dir_all(dir.join("m")).unwrap();
    std::fs::write(dir.join("m/t.obj"), TETRAHEDRON).unwrap();
    let mesh = r#"<mesh filename="m/t.obj" scale="0.1 0.2 0.3"/>"#;
    let origin = tf([0.1, 0.0, 0.2], [0.0, 0.5, 0.0]);
    let corners: Vec<Point3<f64>> = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]]
        .iter()
        .map(|c| origin * Point3::from(*c))
        .collect();
    let hulls = load_one(&dir, mesh, CollisionMode::Hulls).unwrap();
    let BodyShape::ConvexHull(h) = &hulls.bodies()[0].shapes[0] else { panic!() };
    let pose = IsometryMatrix3::from_parts(h.pose.translation, h.pose.rotation.to_rotation_matrix());
    let mut placed: Vec<Point3<f64>> = h.points.iter().map(|p| pose * p).collect();
    placed.sort_by(|a, b| a.coords.norm().total_cmp(&b.coords.norm()));
    let mut want = corners.clone();
    want.sort_by(|a, b| a.coords.norm().total_cmp(&b.coords.norm()));
    for (p, w) in placed.iter().zip(&want) {
        assert!((p - w).norm() < 1e-12, "{p} {w}");
    }
    let capsules = load_one(&dir, mesh, CollisionMode::Capsules).unwrap();
    let BodyShape::Capsule(c) = &capsules.bodies()[0].shapes[0] else { panic!() };
    assert!(corners.iter().all(|p| distance_to_segment(&c.a, &c.b, p) <= c.radius + 1e-9));
    let fit = &capsules.capsule_fits()[0];
    assert!((fit.hull_volume - 0.1 * 0.2 * 0.3 / 6.0).abs() < 1e-15, "{fit:?}");
    // Primitives: a box stays a box with hulls, and its capsule holds its corners.
    let boxed = load_one(&dir, r#"<box size="0.4 0.1 0.2"/>"#, CollisionMode::Hulls).unwrap();
    let BodyShape::Box(b) = &boxed.bodies()[0].shapes[0] else { panic!() };
    assert_eq!(b.half_extents, Vector3::new(0.2, 0.05, 0.1));
    let cylinder = load_one(&dir, r#"<cylinder radius="0.05" length="0.4"/>"#, CollisionMode::Capsules).unwrap();
    let BodyShape::Capsule(c) = &cylinder.bodies()[0].shapes[0] else { panic!() };
    assert!((c.radius - 0.05).abs() < 1e-12 && ((c.b - c.a).norm() - 0.4).abs() < 1e-12, "{c:?}");
    let sphere = load_one(&dir, r#"<sphere radius="0.05"/>"#, CollisionMode::Capsules).unwrap();
    assert_eq!(sphere.bodies()[0].shapes[0], BodyShape::Sphere(Sphere::new([0.1, 0.0, 0.2], 0.05)));
}

#[test]
fn bad_meshes_name_the_file_the_link_and_the_element() {
    let dir = scratch("bad");
    std::fs::write(dir.join("garbage.stl"), b"solid x\nfacet nonsense\n").unwrap();
    std::fs::write(dir.join("empty.obj"), "v 0 0 0\nv 1 0 0\n").unwrap();
    std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n").unwrap();
    std::fs::write(dir.join("t.obj"), TETRAHEDRON).unwrap();
    let cases = [
        (r#"<mesh filename="garbage.stl"/>"#, "collision 0 mesh `garbage.stl`", "cannot read"),
        (r#"<mesh filename="empty.obj"/>"#, "collision 0 mesh `empty.obj`", "holds no triangle"),
        (r#"<mesh filename="flat.obj"/>"#, "collision 0 mesh `flat.obj`", "bound no volume"),
        (r#"<mesh filename="t.obj" scale="1 0 1"/>"#, "collision 0 scale", "component 0"),
        (r#"<mesh filename="t.obj" scale="1 1 -2"/>"#, "collision 0 scale", "component -2"),
        (r#"<mesh filename="t.dae"/>"#, "collision 0 mesh `t.dae`", "neither an .stl nor an .obj"),
        (r#"<box size="0.1 0 0.1"/>"#, "collision 0 box size", "> 0"),
    ];
    for (collision, field, words) in cases {
        let e = load_one(&dir, collision, CollisionMode::Hulls).unwrap_err();
        let ModelError::LinkGeometry { file, link, field: f, reason } = &e else { panic!("{collision}: {e:?}") };
        assert!(file.ends_with("one.urdf"), "{e}");
        assert_eq!((link.as_str(), f.as_str()), ("arm", field), "{e}");
        assert!(reason.contains(words), "{collision}: {e}");
    }
    // Not found: every candidate is named.
    let path = dir.join("one.urdf");
    std::fs::write(&path, one_link(r#"<mesh filename="package://arm_pkg/meshes/x.stl"/>"#)).unwrap();
    let options = UrdfOptions {
        collision: CollisionMode::Hulls,
        package_dirs: vec![PathBuf::from("/nowhere")],
        ..UrdfOptions::new("arm")
    };
    let e = Robot::from_urdf_with(UrdfSource::File(&path), &options).unwrap_err().to_string();
    for tried in ["/nowhere/arm_pkg/meshes/x.stl", "/nowhere/meshes/x.stl", "arm_pkg/meshes/x.stl"] {
        assert!(e.contains(tried), "{e}");
    }
    assert!(e.contains(&dir.join("meshes/x.stl").display().to_string()), "{e}");
    // Segments never read the meshes.
    assert!(Robot::from_urdf_file(&path, None, "arm").is_ok());
}

#[test]
fn user_bodies_replace_the_urdfs_and_unknown_links_are_named() {
    let robot = Robot::panda(CollisionMode::Hulls);
    let mut bodies = BTreeMap::new();
    bodies.insert("panda_link3".to_string(), vec![BodyShape::Sphere(Sphere::new([0.0, 0.0, 0.1], 0.08))]);
    bodies.insert("panda_link0".to_string(), vec![BodyShape::Sphere(Sphere::new([0.0, 0.0, 0.05], 0.1))]);
    let user = robot.clone().with_link_bodies(bodies.clone()).unwrap();
    assert_eq!(user.collision_geometry(), CollisionGeometry::User);
    assert_eq!((user.bodies().len(), user.fixed_bodies().len()), (1, 1));
    assert_eq!(user.bodies()[0].carried_by, 3);
    assert!((user.bodies()[0].reach - 0.18).abs() < 1e-12);
    let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.7];
    let placed = user.link_bodies(&q).unwrap();
    let mut data = KinematicsData::new(&user);
    forward_kinematics(&user, &mut data, &q);
    let Shape::Sphere(s) = &placed[1].1[0] else { panic!() };
    assert!((s.center - data.moving_frames[2] * Point3::new(0.0, 0.0, 0.1)).norm() < 1e-15);

    bodies.insert("panda_leftfinger".to_string(), vec![]);
    let e = robot.clone().with_link_bodies(bodies).unwrap_err();
    let ModelError::UnknownBodyLink { link, available } = &e else { panic!("{e:?}") };
    assert_eq!(link, "panda_leftfinger");
    assert!(available.contains("panda_hand") && available.contains("panda_link0"), "{e}");
    let bad = BTreeMap::from([("panda_hand".to_string(), vec![BodyShape::Sphere(Sphere::new([0.0; 3], -1.0))])]);
    let e = robot.with_link_bodies(bad).unwrap_err();
    assert!(
        matches!(&e, ModelError::InvalidBodyShape { link, index: 0, field, .. } if link == "panda_hand" && field == "radius"),
        "{e:?}"
    );
}

#[test]
fn with_limits_sets_each_field_validates_it_and_survives_bytes() {
    let robot = Robot::panda(CollisionMode::Capsules);
    let limits = JointLimits {
        lower: Some(vec![-1.0; 7]),
        upper: None,
        velocity: Some(vec![1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0]),
        acceleration: Some(vec![10.0, 7.5, 10.0, 12.5, 15.0, 20.0, f64::INFINITY]),
    };
    let limited = robot.clone().with_limits(&limits).unwrap();
    assert_eq!(limited.lower().collect::<Vec<_>>(), vec![-1.0; 7]);
    assert_eq!(limited.upper().collect::<Vec<_>>(), robot.upper().collect::<Vec<_>>());
    assert_eq!(limited.velocity_limits().collect::<Vec<_>>(), limits.velocity.clone().unwrap());
    assert_eq!(limited.acceleration_limits().collect::<Vec<_>>(), limits.acceleration.clone().unwrap());
    assert!(robot.acceleration_limits().all(|a| a == f64::INFINITY));
    let back = Robot::from_bytes(&limited.to_bytes()).unwrap();
    assert_eq!(back, limited);
    assert_eq!(back.capsule_fits(), robot.capsule_fits());

    let bad = |l: JointLimits| robot.clone().with_limits(&l).unwrap_err();
    let e = bad(JointLimits { upper: Some(vec![-3.0; 7]), ..Default::default() });
    assert!(
        matches!(&e, ModelError::InvalidJointLimit { joint, field: "upper", .. } if joint == "panda_joint1"),
        "{e:?}"
    );
    let e = bad(JointLimits { acceleration: Some(vec![1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0]), ..Default::default() });
    assert!(
        matches!(&e, ModelError::InvalidJointLimit { joint, field: "acceleration", .. } if joint == "panda_joint3"),
        "{e:?}"
    );
    let e = bad(JointLimits { velocity: Some(vec![f64::NAN; 7]), ..Default::default() });
    assert!(matches!(&e, ModelError::InvalidJointLimit { field: "velocity", .. }), "{e:?}");
    let e = bad(JointLimits { lower: Some(vec![f64::NEG_INFINITY; 7]), ..Default::default() });
    assert!(matches!(&e, ModelError::InvalidJointLimit { field: "lower", .. }), "{e}");
    let e = bad(JointLimits { lower: Some(vec![0.0; 6]), ..Default::default() });
    assert_eq!(e, ModelError::LimitsSize { field: "lower", got: 6, expected: 7 });
    // A continuous joint gets a range.
    let ur5 = Robot::from_urdf_file(data("ur5_like.urdf"), None, "tool0").unwrap();
    let ranged =
        ur5.with_limits(&JointLimits { lower: Some(vec![-3.0; 6]), upper: Some(vec![3.0; 6]), ..Default::default() });
    assert!(ranged.unwrap().upper().all(|u| u == 3.0));
}

#[test]
fn robots_with_bodies_round_trip_through_bytes() {
    for robot in [Robot::panda(CollisionMode::Hulls), Robot::pa10(), Robot::panda(CollisionMode::Segments)] {
        assert_eq!(Robot::from_bytes(&robot.to_bytes()).unwrap(), robot);
    }
}

#[test]
fn the_iiwa_loads_with_a_hull_per_link_from_its_stl_meshes() {
    let options = UrdfOptions { collision: CollisionMode::Hulls, ..UrdfOptions::new("lbr_iiwa_link_7") };
    let robot = Robot::from_urdf_with(UrdfSource::File(&data("iiwa/model.urdf")), &options).unwrap();
    assert_eq!(robot.dof(), 7);
    assert_eq!((robot.fixed_bodies().len(), robot.bodies().len()), (1, 7));
    for (k, body) in robot.fixed_bodies().iter().chain(robot.bodies()).enumerate() {
        assert_eq!(body.link, format!("lbr_iiwa_link_{k}"));
        let BodyShape::ConvexHull(h) = &body.shapes[0] else { panic!() };
        let mesh = vertices(&format!("iiwa/meshes/link_{k}.stl"));
        assert!(outside_hull(&h.points, &mesh) <= 1e-9, "{}", body.link);
    }
    let capsules = Robot::from_urdf_with(
        UrdfSource::File(&data("iiwa/model.urdf")),
        &UrdfOptions { collision: CollisionMode::Capsules, ..options },
    )
    .unwrap();
    for fit in capsules.capsule_fits() {
        println!("{:16} capsule/hull volume {:.3}", fit.link, fit.ratio());
        assert!(fit.ratio() >= 1.0 && fit.ratio() < 2.5, "{fit:?}");
    }
}

#[test]
fn built_in_chains_name_their_links_and_exclude_neighbours() {
    let robot = Robot::pa10();
    let names: Vec<&str> = robot.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["base", "link1", "link2", "link3", "link4", "link5", "link6", "link7"]);
    assert_eq!(robot.excluded_pairs().len(), 7);
    assert_eq!(robot.collision_geometry(), CollisionGeometry::Segments);
    let user = robot
        .with_link_bodies(BTreeMap::from([("link3".to_string(), vec![BodyShape::Sphere(Sphere::new([0.0; 3], 0.1))])]))
        .unwrap();
    assert_eq!(user.bodies()[0].carried_by, 3);
}
