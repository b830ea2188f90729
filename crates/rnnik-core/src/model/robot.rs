//! The immutable robot model: a serial chain of movable joints, a tip frame and link segments.

use nalgebra::IsometryMatrix3;

use super::joint::{Joint, JointKind};
use super::links::LinkSegment;
use crate::Real;
use crate::error::{InputError, ModelError};

/// A serial arm: movable joints from the base to the tip, the tip (flange) frame and the link
/// segments checked against obstacles. All positions are in metres, in the base frame.
///
/// Build one with [`Robot::pa10`] or [`Robot::from_urdf_str`]; it never changes while solving, and
/// is shared freely between threads (each thread solves with its own workspace).
///
/// Two fixed transforms place it: [`Robot::with_base`] puts the base in the world (targets and
/// obstacles are then in the world frame) and [`Robot::with_tool`] appends a tool (TCP) frame after
/// the flange (targets and the tip pose then refer to the tool). Both are the identity by default.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "RobotParts", into = "RobotParts")]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) tip: IsometryMatrix3<Real>,
    pub(crate) segments: Vec<LinkSegment>,
    /// The fixed column from the base to the first moving link, if the chain has one.
    pub(crate) base_column: Option<LinkSegment>,
    /// World from base.
    pub(crate) base: IsometryMatrix3<Real>,
    /// Whether `base` is the identity (forward kinematics skips it).
    pub(crate) placed: bool,
    /// Flange to tool.
    pub(crate) tool: IsometryMatrix3<Real>,
    /// Last joint's moving frame to the tool: `tip * tool`, kept for forward kinematics.
    pub(crate) tcp: IsometryMatrix3<Real>,
}

/// The serialised form of a [`Robot`]: its parts, validated again when read back.
#[derive(serde::Serialize, serde::Deserialize)]
struct RobotParts {
    name: String,
    joints: Vec<Joint>,
    tip: IsometryMatrix3<Real>,
    segments: Vec<LinkSegment>,
    base_column: Option<LinkSegment>,
    base: IsometryMatrix3<Real>,
    tool: IsometryMatrix3<Real>,
}

impl From<Robot> for RobotParts {
    fn from(r: Robot) -> Self {
        Self {
            name: r.name,
            joints: r.joints,
            tip: r.tip,
            segments: r.segments,
            base_column: r.base_column,
            base: r.base,
            tool: r.tool,
        }
    }
}

impl TryFrom<RobotParts> for Robot {
    type Error = ModelError;

    fn try_from(p: RobotParts) -> Result<Self, ModelError> {
        let build = || {
            let mut robot =
                Robot::from_parts(p.name, p.joints, p.tip, p.segments)?.with_base(p.base)?.with_tool(p.tool)?;
            if let Some(column) = p.base_column {
                robot.set_base_column(column)?;
            }
            Ok(robot)
        };
        build().map_err(crate::format::refuse)
    }
}

/// Largest absolute translation (m) of the base and tool transforms, on each axis: the
/// coordinate bound obstacles keep (`collision::MAX_COORDINATE`; the model sits below the
/// collision layer, so it holds its own copy, pinned equal by a test).
pub const MAX_PLACEMENT: Real = 1e6;

/// Checks that `t` is a finite rigid transform (a proper rotation and a translation); `what`
/// names it in the error.
fn check_rigid(what: &str, t: &IsometryMatrix3<Real>) -> Result<(), ModelError> {
    let finite = t.translation.vector.iter().chain(t.rotation.matrix().iter()).all(|v| v.is_finite());
    let deviation = (t.rotation.matrix().transpose() * t.rotation.matrix() - nalgebra::Matrix3::identity()).abs().max();
    if !finite || deviation > crate::math::ROTATION_TOL || t.rotation.matrix().determinant() < 0.0 {
        return Err(ModelError::InvalidGeometry {
            joint: what.to_string(),
            field: "origin",
            reason: "it must be a finite rigid transform (a proper rotation and a translation)".into(),
        });
    }
    Ok(())
}

