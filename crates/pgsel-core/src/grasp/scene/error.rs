//! The errors of a scene file: every problem is a [`SceneIssue`] naming the field path
//! (`grasps[3].quaternion`) and, where the text allows it, the line, column and byte
//! span of the offending text.
use std::fmt;
use std::path::PathBuf;

/// One problem in a scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneIssue {
    /// Field path such as `grasps[3].quaternion` (empty for a syntax error).
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column (characters), where known.
    pub column: Option<usize>,
    /// Byte span `(offset, len)` of the offending text in [`SceneError::text`].
    pub span: Option<(usize, usize)>,
    /// The limit of `crate::limits` this issue exceeds, when it is one (`docs/limits.md`).
    pub limit: Option<&'static str>,
}

impl fmt::Display for SceneIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, "{l}:{c}: ")?;
        }
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        write!(f, "{}", self.message)
    }
}

/// Everything wrong with a scene file (at least one issue).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// The file (`<string>` for text given directly).
    pub file: PathBuf,
    /// The file's text (for underlining), empty when it could not be read.
    pub text: String,
    /// The issues, in file order where known.
    pub issues: Vec<SceneIssue>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, issue) in self.issues.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}:{issue}", self.file.display())?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

impl From<SceneError> for crate::Error {
    fn from(e: SceneError) -> Self {
        crate::Error::Scene { error: Box::new(e) }
    }
}
