//! The error type of pgsel-core, and the one classification of its variants
//! ([`ErrorKind`]) from which the CLI's exit status and the Python exception class are
//! derived.
use std::path::PathBuf;

/// Result alias for pgsel-core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in pgsel-core. Each variant names what was at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF could not be parsed as XML/URDF at all.
    #[error("{origin}: not a valid URDF: {message}")]
    UrdfParse {
        /// The file (or `<string>`).
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// The URDF parsed but an element is invalid.
    #[error("{origin}: {element}: {message}")]
    Urdf {
        /// The file (or `<string>`).
        origin: String,
        /// The offending element, e.g. `joint 'panda_joint1' <limit>`.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be read.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// A mesh or `package://` URI could not be resolved inside the allowed roots.
    #[error("cannot resolve '{uri}': {message}")]
    Resolve {
        /// The URI as written.
        uri: String,
        /// Why.
        message: String,
    },
    /// A vector or matrix argument has the wrong size.
    #[error("{what}: expected {expected} entries, got {got}")]
    Dimension {
        /// The argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A numeric argument is NaN or infinite.
    #[error("{what}: contains a non-finite number")]
    NonFinite {
        /// The argument.
        what: String,
    },
    /// A frame or link name that the model does not have.
    #[error("unknown frame '{name}'")]
    UnknownFrame {
        /// The name asked for.
        name: String,
    },
    /// An argument is outside its domain.
    #[error("{what}: {message}")]
    InvalidArgument {
        /// The argument.
        what: String,
        /// Why it is invalid.
        message: String,
    },
    /// A matrix that must be positive definite is not (e.g. a mass matrix).
    #[error("{what} is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A scene file is invalid: every issue found, with field paths and positions.
    /// A grasp file that cannot be read as its format says (the row where known).
    #[error("{}: {error}", path.display())]
    GraspFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        error: crate::grasp::import::ImportError,
    },
    /// A scene file with problems (every issue, with field paths and positions).
    #[error("{error}")]
    Scene {
        /// The issues.
        error: Box<crate::grasp::SceneError>,
    },
    /// An input exceeds one of the limits of [`crate::limits`] (`docs/limits.md`).
    #[error("{what}: {}", crate::limits::message(name, *value, *max, unit))]
    Limit {
        /// The input (file, field) that exceeds it.
        what: String,
        /// The limit's name, as in `--limit NAME=VALUE`.
        name: &'static str,
        /// The input's value.
        value: u64,
        /// The limit.
        max: u64,
        /// The unit of both.
        unit: &'static str,
    },
    /// The work was cancelled (Ctrl-C, Python's `KeyboardInterrupt`) before it finished.
    #[error("cancelled")]
    Cancelled,
}

/// What kind of failure an [`Error`] is. Every front end derives its reaction from this
/// alone: the CLI's exit status (2 for the input kinds, 1 for [`ErrorKind::Internal`])
/// and the Python exception class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A URDF that cannot be parsed, an invalid element, a mesh URI that cannot be
    /// resolved.
    Urdf,
    /// An invalid scene file or scene value.
    Scene,
    /// A grasp file (detector output) that does not hold what its format says.
    GraspFile,
    /// An input file that cannot be read (missing, unreadable, not a file).
    Io,
    /// An argument of the wrong size, with non-finite numbers, or outside its domain.
    Argument,
    /// A frame (link) name the robot does not have.
    Frame,
    /// A numerical failure on the given input, e.g. a mass matrix that is not positive
    /// definite because of the model's inertias.
    Numerical,
    /// An input exceeds a limit of [`crate::limits`].
    Limit,
    /// The work was cancelled by the user (not an input fault: the CLI exits 130, Python
    /// raises `KeyboardInterrupt`).
    Cancelled,
    /// A bug in pgsel.
    Internal,
}

impl ErrorKind {
    /// True for failures caused by the input (everything but [`ErrorKind::Internal`] and
    /// [`ErrorKind::Cancelled`]):
    /// unreadable input files and numerical failures on the input included.
    pub fn is_input(self) -> bool {
        !matches!(self, ErrorKind::Internal | ErrorKind::Cancelled)
    }

    /// The kind's name in a batch's error lines (`kind`, `docs/output.md`) and in the
    /// rows of `pgsel.distributed`: `urdf`, `scene`, `grasp_file`, `io`, `argument`,
    /// `frame`, `numerical`, `limit`, `cancelled`, `internal`.
    ///
    /// ```
    /// assert_eq!(pgsel_core::ErrorKind::GraspFile.name(), "grasp_file");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Urdf => "urdf",
            ErrorKind::Scene => "scene",
            ErrorKind::GraspFile => "grasp_file",
            ErrorKind::Io => "io",
            ErrorKind::Argument => "argument",
            ErrorKind::Frame => "frame",
            ErrorKind::Numerical => "numerical",
            ErrorKind::Limit => "limit",
            ErrorKind::Cancelled => "cancelled",
            ErrorKind::Internal => "internal",
        }
    }
}

impl Error {
    /// The kind of this error.
    ///
    /// ```
    /// use pgsel_core::{Error, ErrorKind};
    /// let e = Error::UnknownFrame { name: "tool".into() };
    /// assert_eq!(e.kind(), ErrorKind::Frame);
    /// assert!(e.kind().is_input());
    /// ```
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::UrdfParse { .. } | Error::Urdf { .. } | Error::Resolve { .. } => ErrorKind::Urdf,
            Error::Io { .. } => ErrorKind::Io,
            Error::Dimension { .. } | Error::NonFinite { .. } | Error::InvalidArgument { .. } => {
                ErrorKind::Argument
            }
            Error::UnknownFrame { .. } => ErrorKind::Frame,
            Error::NotPositiveDefinite { .. } => ErrorKind::Numerical,
            // A scene whose only problems are limits is a limit error (Python's
            // `LimitError`): raising the limit is the way out.
            Error::Scene { error }
                if !error.issues.is_empty() && error.issues.iter().all(|i| i.limit.is_some()) =>
            {
                ErrorKind::Limit
            }
            Error::Scene { .. } => ErrorKind::Scene,
            Error::GraspFile { .. } => ErrorKind::GraspFile,
            Error::Limit { .. } => ErrorKind::Limit,
            Error::Cancelled => ErrorKind::Cancelled,
        }
    }
}
