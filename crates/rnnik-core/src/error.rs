//! The error types: one enum per domain, composed into [`Error`].

use crate::Real;

/// Problems in a robot description: the built-in table, a URDF, or a change made to a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The URDF text could not be parsed.
    #[error("malformed URDF: {reason}")]
    MalformedUrdf {
        /// What the parser reported.
        reason: String,
    },
    /// A URDF file could not be read.
    #[error("cannot read URDF file `{}`: {reason}", .path.display())]
    UrdfIo {
        /// The file asked for.
        path: std::path::PathBuf,
        /// What the operating system reported.
        reason: String,
    },
    /// A revolute or prismatic joint on the chain has no `<limit>` element (or an all-zero one, which
    /// URDF readers cannot tell apart from a missing one), so it could not move.
    #[error("joint `{joint}` of type `{kind}` needs a <limit> with lower, upper and velocity")]
    MissingLimits {
        /// The joint's name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A link named as the base or the tip does not exist in the URDF.
    #[error("unknown link `{link}` (the URDF has: {available})")]
    UnknownLink {
        /// The name asked for.
        link: String,
        /// The links the file does have, comma separated.
        available: String,
    },
    /// The tip link is not a descendant of the base link.
    #[error("tip link `{tip}` is not below base link `{base}` in the URDF tree")]
    TipNotBelowBase {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint on the chain has a type rnnik cannot handle.
    #[error(
        "joint `{joint}` on the chain is of unsupported type `{kind}` (revolute, continuous, prismatic and fixed are supported)"
    )]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint's limits are NaN, infinite where they must be finite, or inverted.
    #[error("joint `{joint}` has invalid limits: lower {lower}, upper {upper}, velocity {velocity}")]
    InvalidLimits {
        /// The joint's name.
        joint: String,
        /// Lower position limit (rad or m).
        lower: Real,
        /// Upper position limit (rad or m).
        upper: Real,
        /// Velocity limit (rad/s or m/s).
        velocity: Real,
    },
    /// A joint's origin or axis is not finite, or its axis has zero length.
    #[error("joint `{joint}` has an invalid {field}: {reason}")]
    InvalidGeometry {
        /// The joint's name.
        joint: String,
        /// `origin` or `axis`.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// The chain from base to tip has no movable joint.
    #[error("the chain from `{base}` to `{tip}` has no movable joint")]
    NoJoints {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A link segment was named that the robot does not have.
    #[error("unknown link segment `{name}` (the robot has: {available})")]
    UnknownSegment {
        /// The name asked for.
        name: String,
        /// The segments the robot does have, comma separated.
        available: String,
    },
    /// A link radius is negative, not finite, or beyond 1e6 m.
    #[error("link radius of `{segment}` must be finite and >= 0 (at most 1e6 m), got {radius}")]
    InvalidLinkRadius {
        /// The segment's name.
        segment: String,
        /// The radius given (m).
        radius: Real,
    },
    /// A URDF attribute holds text that is not the number (or the count of numbers) it must be.
    #[error("URDF line {line}: <{element}> of {owner} has {attribute}=\"{value}\", which is not {expected}")]
    InvalidUrdfValue {
        /// Line of the attribute in the document (1-based).
        line: u32,
        /// The element holding it (`limit`, `origin`, ...).
        element: &'static str,
        /// The joint, link or material it belongs to (``joint `j2` ``).
        owner: String,
        /// The attribute's name.
        attribute: &'static str,
        /// The text found.
        value: String,
        /// What it must be (`a number`, `3 numbers`).
        expected: &'static str,
    },
    /// A revolute or prismatic joint on the chain has a `<limit>` that gives lower = upper = 0 (and
    /// no speed limit), so it cannot move.
    #[error(
        "joint `{joint}` of type `{kind}` has an explicit <limit> with lower = upper = 0 (line {line}), so it cannot move: give it a range, or make it `fixed`"
    )]
    ZeroRangeLimits {
        /// The joint's name.
        joint: String,
        /// Its URDF type.
        kind: String,
        /// Line of its `<limit>` element (1-based).
        line: u32,
    },
    /// No base link was named and the tip link has no joint above it: it is the root of its
    /// tree, or a link no joint connects, so no chain leads to it.
    #[error("{}", tip_without_chain(.tip, *.isolated))]
    TipWithoutChain {
        /// The tip link.
        tip: String,
        /// Whether no joint at all connects it (rather than it being the root of a tree).
        isolated: bool,
    },
    /// One joint limit is out of its range (set through [`crate::Robot::with_limits`], or read
    /// back from bytes).
    #[error("joint `{joint}`: {field} = {} {requirement}", readable(*.value))]
    InvalidJointLimit {
        /// The joint's name.
        joint: String,
        /// `lower`, `upper`, `velocity` or `acceleration`.
        field: &'static str,
        /// The value given (rad, m, rad/s, m/s, rad/s^2 or m/s^2).
        value: Real,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A per-joint array of limits has the wrong length.
    #[error("`{field}` has {got} values, the robot has {expected} joints")]
    LimitsSize {
        /// `lower`, `upper`, `velocity` or `acceleration`.
        field: &'static str,
        /// The length given.
        got: usize,
        /// The robot's dof.
        expected: usize,
    },
    /// A locked joint is not one that can be locked, or its value is outside its limits.
    #[error("locked joint `{joint}` = {value}: {reason}")]
    LockedJoint {
        /// The joint's name.
        joint: String,
        /// The value asked for (rad or m).
        value: Real,
        /// Why it cannot be locked there.
        reason: String,
    },
    /// A `<collision>` element (or a shape given for a link) that cannot be made a body shape.
    #[error("{file}: link `{link}`, {field}: {reason}")]
    LinkGeometry {
        /// The URDF file (or `<string>` for text).
        file: String,
        /// The link.
        link: String,
        /// What is at fault: ``collision 0 mesh `meshes/a.stl` ``, `collision 1 scale`, ...
        field: String,
        /// Why.
        reason: String,
    },
    /// A shape given for a link body has an invalid field.
    #[error("link `{link}` body shape {index} ({kind}): `{field}` {reason}")]
    InvalidBodyShape {
        /// The link.
        link: String,
        /// The shape's index in the link's list.
        index: usize,
        /// Its kind.
        kind: &'static str,
        /// The field at fault.
        field: String,
        /// Why.
        reason: String,
    },
    /// Shapes were given for a link the robot does not have.
    #[error("unknown link `{link}` for link bodies (the robot's links: {available})")]
    UnknownBodyLink {
        /// The name given.
        link: String,
        /// The links the robot has, comma separated.
        available: String,
    },
    /// An SRDF file is not well-formed, or a `<disable_collisions>` lacks a link.
    #[error("SRDF {file}: {reason}")]
    MalformedSrdf {
        /// The SRDF file.
        file: String,
        /// Why.
        reason: String,
    },
    /// An SRDF names a link the URDF does not have.
    #[error("SRDF {file} line {line}: unknown link `{link}` (the URDF has: {available})")]
    UnknownSrdfLink {
        /// The SRDF file.
        file: String,
        /// Line of the element (1-based).
        line: u32,
        /// The link named.
        link: String,
        /// The URDF's links, comma separated.
        available: String,
    },
}

