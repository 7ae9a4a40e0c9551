//! Reading robot descriptions.
pub mod urdf;

pub use urdf::{ModelOptions, PackageResolver};
pub mod source;

pub use source::{
    file_dir, mid_range_seed, read_text, Builtin, ReadTextError, RobotSource, TextFile, PANDA_SEED,
};
