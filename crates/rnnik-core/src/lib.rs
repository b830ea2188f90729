#![doc = include_str!("../../../README.md")]

pub mod error;
pub mod kinematics;
pub mod model;

/// The scalar type used throughout (metres, radians, seconds).
pub type Real = f64;

pub use error::{Error, InputError, ModelError, Result, SettingsError};
pub use model::{Joint, JointKind, LinkPoint, LinkSegment, Robot};
