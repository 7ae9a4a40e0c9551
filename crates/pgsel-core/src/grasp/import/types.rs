//! The types every format's reader shares: a grasp read from a file, the error naming
//! its row, and the checks of the numbers read.
use std::fmt;

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::Se3;

/// Largest `max |RᵀR − I|` accepted for a rotation read from a file. GPD's text holds
/// six decimals, float32 arrays about seven digits: both pass with a wide margin, a
/// frame with a wrong or swapped axis does not. Accepted rotations are projected onto
/// the nearest rotation (polar decomposition).
pub const ROTATION_TOLERANCE: Real = 1e-4;

/// One grasp read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct HandGrasp {
    /// 0-based row in the file (its grasp index, before any selection).
    pub row: usize,
    /// 1-based line of a text file, where it has one.
    pub line: Option<usize>,
    /// A name the file gives it (the `pgsel` format may).
    pub id: Option<String>,
    /// `T_FH`: the format's hand frame in the file's frame.
    pub pose: Se3,
    /// The detector's score, where the format has one.
    pub score: Option<Real>,
    /// The opening width (m), where the format has one.
    pub width: Option<Real>,
}

impl HandGrasp {
    /// Its id in a scene: the name the file gives it, else `<file stem>-<row>`.
    pub fn id_in(&self, file: &std::path::Path) -> String {
        self.id.clone().unwrap_or_else(|| {
            let stem = file
                .file_stem()
                .map_or_else(|| "grasps".into(), |s| s.to_string_lossy().into_owned());
            format!("{stem}-{}", self.row)
        })
    }
}

/// A problem in a grasp file, with the row (and line) it is in.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportError {
    /// 0-based row, where the problem is in one.
    pub row: Option<usize>,
    /// 1-based line of a text file, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ImportError {
    pub(crate) fn file(message: impl Into<String>) -> Self {
        Self {
            row: None,
            line: None,
            message: message.into(),
        }
    }

    pub(crate) fn row(row: usize, line: Option<usize>, message: impl Into<String>) -> Self {
        Self {
            row: Some(row),
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.row, self.line) {
            (Some(r), Some(l)) => write!(f, "row {r} (line {l}): {}", self.message),
            (Some(r), None) => write!(f, "row {r}: {}", self.message),
            (None, Some(l)) => write!(f, "line {l}: {}", self.message),
            (None, None) => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ImportError {}

/// The rotation whose columns are `x, y, z`, checked and projected onto SO(3).
///
/// # Errors
/// A message when an entry is not finite, `max |RᵀR − I|` exceeds
/// [`ROTATION_TOLERANCE`], or the frame is left-handed.
pub fn rotation_from_columns(x: Vec3, y: Vec3, z: Vec3) -> Result<Mat3, String> {
    checked_rotation(Mat3::from_columns(&[x, y, z]))
}

/// `m` checked as in [`rotation_from_columns`] and projected onto SO(3).
///
/// # Errors
/// As [`rotation_from_columns`].
pub fn checked_rotation(m: Mat3) -> Result<Mat3, String> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err("the rotation has a non-finite entry".into());
    }
    let err = (m.transpose() * m - Mat3::identity()).amax();
    if err.is_nan() || err > ROTATION_TOLERANCE {
        return Err(format!(
            "the rotation is not orthonormal: max |RᵀR − I| = {err:.3e} > {ROTATION_TOLERANCE:e}"
        ));
    }
    if m.determinant() < 0.0 {
        return Err("the rotation is left-handed (determinant −1): an axis is flipped".into());
    }
    let svd = m.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => Ok(u * v_t),
        _ => Err("the rotation could not be orthonormalised".into()),
    }
}

/// A finite number, or an error naming `what`.
pub(crate) fn finite(
    row: usize,
    line: Option<usize>,
    what: &str,
    v: Real,
) -> Result<Real, ImportError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ImportError::row(
            row,
            line,
            format!("{what} is {v}, not a finite number"),
        ))
    }
}

/// A finite width ≥ 0.
pub(crate) fn width(row: usize, line: Option<usize>, v: Real) -> Result<Real, ImportError> {
    let v = finite(row, line, "the width", v)?;
    if v < 0.0 {
        return Err(ImportError::row(
            row,
            line,
            format!("the width is {v}, negative"),
        ));
    }
    Ok(v)
}
