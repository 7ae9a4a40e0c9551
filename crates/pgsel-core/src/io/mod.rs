//! Reading robot descriptions: URDF files ([`urdf`]), where a robot comes from
//! ([`source`]) and text files with their directory ([`mod@file`]).
pub mod file;
/// NumPy `.npy` / `.npz` files (grasp-detector output), object arrays included.
pub mod npy;
pub mod outputs;
pub mod overlay;
/// A restricted unpickler for numpy's pickles: it never executes code.
pub mod pickle;
pub mod source;
pub mod urdf;

pub use file::{
    file_dir, read_bounded, read_text, sha256_hex, write_files_atomically, FileKind, ReadTextError,
    TextFile, WriteFilesError,
};
pub use outputs::{check_outputs, same_file};
pub use source::{mid_range_seed, Builtin, RobotSource, PANDA_SEED};
pub use urdf::{ModelOptions, PackageResolver};