/// [`check_rigid`], and a translation within [`MAX_PLACEMENT`] on every axis, so no position the robot reports is so large that
/// the tolerances (1e-9 m) fall below its rounding.
fn check_placement(what: &str, t: &IsometryMatrix3<Real>) -> Result<(), ModelError> {
    check_rigid(what, t)?;
    let far = t.translation.vector.iter().zip(["x", "y", "z"]).find(|(v, _)| v.abs() > MAX_PLACEMENT);
    if let Some((value, axis)) = far {
        return Err(ModelError::InvalidGeometry {
            joint: what.to_string(),
            field: "translation",
            reason: format!("its {axis} = {value:e} m is beyond +-{MAX_PLACEMENT:e} m"),
        });
    }
    Ok(())
}

/// Checks a link radius: finite, >= 0 and at most [`MAX_PLACEMENT`] (the size bound of
/// obstacles), so no clearance computed from it overflows.
fn check_radius(segment: &str, radius: Real) -> Result<(), ModelError> {
    if !(radius.is_finite() && (0.0..=MAX_PLACEMENT).contains(&radius)) {
        return Err(ModelError::InvalidLinkRadius { segment: segment.to_string(), radius });
    }
    Ok(())
}

/// Checks a joint's frame as decoding could break it: a rigid origin within [`MAX_PLACEMENT`]
/// and a unit axis (the constructors normalise it; serde takes it as stored). A chain of such
/// joints keeps every point it carries, prismatic travel aside, within `(dof + 1)` times the
/// bound, far from overflow.
fn check_joint_frame(joint: &Joint) -> Result<(), ModelError> {
    check_placement(&joint.name, &joint.origin)?;
    if (joint.axis.norm() - 1.0).abs() > crate::math::ROTATION_TOL {
        return Err(ModelError::InvalidGeometry {
            joint: joint.name.clone(),
            field: "axis",
            reason: format!("it must be a unit vector, its length is {}", joint.axis.norm()),
        });
    }
    Ok(())
}

impl Robot {
    /// Builds a robot from its joints and the tip transform (from the last joint's moving frame to
    /// the tip frame). `point_names` labels the joint origins and the tip (`joints.len() + 1`
    /// names) for the derived link segments.
    pub fn from_chain(
        name: impl Into<String>,
        joints: Vec<Joint>,
        tip: IsometryMatrix3<Real>,
        point_names: &[String],
    ) -> Result<Self, ModelError> {
        let name = name.into();
        if joints.is_empty() {
            return Err(ModelError::NoJoints { base: name.clone(), tip: "tip".into() });
        }
        for joint in &joints {
            joint.validate()?;
            check_joint_frame(joint)?;
        }
        check_placement("tip", &tip)?;
        let fallback: Vec<String>;
        let names = if point_names.len() == joints.len() + 1 {
            point_names
        } else {
            fallback = joints.iter().map(|j| j.name.clone()).chain(std::iter::once("tip".to_string())).collect();
            &fallback
        };
        let identity = IsometryMatrix3::identity();
        let mut robot = Self {
            name,
            joints,
            tip,
            segments: Vec::new(),
            base_column: None,
            base: identity,
            placed: false,
            tool: identity,
            tcp: tip,
        };
        // The chain is complete without its segments, and they are derived from its kinematics.
        (robot.segments, robot.base_column) = crate::kinematics::derive_segments(&robot, names);
        Ok(robot)
    }

