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

/// Why [`write_files_atomically`] failed: the file and the problem.
#[derive(Debug)]
pub struct WriteFilesError {
    /// The output file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Write several output files so that none is ever seen half-written: every file goes to
/// a temporary file beside its target first (`.NAME.PID.tmp`, synced); only when all of
/// them are written are they renamed over their targets, in order. On any failure every
/// temporary file is removed and no target has been touched (a rename that fails part
/// way leaves the earlier targets complete and the later ones untouched).
///
/// # Errors
/// [`WriteFilesError`] naming the file that could not be written or renamed.
pub fn write_files_atomically(files: &[(&Path, &[u8])]) -> Result<(), WriteFilesError> {
    use std::io::Write;
    let mut temps: Vec<PathBuf> = Vec::with_capacity(files.len());
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let fail = |message: String| WriteFilesError {
            path: path.to_path_buf(),
            message,
        };
        let Some(name) = path.file_name() else {
            cleanup(&temps);
            return Err(fail("not a file name".into()));
        };
        let tmp = file_dir(path).join(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let written = (|| -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            cleanup(&temps);
            return Err(fail(e.to_string()));
        }
        temps.push(tmp);
    }
    for (i, (path, _)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(&temps[i], path) {
            cleanup(&temps[i..]);
            return Err(WriteFilesError {
                path: path.to_path_buf(),
                message: e.to_string(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn all_files_or_none() {
        let dir = std::env::temp_dir().join(format!("pgsel-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.txt");
        let b = dir.join("missing-dir").join("b.txt");
        // The second cannot be written: the first must not appear, no temporary remains.
        let e = write_files_atomically(&[(&a, b"one"), (&b, b"two")]).unwrap_err();
        assert_eq!(e.path, b);
        assert!(!a.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        let c = dir.join("c.txt");
        write_files_atomically(&[(&a, b"one"), (&c, b"three")]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"one");
        assert_eq!(std::fs::read(&c).unwrap(), b"three");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
