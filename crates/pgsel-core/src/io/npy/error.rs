//! [`NpyError`]: why an `.npy` or `.npz` could not be read.
use super::array::ArrayError;
use crate::io::pickle::PickleError;

/// Why an `.npy` file or `.npz` archive could not be read; for an archive, the message
/// starts with the member (`member 'scores': …`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NpyError {
    /// The bytes do not start with `\x93NUMPY`.
    #[error("not an npy file: {0}")]
    NotNpy(String),
    /// A format version other than 1.0, 2.0 and 3.0.
    #[error("unsupported npy format version {major}.{minor} (1.0, 2.0 and 3.0 are)")]
    Version {
        /// Major version byte.
        major: u8,
        /// Minor version byte.
        minor: u8,
    },
    /// The header is not the Python dict literal numpy writes.
    #[error("invalid npy header: {0}")]
    Header(String),
    /// [`read_npy`](super::read_npy) of an object array.
    #[error(
        "object array (dtype '|O'): its items are pickled, read it with read_npy_entry or read_npz"
    )]
    ObjectArray,
    /// Unsupported dtype, impossible shape or wrong data size.
    #[error(transparent)]
    Array(#[from] ArrayError),
    /// An object array's pickle was refused.
    #[error(transparent)]
    Pickle(#[from] PickleError),
    /// The archive (or a member's compressed data) is not a readable zip.
    #[error("not a valid npz archive: {0}")]
    Zip(String),
    /// A member of an `.npz` failed.
    #[error("member '{name}': {error}")]
    Member {
        /// The member's name without `.npy`.
        name: String,
        /// What is wrong with it.
        error: Box<NpyError>,
    },
}
