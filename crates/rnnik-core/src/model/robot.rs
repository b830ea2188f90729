//! The immutable robot model: a serial chain of movable joints, a tip frame and link segments.

use nalgebra::IsometryMatrix3;

use std::collections::BTreeMap;

use super::bodies::{BodyShape, CapsuleFit, CollisionGeometry, ExcludedPair, ExclusionReason, LinkBody, LinkFrame};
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
    /// Every link on the chain, base first, with its frame.
    pub(crate) links: Vec<LinkFrame>,
    /// Bodies of the links some joint moves, base to tip.
    pub(crate) bodies: Vec<LinkBody>,
    /// Bodies of the links no joint moves (placed in the base frame).
    pub(crate) fixed_bodies: Vec<LinkBody>,
    /// Where the bodies came from.
    pub(crate) geometry: CollisionGeometry,
    /// Link pairs excluded from self-collision, with the reason.
    pub(crate) excluded: Vec<ExcludedPair>,
    /// How well each fitted capsule fits (empty unless the bodies are fitted capsules).
    pub(crate) capsule_fits: Vec<CapsuleFit>,
}

/// New limits for some of a robot's joints ([`Robot::with_limits`]): each given field holds one
/// value per joint, base to tip; a field left `None` keeps the robot's values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointLimits {
    /// Lower position limits (rad or m), finite.
    pub lower: Option<Vec<Real>>,
    /// Upper position limits (rad or m), finite, each > its lower limit.
    pub upper: Option<Vec<Real>>,
    /// Speed limits (rad/s or m/s), > 0 (`inf` for none).
    pub velocity: Option<Vec<Real>>,
    /// Acceleration limits (rad/s^2 or m/s^2), > 0 (`inf` for none).
    pub acceleration: Option<Vec<Real>>,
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
    links: Vec<LinkFrame>,
    bodies: Vec<LinkBody>,
    geometry: CollisionGeometry,
    excluded: Vec<ExcludedPair>,
    capsule_fits: Vec<CapsuleFit>,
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
            links: r.links,
            bodies: r.fixed_bodies.into_iter().chain(r.bodies).collect(),
            geometry: r.geometry,
            excluded: r.excluded,
            capsule_fits: r.capsule_fits,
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
            robot.set_links(p.links)?;
            let bodies = p.bodies.into_iter().map(|b| (b.link, b.shapes)).collect();
            robot.set_bodies(bodies, p.geometry)?;
            robot.set_excluded(p.excluded)?;
            robot.capsule_fits = p.capsule_fits;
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
            links: Vec::new(),
            bodies: Vec::new(),
            fixed_bodies: Vec::new(),
            geometry: CollisionGeometry::Segments,
            excluded: Vec::new(),
            capsule_fits: Vec::new(),
        };
        // Without link names of its own, the chain's links are the base and each joint's moving
        // frame, and the links a joint joins are adjacent.
        let count = robot.joints.len();
        robot.links = (0..=count)
            .map(|k| LinkFrame {
                name: if k == 0 { "base".to_string() } else { format!("link{k}") },
                carried_by: k,
                offset: identity,
            })
            .collect();
        robot.excluded = robot
            .links
            .windows(2)
            .map(|w| ExcludedPair { a: w[0].name.clone(), b: w[1].name.clone(), reason: ExclusionReason::Adjacent })
            .collect();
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

/// The link geometry: link frames, bodies, self-collision exclusions, limits.
impl Robot {
    /// Every link on the chain, base first, with the frame it is fixed to.
    pub fn links(&self) -> &[LinkFrame] {
        &self.links
    }

    /// The bodies of the links some joint moves, base to tip (empty with
    /// [`CollisionGeometry::Segments`]).
    pub fn bodies(&self) -> &[LinkBody] {
        &self.bodies
    }

    /// The bodies of the links no joint moves (the base link, links before the first free
    /// joint, links on locked joints before it), each with `carried_by == 0` and its offset from
    /// the base frame: they never move.
    pub fn fixed_bodies(&self) -> &[LinkBody] {
        &self.fixed_bodies
    }

