//! Link bodies: from the URDF's `<collision>` elements (hulls, fitted capsules), from the user,
//! locked joints, SRDF exclusions, joint limits, and the shipped Panda and iiwa.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Rotation3, Translation3, Vector3};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::model::{CapsuleFit, ExclusionReason, PANDA_URDF};
use rnnik::{BodyShape, CollisionGeometry, CollisionMode, JointLimits, ModelError, Robot, Shape, TriMesh, UrdfOptions, UrdfSource};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/rnnik-core/data").join(path)
}

#[test]
fn smoke() {
    let t = std::time::Instant::now();
    let r = Robot::panda(CollisionMode::Capsules);
    println!("capsules {:?}", t.elapsed());
    let t = std::time::Instant::now();
    let h = Robot::panda(CollisionMode::Hulls);
    println!("hulls {:?}", t.elapsed());
    for f in r.capsule_fits() { println!("{} {} {} {:.3}", f.link, f.source_link, f.element, f.ratio()); }
    for b in h.bodies().iter().chain(h.fixed_bodies()) { println!("{} {} {} {:.3}", b.link, b.carried_by, b.shapes.len(), b.reach); }
    println!("{:?}", h.excluded_pairs());
    let mut d = KinematicsData::new(&h);
    forward_kinematics(&h, &mut d, &[0.0; 7]);
    println!("{}", d.tip.translation.vector);
}
