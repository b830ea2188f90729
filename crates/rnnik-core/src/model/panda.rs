//! The Franka Emika Panda, shipped with its collision meshes (`data/panda/`).

use super::robot::Robot;
use super::urdf::{CollisionMode, MeshSource, UrdfOptions, load};

/// The shipped URDF of the Franka Emika Panda (`franka_description` as packaged by
/// `pybullet_data`, Apache-2.0; `data/panda/README.md` lists the changes).
pub const PANDA_URDF: &str = include_str!("../../data/panda/panda.urdf");

/// The Panda's tip link: the grasp target, 0.105 m along `panda_hand`'s z, between the
/// fingertips.
pub const PANDA_GRASP_TARGET: &str = "panda_grasptarget";

/// The collision meshes, by the path the URDF gives them (after `package://`).
const PANDA_MESHES: &[(&str, &[u8])] = &[
    ("meshes/collision/link0.obj", include_bytes!("../../data/panda/meshes/collision/link0.obj")),
    ("meshes/collision/link1.obj", include_bytes!("../../data/panda/meshes/collision/link1.obj")),
    ("meshes/collision/link2.obj", include_bytes!("../../data/panda/meshes/collision/link2.obj")),
    ("meshes/collision/link3.obj", include_bytes!("../../data/panda/meshes/collision/link3.obj")),
    ("meshes/collision/link4.obj", include_bytes!("../../data/panda/meshes/collision/link4.obj")),
    ("meshes/collision/link5.obj", include_bytes!("../../data/panda/meshes/collision/link5.obj")),
    ("meshes/collision/link6.obj", include_bytes!("../../data/panda/meshes/collision/link6.obj")),
    ("meshes/collision/link7.obj", include_bytes!("../../data/panda/meshes/collision/link7.obj")),
    ("meshes/collision/hand.obj", include_bytes!("../../data/panda/meshes/collision/hand.obj")),
    ("meshes/collision/finger.obj", include_bytes!("../../data/panda/meshes/collision/finger.obj")),
];

/// The value (m) the finger joints are held at: fully open.
const FINGER_OPENING: f64 = 0.04;

impl Robot {
    /// The Franka Emika Panda: 7 revolute joints from `panda_link0` (the base frame, z up) to
    /// [`PANDA_GRASP_TARGET`]; the grasp target is at (0.088, 0, 0.926) m when every joint is 0
    /// (hand pointing down, the -z of the base). The finger joints are held open at 0.04 m and
    /// their bodies folded into `panda_hand`'s. Bodies from the shipped collision meshes, as
    /// `collision` asks (segments, hulls or capsules); the library carries the files, so this
    /// works from any installation.
    pub fn panda(collision: CollisionMode) -> Robot {
        let mut options = UrdfOptions { collision, ..UrdfOptions::new(PANDA_GRASP_TARGET) };
        for finger in ["panda_finger_joint1", "panda_finger_joint2"] {
            options.locked.insert(finger.to_string(), FINGER_OPENING);
        }
        match load(PANDA_URDF, "panda.urdf", &MeshSource::Embedded(PANDA_MESHES), &options) {
            Ok(robot) => robot,
            // The shipped files are constant and tested; reaching this is a bug in them.
            Err(e) => unreachable!("the shipped Panda URDF is invalid: {e}"),
        }
    }
}