    /// Which source the bodies came from.
    pub fn collision_geometry(&self) -> CollisionGeometry {
        self.geometry
    }

    /// The link pairs excluded from self-collision, each with its reason: links a joint joins
    /// (`adjacent`), then pairs an SRDF's `<disable_collisions>` names (`srdf: <reason>`).
    pub fn excluded_pairs(&self) -> &[ExcludedPair] {
        &self.excluded
    }

    /// For bodies fitted as capsules ([`CollisionGeometry::Capsules`]), how each capsule fits
    /// its `<collision>` element; empty otherwise.
    pub fn capsule_fits(&self) -> &[CapsuleFit] {
        &self.capsule_fits
    }

    /// Acceleration limits (rad/s^2 or m/s^2, `inf` for none).
    pub fn acceleration_limits(&self) -> impl ExactSizeIterator<Item = Real> + '_ {
        self.joints.iter().map(|j| j.acceleration)
    }

    /// This robot with `bodies` as its link bodies (link name -> shapes in that link's frame),
    /// replacing every body it had: links not named get none. The geometry becomes
    /// [`CollisionGeometry::User`] and the capsule fits are cleared.
    ///
    /// # Errors
    /// [`ModelError::UnknownBodyLink`] for a link not on the chain (listing the links), or
    /// [`ModelError::InvalidBodyShape`] for a shape with an invalid field.
    pub fn with_link_bodies(mut self, bodies: BTreeMap<String, Vec<BodyShape>>) -> Result<Self, ModelError> {
        self.set_bodies(bodies.into_iter().collect(), CollisionGeometry::User)?;
        self.capsule_fits.clear();
        Ok(self)
    }

    /// This robot with some of its joint limits replaced (see [`JointLimits`]). A continuous
    /// joint may be given a finite range this way.
    ///
    /// # Errors
    /// [`ModelError::LimitsSize`] for an array whose length is not `dof`, and
    /// [`ModelError::InvalidJointLimit`] naming the joint and field for a non-finite position
    /// limit, a lower limit not below the upper one, or a speed or acceleration not > 0.
    pub fn with_limits(mut self, limits: &JointLimits) -> Result<Self, ModelError> {
        let dof = self.dof();
        let fields = [
            ("lower", &limits.lower),
            ("upper", &limits.upper),
            ("velocity", &limits.velocity),
            ("acceleration", &limits.acceleration),
        ];
        for (field, values) in fields {
            if let Some(values) = values.as_ref().filter(|v| v.len() != dof) {
                return Err(ModelError::LimitsSize { field, got: values.len(), expected: dof });
            }
        }
        for (i, joint) in self.joints.iter_mut().enumerate() {
            let pick = |v: &Option<Vec<Real>>, current: Real| v.as_ref().map_or(current, |v| v[i]);
            let lower = pick(&limits.lower, joint.lower);
            let upper = pick(&limits.upper, joint.upper);
            let velocity = pick(&limits.velocity, joint.velocity);
            let acceleration = pick(&limits.acceleration, joint.acceleration);
            let invalid = |field, value, requirement| ModelError::InvalidJointLimit {
                joint: joint.name.clone(),
                field,
                value,
                requirement,
            };
            for (field, value, given) in [("lower", lower, &limits.lower), ("upper", upper, &limits.upper)] {
                if given.is_some() && !value.is_finite() {
                    return Err(invalid(field, value, "must be finite"));
                }
            }
            if (limits.lower.is_some() || limits.upper.is_some())
                && (lower.is_nan() || upper.is_nan() || lower >= upper)
            {
                let field = if limits.lower.is_some() { "lower" } else { "upper" };
                let value = if limits.lower.is_some() { lower } else { upper };
                return Err(invalid(field, value, "must be below the upper limit"));
            }
            if velocity.is_nan() || velocity <= 0.0 {
                return Err(invalid("velocity", velocity, "must be > 0 (inf for no limit)"));
            }
            if acceleration.is_nan() || acceleration <= 0.0 {
                return Err(invalid("acceleration", acceleration, "must be > 0 (inf for no limit)"));
            }
            (joint.lower, joint.upper, joint.velocity, joint.acceleration) = (lower, upper, velocity, acceleration);
        }
        Ok(self)
    }

    /// Every body placed in the world frame at configuration `q`: (link name, its shapes), the
    /// fixed bodies first, then the moving ones base to tip. For drawing and checks; the solver
    /// places shapes from the joint frames it has ([`crate::kinematics::body_frame`]).
    ///
    /// # Errors
    /// [`InputError::SizeMismatch`] or [`InputError::NonFinite`] for a bad `q`.
    pub fn link_bodies(&self, q: &[Real]) -> Result<Vec<(String, Vec<crate::collision::Shape>)>, InputError> {
        crate::error::check_finite("q", q, self.dof())?;
        let mut data = crate::kinematics::KinematicsData::new(self);
        crate::kinematics::forward_kinematics(self, &mut data, q);
        Ok(self
            .fixed_bodies
            .iter()
            .chain(&self.bodies)
            .map(|body| {
                let frame = crate::kinematics::body_frame(&data, body);
                (body.link.clone(), body.shapes.iter().map(|s| s.placed(&frame)).collect())
            })
            .collect())
    }

    /// Every link name, comma separated (for messages).
    fn link_frame_names(&self) -> String {
        self.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
    }

    /// Replaces the link frames (when loading a URDF or rebuilding a robot from its parts).
    pub(crate) fn set_links(&mut self, links: Vec<LinkFrame>) -> Result<(), ModelError> {
        for link in &links {
            if link.carried_by > self.dof() {
                return Err(ModelError::InvalidGeometry {
                    joint: link.name.clone(),
                    field: "origin",
                    reason: format!("the link is carried by {} joints, the chain has {}", link.carried_by, self.dof()),
                });
            }
            check_placement(&link.name, &link.offset)?;
        }
        self.links = links;
        Ok(())
    }

    /// Replaces the bodies by `bodies` (link name -> shapes in its frame), from `geometry`.
    pub(crate) fn set_bodies(
        &mut self,
        bodies: Vec<(String, Vec<BodyShape>)>,
        geometry: CollisionGeometry,
    ) -> Result<(), ModelError> {
        let mut placed = Vec::with_capacity(bodies.len());
        for (link, shapes) in bodies {
            let Some(frame) = self.links.iter().find(|l| l.name == link) else {
                return Err(ModelError::UnknownBodyLink { link, available: self.link_frame_names() });
            };
            for (index, shape) in shapes.iter().enumerate() {
                shape.check().map_err(|p| ModelError::InvalidBodyShape {
                    link: link.clone(),
                    index,
                    kind: shape.kind(),
                    field: p.field,
                    reason: p.reason,
                })?;
            }
            placed.push(LinkBody::new(frame, shapes));
        }
        // Base to tip, in the order of the links.
        let rank = |b: &LinkBody| self.links.iter().position(|l| l.name == b.link);
        placed.sort_by_key(rank);
        let (fixed, moving) = placed.into_iter().partition(|b| b.carried_by == 0);
        (self.fixed_bodies, self.bodies, self.geometry) = (fixed, moving, geometry);
        Ok(())
    }

    /// Replaces the self-collision exclusions, each naming two links of the chain.
    pub(crate) fn set_excluded(&mut self, excluded: Vec<ExcludedPair>) -> Result<(), ModelError> {
        for pair in &excluded {
            for name in [&pair.a, &pair.b] {
                if !self.links.iter().any(|l| &l.name == name) {
                    return Err(ModelError::UnknownBodyLink { link: name.clone(), available: self.link_frame_names() });
                }
            }
        }
        self.excluded = excluded;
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
