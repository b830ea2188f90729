#![doc = include_str!("../../../README.md")]

pub mod cancel;
pub mod collision;
pub mod error;
pub mod format;
pub mod integrate;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod network;
pub mod problem;
pub mod scenarios;
pub mod timing;
pub mod tracking;

pub use math::Real;

pub use cancel::CancelToken;
pub use collision::{Capsule, ConvexHull, Cuboid, Cylinder, HalfSpace, Obstacle, Scene, Shape, Sphere, TriMesh};
pub use error::{AllocationError, Error, InputError, ModelError, Result, SettingsError, TimingError};
pub use integrate::{IntegratorKind, IntegratorSettings, Statistics, StopReason};
pub use model::{
    BodyShape, CollisionGeometry, CollisionMode, Joint, JointKind, JointLimits, LinkBody, LinkPoint, LinkSegment,
    Robot, UrdfOptions, UrdfSource,
};
pub use problem::{Limit, OrientationWeights, Pair, Target, Task};
pub use scenarios::{Scenario, paper_circle, paper_circle_pose, paper_rectangle};
pub use tracking::{
    Diagnostics, Plan, PlanReport, PlanSettings, Solution, Solver, SolverSettings, Status, SweptReport, SweptStatus,
    Trajectory, Workspace,
};

/// nalgebra, re-exported so users name the same `Point3` and `DVector` types rnnik uses.
pub use nalgebra;
