//! NumPy `.npy` files and `.npz` archives: grasp-detector output such as
//! GraspNet-1Billion's `GraspGroup` arrays (N×17 float32/float64) and Contact-GraspNet's
//! `.npz` of dicts keyed by segment id (`pred_grasps_cam`, `scores`, `contact_pts`,
//! `gripper_openings`).
//!
//! Numeric arrays (bool, int8–int64, uint8–uint64, float32, float64, either byte order, C
//! or Fortran order, format versions 1.0–3.0) become an
//! [`NdArray`](crate::io::npy::NdArray) of `f64` in C order. An object array is a pickle
//! inside the `.npy` (`np.savez` pickles it: protocol 3 in numpy 1.x, 4 in numpy 2.4; any
//! protocol 0–5 is read): [`read_npz`](crate::io::npy::read_npz) and
//! [`read_npy_entry`](crate::io::npy::read_npy_entry) read it with the restricted
//! unpickler of [`crate::io::pickle`], which runs no code; a 0-d object array yields its
//! single item, an n-d one a [`PyValue::List`](crate::io::pickle::PyValue::List) of its
//! items in C order.
//!
//! Every size is checked against the bytes present (overflow-checked) before anything is
//! allocated: a hostile file gives an [`NpyError`](crate::io::npy::NpyError), never a
//! panic or a huge allocation. Data after an array's last element is an error too (numpy
//! never writes any).
pub(crate) mod array;
mod error;
mod header;

use std::io::Read;

use crate::io::pickle::unpickle;
pub use crate::io::pickle::PyValue;
pub use array::{ArrayError, Dtype, Kind, NdArray};
pub use error::NpyError;

/// One member of an `.npz` archive (or one `.npy` file).
#[derive(Debug, Clone, PartialEq)]
pub enum NpzEntry {
    /// A numeric array.
    Array(NdArray),
    /// An object array, unpickled: its item when 0-d, a list of items otherwise.
    Object(PyValue),
}

/// Read a numeric `.npy` file.
///
/// # Errors
/// [`NpyError::ObjectArray`] for an object array (see [`read_npy_entry`]); otherwise
/// the header, dtype or size error.
pub fn read_npy(bytes: &[u8]) -> Result<NdArray, NpyError> {
    let h = header::parse(bytes)?;
    if h.dtype.kind == Kind::Object {
        return Err(NpyError::ObjectArray);
    }
    let data = &bytes[h.data_start..];
    Ok(array::decode(
        &h.dtype, &h.shape, h.fortran, data, "header",
    )?)
}

/// Read an `.npy` file that may hold an object array (unpickled restrictedly).
///
/// # Errors
/// As [`read_npy`], and [`NpyError::Pickle`] when the object array's pickle is refused.
pub fn read_npy_entry(bytes: &[u8]) -> Result<NpzEntry, NpyError> {
    let h = header::parse(bytes)?;
    let data = &bytes[h.data_start..];
    if h.dtype.kind == Kind::Object {
        Ok(NpzEntry::Object(unpickle(data)?))
    } else {
        Ok(NpzEntry::Array(array::decode(
            &h.dtype, &h.shape, h.fortran, data, "header",
        )?))
    }
}

/// Deflate expands at most about 1032:1; a member claiming more is refused unread.
const MAX_DEFLATE_RATIO: u64 = 1032;

/// Read an `.npz` archive (`np.savez` or `np.savez_compressed`): its members in archive
/// order, named without `.npy`.
///
/// # Errors
/// [`NpyError::Zip`] when the archive cannot be read, [`NpyError::Member`] naming the
/// member for anything wrong inside one.
pub fn read_npz(bytes: &[u8]) -> Result<Vec<(String, NpzEntry)>, NpyError> {
    let zip_err = |e: zip::result::ZipError| NpyError::Zip(e.to_string());
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(zip_err)?;
    let mut out = Vec::new();
    for i in 0..archive.len() {
        let full = match archive.name_for_index(i) {
            Some(Ok(name)) => name.into_owned(),
            _ => format!("#{i}"),
        };
        let name = full.strip_suffix(".npy").unwrap_or(&full).to_string();
        let member = |error: NpyError| NpyError::Member {
            name: name.clone(),
            error: Box::new(error),
        };
        let contents = member_bytes(&mut archive, i).map_err(&member)?;
        let entry = read_npy_entry(&contents).map_err(&member)?;
        out.push((name, entry));
    }
    Ok(out)
}

/// The uncompressed bytes of member `i`, its claimed size checked against its
/// compressed size before reading, the CRC checked by `zip`.
fn member_bytes(
    archive: &mut zip::ZipArchive<std::io::Cursor<&[u8]>>,
    i: usize,
) -> Result<Vec<u8>, NpyError> {
    let zip_err = |e: zip::result::ZipError| NpyError::Zip(e.to_string());
    let file = archive.by_index(i).map_err(zip_err)?;
    if file.is_dir() {
        return Err(NpyError::Zip("a directory, not an .npy".into()));
    }
    let (size, packed) = (file.size(), file.compressed_size());
    if size
        > packed
            .saturating_mul(MAX_DEFLATE_RATIO)
            .saturating_add(1024)
    {
        return Err(NpyError::Zip(format!(
            "claims {size} bytes from {packed} compressed, more than deflate expands to"
        )));
    }
    let mut contents = Vec::new();
    file.take(size.saturating_add(1))
        .read_to_end(&mut contents)
        .map_err(|e| NpyError::Zip(e.to_string()))?;
    if contents.len() as u64 != size {
        return Err(NpyError::Zip(format!(
            "claims {size} bytes, holds {}",
            contents.len()
        )));
    }
    Ok(contents)
}