fn tip_without_chain(tip: &str, isolated: bool) -> String {
    if isolated {
        format!("tip link `{tip}` is connected to no joint (an isolated link), so no chain leads to it")
    } else {
        format!("tip link `{tip}` is the root of the URDF tree: no joint lies above it, so no chain leads to it")
    }
}

/// Problems in the data a user passes to a solve: targets, configurations, obstacles, settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// A vector or array has the wrong length.
    #[error("`{name}` has length {got}, expected {expected}")]
    SizeMismatch {
        /// The argument's name.
        name: &'static str,
        /// The length given.
        got: usize,
        /// The length required.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("`{name}` has a non-finite value {value} at index {index}")]
    NonFinite {
        /// The argument's name.
        name: &'static str,
        /// Position of the offending entry.
        index: usize,
        /// The entry.
        value: Real,
    },
    /// A joint value lies outside its position limits.
    #[error("`{name}`{} = {value} lies outside its limits [{lower}, {upper}]", limits_place(*.row, *.index, .joint))]
    OutsideLimits {
        /// The argument's name.
        name: &'static str,
        /// Which row of a stack of configurations (`q0s`, `qs`), if any.
        row: Option<usize>,
        /// Joint index.
        index: usize,
        /// Joint name.
        joint: String,
        /// The value (rad or m).
        value: Real,
        /// Lower limit.
        lower: Real,
        /// Upper limit.
        upper: Real,
    },
    /// A point given, or reached by a link at a configuration, lies beyond the scale that every
    /// geometry query is defined for (`|x| <= 1e6 m`, [`crate::collision::MAX_COORDINATE`]).
    #[error("`{name}`{} {what} {value:e}, beyond +-1e6 m (the bound on every coordinate)", .row.map(|r| format!("[{r}]")).unwrap_or_default())]
    OutOfScale {
        /// The argument's name.
        name: &'static str,
        /// Which row of a stack, if any.
        row: Option<usize>,
        /// What is out of scale (`has the coordinate`, ``puts link `hand` at the coordinate``).
        what: String,
        /// The coordinate (m).
        value: Real,
    },
    /// An obstacle is named like a body of the robot, so pair names would be ambiguous.
    #[error(
        "obstacle {index} ({kind}) is named `{name}`, as is a body of the robot: pair names would be ambiguous (rename the obstacle)"
    )]
    NameClash {
        /// Its position in the obstacle list.
        index: usize,
        /// Its kind.
        kind: &'static str,
        /// The name both bear.
        name: String,
    },
    /// A scalar is out of its allowed range (a negative radius, margin or time step...).
    #[error("`{name}` = {} is invalid: {requirement}", readable(*.value))]
    OutOfRange {
        /// The argument's name.
        name: &'static str,
        /// The value given.
        value: Real,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A rotation or rigid transform (a target pose, an obstacle's pose) is not one.
    #[error("`{name}`{}: {problem}", .index.map(|i| format!("[{i}]")).unwrap_or_default())]
    InvalidRotation {
        /// The argument's name.
        name: &'static str,
        /// Which item of a list or batch, if any.
        index: Option<usize>,
        /// What is wrong with it.
        problem: crate::math::RotationProblem,
    },
    /// A name (of a status, a stop reason, ...) that is not one of the known ones.
    #[error("unknown {name} `{value}` (known: {known})")]
    UnknownName {
        /// What kind of name.
        name: &'static str,
        /// The name given.
        value: String,
        /// The known names.
        known: &'static str,
    },
    /// A file could not be read or written.
    #[error("cannot access `{}`: {reason}", .path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What the operating system reported.
        reason: String,
    },
    /// An obstacle's field is invalid (a negative size, a non-finite or out-of-scale value, a
    /// bad pose, a degenerate hull, a mesh face past the vertices, an unreadable mesh file...),
    /// or a scene gives an unknown type or field for it.
    #[error("obstacle {}: `{field}` {reason}", obstacle_label(*.index, .name.as_deref(), .kind))]
    InvalidShape {
        /// Its position in the obstacle list or scene, when known.
        index: Option<usize>,
        /// Its name, when it has one.
        name: Option<String>,
        /// Its kind (`"box"`, `"trimesh"`, ...; `"obstacle"` when the type itself is unknown).
        kind: &'static str,
        /// The field at fault (`radius`, `pose`, `faces`, `file`, `type`, ...).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A scene document is not one (not JSON, another format or version, no obstacle list).
    #[error("invalid scene: {reason}")]
    Scene {
        /// Why.
        reason: String,
    },
    /// Bytes or a file in rnnik's own format could not be read back.
    #[error("cannot read {what} from rnnik's format: {reason}")]
    Format {
        /// What was being read (`trajectory`, `robot`, ...).
        what: &'static str,
        /// Why.
        reason: String,
    },
}

/// A settings struct holds a value it must not.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// A field is out of range.
    #[error("setting `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field's name.
        field: &'static str,
        /// Its value.
        value: Real,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A per-joint setting has the wrong number of values.
    #[error("setting `{field}` has {got} values for {expected} joints: one per joint")]
    WrongLength {
        /// The field's name.
        field: &'static str,
        /// How many values it has.
        got: usize,
        /// The robot's degrees of freedom.
        expected: usize,
    },
    /// One value of a per-joint setting is out of range.
    #[error("setting `{field}[{index}]` = {value} is invalid: {requirement}")]
    InvalidEntry {
        /// The field's name.
        field: &'static str,
        /// The joint's index.
        index: usize,
        /// Its value.
        value: Real,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A joint-space setting's value is not finite or outside its joint's limits.
    #[error(
        "setting `{field}`[{index}] (joint `{joint}`) = {value} is not within the joint's limits [{lower}, {upper}]"
    )]
    OutsideLimits {
        /// The field's name.
        field: &'static str,
        /// The joint's index.
        index: usize,
        /// The joint's name.
        joint: String,
        /// The value (NaN included).
        value: Real,
        /// The joint's lower limit (rad or m).
        lower: Real,
        /// The joint's upper limit (rad or m).
        upper: Real,
    },
    /// An integrator name is not known.
    #[error("unknown integrator `{name}` (known: {known})")]
    UnknownIntegrator {
        /// The name given.
        name: String,
        /// The names that exist.
        known: &'static str,
    },
}

