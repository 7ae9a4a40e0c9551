//! Reading a text file with the directory its relative paths resolve against: the one
//! way scenes and URDFs are read (core, CLI and Python).
use std::path::{Path, PathBuf};

/// A text file as read: its contents and the directory its relative paths resolve
/// against (`.` for a bare file name).
#[derive(Clone, Debug)]
pub struct TextFile {
    /// The contents.
    pub text: String,
    /// The file's directory.
    pub dir: PathBuf,
}

/// Why [`read_text`] failed.
#[derive(Debug)]
pub enum ReadTextError {
    /// The file cannot be read.
    Io(crate::Error),
    /// The file is not UTF-8.
    NotUtf8,
}

/// Read a UTF-8 text file and take its directory.
///
/// # Errors
/// [`ReadTextError::Io`] holding [`crate::Error::Io`] naming the file, or
/// [`ReadTextError::NotUtf8`].
pub fn read_text(path: &Path) -> Result<TextFile, ReadTextError> {
    let bytes = std::fs::read(path).map_err(|e| {
        ReadTextError::Io(crate::Error::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    })?;
    let text = String::from_utf8(bytes).map_err(|_| ReadTextError::NotUtf8)?;
    Ok(TextFile {
        text,
        dir: file_dir(path),
    })
}

/// The directory relative paths in `path` resolve against (`.` for a bare file name).
pub fn file_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}
