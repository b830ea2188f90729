//! rnnik's own binary format for its values (robots, obstacles, solutions, trajectories):
//! serde with postcard, behind a header that names the format, its version and the kind of value.
//!
//! Python pickles and `Trajectory.save` files are these bytes, so every language binding reads
//! and writes the same thing and the binding crates never spell out a value's fields. Floats are
//! stored bit for bit (NaN and infinities included), so a round trip is exact.
//!
//! Decoding is safe on any bytes: sizes are checked with checked arithmetic, and every decoded
//! value is validated as its constructor validates it (a robot's radii and limits, an obstacle's
//! shape, a solver's settings, a trajectory's row counts), so crafted bytes give an
//! [`InputError::Format`], never a value that breaks an invariant.

use std::cell::RefCell;
use std::fmt::Display;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::InputError;

/// The first bytes of every encoding.
const MAGIC: &[u8; 5] = b"rnnik";
/// Bumped whenever an encoded struct changes; older bytes are refused with a clear message.
/// Version 2: the diagnostics record gained the swept check's witness (clearance and place).
/// Version 3: a robot gained its link frames, bodies, self-collision exclusions and capsule
/// fits, and each joint an acceleration limit.
pub const VERSION: u16 = 3;

thread_local! {
    /// Why the last value decoded on this thread was refused: postcard keeps no message of a
    /// serde `custom` error, so the validating conversions leave theirs here for [`from_bytes`].
    static REFUSAL: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Notes `error` as the reason a value being decoded is refused, and returns it (for the
/// `TryFrom` conversions serde runs after reading a value's parts).
pub(crate) fn refuse<E: Display>(error: E) -> E {
    REFUSAL.with(|r| *r.borrow_mut() = Some(error.to_string()));
    error
}

/// Encodes `value`, tagged as `kind` (e.g. `"trajectory"`).
pub fn to_bytes<T: Serialize>(kind: &'static str, value: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.push(u8::try_from(kind.len()).unwrap_or(u8::MAX));
    out.extend_from_slice(kind.as_bytes());
    // Serialising plain data into a Vec cannot fail; should it ever, the bytes end here and
    // `from_bytes` reports the truncation.
    if let Ok(body) = postcard::to_allocvec(value) {
        out.extend_from_slice(&body);
    }
    out
}

/// Decodes a value encoded by [`to_bytes`] with the same `kind`.
///
/// # Errors
/// [`InputError::Format`] when the bytes are not rnnik's format, come from another version, hold
/// another kind of value, or are truncated or corrupt.
pub fn from_bytes<T: DeserializeOwned>(kind: &'static str, bytes: &[u8]) -> Result<T, InputError> {
    let fail = |reason: String| InputError::Format { what: kind, reason };
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or_else(|| fail("not rnnik data (bad header)".into()))?;
    if rest.len() < 3 {
        return Err(fail("truncated header".into()));
    }
    let version = u16::from_le_bytes([rest[0], rest[1]]);
    if version != VERSION {
        return Err(fail(format!("format version {version}, this build reads version {VERSION}")));
    }
    let len = usize::from(rest[2]);
    let rest = &rest[3..];
    if rest.len() < len {
        return Err(fail("truncated header".into()));
    }
    let (tag, body) = rest.split_at(len);
    if tag != kind.as_bytes() {
        return Err(fail(format!("the data holds a {}, not a {kind}", String::from_utf8_lossy(tag))));
    }
    REFUSAL.with(|r| r.borrow_mut().take());
    let (value, unused) = postcard::take_from_bytes(body).map_err(|e| {
        let noted = REFUSAL.with(|r| r.borrow_mut().take());
        fail(noted.unwrap_or_else(|| e.to_string()))
    })?;
    if !unused.is_empty() {
        return Err(fail(format!("{} unexpected bytes after the value", unused.len())));
    }
    Ok(value)
}

/// Serde for a `DMatrix<Real>`, in nalgebra's own layout (the column-major values, then the row
/// and column counts), whose reading checks `rows * cols == values` without wrapping:
/// nalgebra's reader multiplies with wrap-around, so a crafted `2^32 x 2^32` header over no
/// values passes it and the first read of the matrix is out of bounds.
pub(crate) mod matrix {
    use nalgebra::DMatrix;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::Real;

    pub(crate) fn serialize<S: Serializer>(m: &DMatrix<Real>, serializer: S) -> Result<S::Ok, S::Error> {
        (m.as_slice(), m.nrows(), m.ncols()).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<DMatrix<Real>, D::Error> {
        let (values, rows, cols): (Vec<Real>, usize, usize) = Deserialize::deserialize(deserializer)?;
        match rows.checked_mul(cols) {
            Some(count) if count == values.len() => Ok(DMatrix::from_vec(rows, cols, values)),
            _ => Err(D::Error::custom(super::refuse(format!(
                "a {rows} x {cols} matrix cannot hold {} values",
                values.len()
            )))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact_and_checked() {
        let value = (vec![1.5_f64, f64::INFINITY, -0.0, f64::MIN_POSITIVE], String::from("x"));
        let bytes = to_bytes("thing", &value);
        let back: (Vec<f64>, String) = from_bytes("thing", &bytes).unwrap_or_default();
        assert_eq!(
            back.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            value.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(back.1, "x");
        let other = from_bytes::<(Vec<f64>, String)>("robot", &bytes);
        assert!(matches!(other, Err(InputError::Format { what: "robot", .. })), "{other:?}");
        let truncated = from_bytes::<(Vec<f64>, String)>("thing", &bytes[..bytes.len() - 3]);
        assert!(truncated.is_err());
        assert!(from_bytes::<u8>("thing", b"nonsense").is_err());
    }
}