    /// Rebuilds a robot from the parts a [`Robot`] reports (joints, tip, segments), e.g. after
    /// serialising it. The segments must refer to points the chain has.
    pub fn from_parts(
        name: impl Into<String>,
        joints: Vec<Joint>,
        tip: IsometryMatrix3<Real>,
        segments: Vec<LinkSegment>,
    ) -> Result<Self, ModelError> {
        let mut robot = Self::from_chain(name, joints, tip, &[])?;
        let dof = robot.dof();
        for segment in &segments {
            let finite = segment.start.offset.iter().chain(segment.end.offset.iter()).all(|v| v.abs() <= MAX_PLACEMENT);
            if segment.start.carried_by > dof || segment.end.carried_by > dof || !finite {
                return Err(ModelError::InvalidGeometry {
                    joint: segment.name.clone(),
                    field: "origin",
                    reason: format!(
                        "link segment endpoints must be finite, within +-{MAX_PLACEMENT:e} m, and carried by at most {dof} joints"
                    ),
                });
            }
            check_radius(&segment.name, segment.radius)?;
        }
        robot.segments = segments;
        Ok(robot)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Transform from the last joint's moving frame to the tip (flange) frame.
    pub fn tip(&self) -> &IsometryMatrix3<Real> {
        &self.tip
    }

    /// The chain's length from joint `first` on: the norms of the joint origins' offsets from
    /// joint `first` to the last and of the flange's, plus each prismatic joint's largest travel
    /// among them. It bounds the distance from the frame joint `first` is mounted in (the base
    /// frame's origin for 0, joint `first - 1`'s moving frame's origin otherwise) to every link
    /// point and the flange, at every configuration; link radii and the tool are not included.
    /// `first >= dof()` gives the flange offset alone.
    pub fn chain_length_from(&self, first: usize) -> Real {
        let mut length = self.tip.translation.vector.norm();
        for joint in self.joints.get(first..).unwrap_or_default() {
            length += joint.origin.translation.vector.norm();
            if joint.kind == JointKind::Prismatic {
                length += joint.lower.abs().max(joint.upper.abs());
            }
        }
        length
    }

    /// The tool (TCP) transform after the flange (identity unless set with [`Robot::with_tool`]).
    pub fn tool(&self) -> &IsometryMatrix3<Real> {
        &self.tool
    }

    /// Where the base stands in the world (identity unless set with [`Robot::with_base`]).
    pub fn base(&self) -> &IsometryMatrix3<Real> {
        &self.base
    }

    /// This robot with the tool frame `flange_to_tool` after the flange: forward kinematics, the
    /// Jacobian's reference point and every target then refer to the tool frame. Replaces any
    /// earlier tool. The link segments do not change (the tool is not checked for clearance).
    ///
    /// # Errors
    /// [`ModelError::InvalidGeometry`] when the transform is not finite or not rigid (field
    /// `origin`), or its translation is beyond [`MAX_PLACEMENT`] (1e6 m) on an axis (field
    /// `translation`).
    pub fn with_tool(mut self, flange_to_tool: IsometryMatrix3<Real>) -> Result<Self, ModelError> {
        check_placement("tool", &flange_to_tool)?;
        self.tool = flange_to_tool;
        self.tcp = self.tip * flange_to_tool;
        Ok(self)
    }

    /// This robot with its base placed at `world_to_base` in the world: every position and pose
    /// it reports, and every target and obstacle it is given, is then in the world frame.
    /// Replaces any earlier placement.
    ///
    /// # Errors
    /// [`ModelError::InvalidGeometry`] when the transform is not finite or not rigid (field
    /// `origin`), or its translation is beyond [`MAX_PLACEMENT`] (1e6 m) on an axis (field
    /// `translation`).
    pub fn with_base(mut self, world_to_base: IsometryMatrix3<Real>) -> Result<Self, ModelError> {
        check_placement("base", &world_to_base)?;
        self.base = world_to_base;
        self.placed = world_to_base != IsometryMatrix3::identity();
        Ok(self)
    }

    /// Joint names, base to tip.
    pub fn joint_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Lower position limits (rad or m).
    pub fn lower(&self) -> impl ExactSizeIterator<Item = Real> + '_ {
        self.joints.iter().map(|j| j.lower)
    }