/// A joint path that cannot be retimed, or a timed trajectory that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimingError {
    /// A per-joint input has the wrong number of values.
    #[error("`{name}` has {got} values where {expected} are needed")]
    WrongLength {
        /// The input's name.
        name: &'static str,
        /// How many values it has.
        got: usize,
        /// How many it needs.
        expected: usize,
    },
    /// A position is NaN or infinite.
    #[error("`{name}` is not finite at row {row}, joint {joint}")]
    NotFinite {
        /// The input's name.
        name: &'static str,
        /// The waypoint.
        row: usize,
        /// The joint.
        joint: usize,
    },
    /// The path has fewer than two distinct configurations: there is nothing to time.
    #[error("a path to retime needs at least 2 distinct configurations, this one has {distinct}")]
    TooFewPoints {
        /// How many distinct configurations it has.
        distinct: usize,
    },
    /// The path parameters given do not increase from 0.
    #[error("path parameter {index} = {value} must be finite and above the one before (the first 0)")]
    NotIncreasing {
        /// Its index.
        index: usize,
        /// Its value.
        value: Real,
    },
    /// A velocity or acceleration limit is not > 0.
    #[error("`{name}[{joint}]` = {value} must be > 0 (inf for none): a zero limit admits no motion")]
    InvalidLimit {
        /// `velocity_limits` or `acceleration_limits`.
        name: &'static str,
        /// The joint.
        joint: usize,
        /// Its value.
        value: Real,
    },
    /// Every limit is infinite: the motion would take no time.
    #[error("every velocity and acceleration limit is inf: the path would take no time")]
    Unbounded,
    /// A count beyond its cap.
    #[error("{got} {what} is more than the {max} allowed")]
    TooLong {
        /// What was counted.
        what: &'static str,
        /// How many.
        got: usize,
        /// The cap.
        max: usize,
    },
    /// A grid of fewer than 2 or too many points.
    #[error("a grid of {got} points: it needs 2 to {max}")]
    GridPoints {
        /// The points asked for (or made).
        got: usize,
        /// The cap.
        max: usize,
    },
    /// The limits admit no motion along the path from the grid point at `s`.
    #[error("the limits admit no motion along the path at s = {s}")]
    NoMotion {
        /// Where (path parameter).
        s: Real,
    },
    /// A joint name that the CSV format cannot carry.
    #[error("joint name `{name}` cannot be a CSV column (empty, or with a comma, quote or line break)")]
    BadName {
        /// The name.
        name: String,
    },
    /// A CSV text that is not a timed trajectory.
    #[error("CSV line {line}: {reason}")]
    Csv {
        /// The line (1 the header).
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A result buffer could not be allocated: the memory asked for is not to be had.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot allocate {bytes} bytes for {what}")]
pub struct AllocationError {
    /// The buffer: `trajectory clearances (20000 x 30000)`, say.
    pub what: String,
    /// Its size in bytes (beyond `usize` when the size itself overflows).
    pub bytes: u128,
}

/// Every error rnnik returns.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot description problem.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A problem with a user's input data.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A problem with settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The call was cancelled through its [`crate::CancelToken`] before it finished.
    #[error("cancelled")]
    Cancelled,
    /// A result too large for the memory available.
    #[error(transparent)]
    Allocation(#[from] AllocationError),
    /// A path that cannot be retimed.
    #[error(transparent)]
    Timing(#[from] TimingError),
}

/// `value` as `Display` writes it, but in exponent form when that would run to many digits
/// (`1e300`, not three hundred of them).
fn readable(value: Real) -> String {
    if value != 0.0 && value.is_finite() && !(1e-5..1e16).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// ``[3] (joint `j4`)``, or ``[2, 3] (row 2, joint `j4`)`` for joint 3 of row 2 of a stack.
fn limits_place(row: Option<usize>, index: usize, joint: &str) -> String {
    match row {
        Some(row) => format!("[{row}, {index}] (row {row}, joint `{joint}`)"),
        None => format!("[{index}] (joint `{joint}`)"),
    }
}

impl InputError {
    /// The same error placed in `row` of a stack (configurations, targets), where it has a place.
    #[must_use]
    pub fn in_row(self, row: usize) -> Self {
        match self {
            InputError::OutsideLimits { name, index, joint, value, lower, upper, .. } => {
                InputError::OutsideLimits { name, row: Some(row), index, joint, value, lower, upper }
            }
            InputError::OutOfScale { name, what, value, .. } => {
                InputError::OutOfScale { name, row: Some(row), what, value }
            }
            other => other,
        }
    }
}

/// How an error names an obstacle: `3 \`table\` (box)`, `\`table\` (box)`, `3 (box)` or `(box)`.
fn obstacle_label(index: Option<usize>, name: Option<&str>, kind: &str) -> String {
    match (index, name) {
        (Some(i), Some(n)) => format!("{i} `{n}` ({kind})"),
        (Some(i), None) => format!("{i} ({kind})"),
        (None, Some(n)) => format!("`{n}` ({kind})"),
        (None, None) => format!("({kind})"),
    }
}

/// `Result` with rnnik's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that a slice has the expected length and only finite values.
pub(crate) fn check_finite(name: &'static str, values: &[Real], expected: usize) -> Result<(), InputError> {
    if values.len() != expected {
        return Err(InputError::SizeMismatch { name, got: values.len(), expected });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(InputError::NonFinite { name, index, value: values[index] }),
        None => Ok(()),
    }
}