    /// Upper position limits (rad or m).
    pub fn upper(&self) -> impl ExactSizeIterator<Item = Real> + '_ {
        self.joints.iter().map(|j| j.upper)
    }

    /// Speed limits (rad/s or m/s).
    pub fn velocity_limits(&self) -> impl ExactSizeIterator<Item = Real> + '_ {
        self.joints.iter().map(|j| j.velocity)
    }

    /// The link segments kept clear of obstacles, base to tip.
    pub fn segments(&self) -> &[LinkSegment] {
        &self.segments
    }

    /// The fixed column from the base to the first moving link (named `base`), if the chain has
    /// one: it never moves, so it takes part in self-collision only.
    pub fn base_column(&self) -> Option<&LinkSegment> {
        self.base_column.as_ref()
    }

    /// Replaces the base column (when rebuilding a robot from its parts).
    ///
    /// # Errors
    /// [`ModelError::InvalidGeometry`] when its points move with a joint or are not finite, or
    /// [`ModelError::InvalidLinkRadius`].
    pub fn set_base_column(&mut self, column: LinkSegment) -> Result<(), ModelError> {
        let finite = column.start.offset.iter().chain(column.end.offset.iter()).all(|v| v.abs() <= MAX_PLACEMENT);
        if column.start.carried_by != 0 || column.end.carried_by > self.dof() || !finite {
            return Err(ModelError::InvalidGeometry {
                joint: column.name.clone(),
                field: "origin",
                reason: format!(
                    "the base column must start on the base and have finite points within +-{MAX_PLACEMENT:e} m"
                ),
            });
        }
        check_radius(&column.name, column.radius)?;
        self.base_column = Some(column);
        Ok(())
    }

    /// Renames the link segments (for built-in models whose links have familiar names).
    pub(crate) fn rename_segments(&mut self, names: &[&str]) {
        for (segment, name) in self.segments.iter_mut().zip(names) {
            segment.name = (*name).to_string();
        }
    }

    /// Sets the capsule radius (m) of every link segment.
    pub fn set_link_radius(&mut self, radius: Real) -> Result<(), ModelError> {
        for i in 0..self.segments.len() {
            self.set_segment_radius_at(i, radius)?;
        }
        Ok(())
    }

    /// Sets the capsule radius (m) of the named link segment (`base` names the base column).
    pub fn set_segment_radius(&mut self, name: &str, radius: Real) -> Result<(), ModelError> {
        if let Some(column) = self.base_column.as_mut().filter(|c| c.name == name) {
            check_radius(&column.name, radius)?;
            column.radius = radius;
            return Ok(());
        }
        match self.segments.iter().position(|s| s.name == name) {
            Some(i) => self.set_segment_radius_at(i, radius),
            None => Err(ModelError::UnknownSegment { name: name.to_string(), available: self.link_name_list() }),
        }
    }

    /// Every link name, comma separated (for messages): the segments, then `base` if present.
    pub(crate) fn link_name_list(&self) -> String {
        self.segments.iter().chain(self.base_column.iter()).map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
    }

    fn set_segment_radius_at(&mut self, i: usize, radius: Real) -> Result<(), ModelError> {
        let segment = &mut self.segments[i];
        check_radius(&segment.name, radius)?;
        segment.radius = radius;
        Ok(())
    }

    /// Encodes the robot in rnnik's format ([`crate::format`]).
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::format::to_bytes("robot", self)
    }

    /// Decodes a robot encoded by [`Robot::to_bytes`], validating it again.
    ///
    /// # Errors
    /// [`InputError::Format`] when the bytes are not an encoded robot or it is invalid.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, InputError> {
        crate::format::from_bytes("robot", bytes)
    }

    /// Checks a configuration: length `dof`, finite, inside the position limits.
    pub fn check_configuration(&self, name: &'static str, q: &[Real]) -> Result<(), InputError> {
        crate::error::check_finite(name, q, self.dof())?;
        for (index, (joint, &value)) in self.joints.iter().zip(q).enumerate() {
            if value < joint.lower || value > joint.upper {
                return Err(InputError::OutsideLimits {
                    name,
                    row: None,
                    index,
                    joint: joint.name.clone(),
                    value,
                    lower: joint.lower,
                    upper: joint.upper,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{IsometryMatrix3, Translation3};

    use super::*;

    #[test]
    fn the_placement_bound_is_the_obstacles_coordinate_bound() {
        assert_eq!(MAX_PLACEMENT, crate::collision::MAX_COORDINATE);
    }

    #[test]
    fn base_and_tool_translations_beyond_the_bound_are_refused_naming_the_field() {
        let far = |x: Real| IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, x), Default::default());
        for (what, result) in [
            ("base", Robot::pa10().with_base(far(1e12))),
            ("tool", Robot::pa10().with_tool(far(-1e7))),
            ("base", Robot::pa10().with_base(far(1e300))),
        ] {
            match result {
                Err(ModelError::InvalidGeometry { joint, field: "translation", reason }) => {
                    assert_eq!(joint, what);
                    assert!(reason.contains("z = ") && reason.contains("1e6"), "{reason}");
                }
                other => panic!("{what}: {other:?}"),
            }
        }
        // At the bound itself both are accepted.
        assert!(Robot::pa10().with_base(far(1e6)).and_then(|r| r.with_tool(far(-1e6))).is_ok());
    }
}
