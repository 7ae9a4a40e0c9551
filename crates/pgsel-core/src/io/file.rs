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

/// What kind of input a file is: which limit of [`crate::limits`] bounds its size, and
/// how errors name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A scene file (JSON or YAML): `scene_bytes`.
    Scene,
    /// A URDF: `urdf_bytes`.
    Urdf,
    /// A mesh file (STL, OBJ, DAE): `mesh_bytes`.
    Mesh,
    /// A grasp file (detector output): `grasp_file_bytes`.
    GraspFile,
}

impl FileKind {
    /// The name of the limit on its size.
    pub fn limit(self) -> &'static str {
        match self {
            FileKind::Scene => "scene_bytes",
            FileKind::Urdf => "urdf_bytes",
            FileKind::Mesh => "mesh_bytes",
            FileKind::GraspFile => "grasp_file_bytes",
        }
    }

    /// How messages call it.
    pub fn noun(self) -> &'static str {
        match self {
            FileKind::Scene => "scene file",
            FileKind::Urdf => "URDF",
            FileKind::Mesh => "mesh file",
            FileKind::GraspFile => "grasp file",
        }
    }
}

/// Read the bytes of an input file, bounded by its kind's size limit: the one way pgsel
/// reads a file. A directory is refused; a regular file larger than the limit is refused
/// before it is read (its length); anything else (a device such as `/dev/zero`, a FIFO,
/// a file that grows) is read to at most one byte past the limit, so memory stays within
/// the limit whatever the file holds. A path an installed [`super::overlay`] holds is
/// read from memory (the same limit applies).
///
/// # Errors
/// [`crate::Error::Io`] naming the file when it cannot be opened or read, or is a
/// directory; [`crate::Error::Limit`] naming the file and the limit when it holds more.
pub fn read_bounded(path: &Path, kind: FileKind) -> crate::Result<Vec<u8>> {
    let name = kind.limit();
    let max = crate::limits::current().get(name).unwrap_or(u64::MAX);
    if let Some(bytes) = super::overlay::read(path) {
        if bytes.len() as u64 > max {
            return Err(crate::limits::exceeded(
                name,
                format!("{}: {}", path.display(), kind.noun()),
                bytes.len() as u64,
                max,
            ));
        }
        return Ok(bytes.to_vec());
    }
    let bytes = read_from_disk(path, kind, name, max)?;
    super::overlay::note_read(path, &bytes);
    Ok(bytes)
}

/// [`read_bounded`] from the file system.
fn read_from_disk(
    path: &Path,
    kind: FileKind,
    name: &'static str,
    max: u64,
) -> crate::Result<Vec<u8>> {
    use std::io::Read;
    let io = |message: String| crate::Error::Io {
        path: path.to_path_buf(),
        message,
    };
    let file = open_for_reading(path).map_err(|e| io(e.to_string()))?;
    let meta = file.metadata().map_err(|e| io(e.to_string()))?;
    if meta.is_dir() {
        return Err(io(format!("is a directory, not a {}", kind.noun())));
    }
    if meta.is_file() && meta.len() > max {
        return Err(crate::limits::exceeded(
            name,
            format!("{}: {}", path.display(), kind.noun()),
            meta.len(),
            max,
        ));
    }
    let mut bytes = Vec::new();
    if meta.is_file() {
        // The length is known: one allocation (a file that grows is still cut below).
        bytes.reserve(usize::try_from(meta.len()).unwrap_or(0));
    }
    if is_fifo(&meta) {
        let saw_writer =
            read_fifo(file, max.saturating_add(1), &mut bytes).map_err(|e| io(e.to_string()))?;
        if !saw_writer {
            return Err(io(format!(
                "is a FIFO with no writer within {} s (nothing to read as a {})",
                FIFO_WRITER_WAIT.as_secs(),
                kind.noun()
            )));
        }
    } else {
        blocking(&file).map_err(|e| io(e.to_string()))?;
        file.take(max.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| io(e.to_string()))?;
    }
    if bytes.len() as u64 > max {
        return Err(crate::limits::exceeded(
            name,
            format!(
                "{}: {} (read up to the limit; it holds more)",
                path.display(),
                kind.noun()
            ),
            bytes.len() as u64,
            max,
        ));
    }
    Ok(bytes)
}

/// How long a FIFO given as an input may stay without a writer before it is refused.
const FIFO_WRITER_WAIT: std::time::Duration = std::time::Duration::from_secs(2);

/// Open `path` for reading without blocking on a FIFO that has no writer: POSIX `open`
/// would wait for one forever, so it is opened non-blocking ([`read_fifo`] then waits
/// for a writer a bounded time; other files are switched back to blocking reads).
fn open_for_reading(path: &Path) -> std::io::Result<std::fs::File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)
    }
    #[cfg(not(unix))]
    {
        std::fs::File::open(path)
    }
}

/// Switch `file` back to blocking reads.
#[allow(unsafe_code)]
fn blocking(file: &std::fs::File) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::io::AsRawFd;
        let fd = file.as_raw_fd();
        // SAFETY: `fd` is an open descriptor owned by `file`; F_GETFL/F_SETFL only read
        // and set its status flags.
        let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
        if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    #[cfg(not(unix))]
    let _ = file;
    Ok(())
}

/// Read a FIFO opened non-blocking to its end or to `cap` bytes: a read that would block
/// means a writer is there (poll again shortly), an empty read means no writer (the end,
/// once one was seen; else wait up to [`FIFO_WRITER_WAIT`] for one). True when a writer
/// was seen.
fn read_fifo(mut file: std::fs::File, cap: u64, bytes: &mut Vec<u8>) -> std::io::Result<bool> {
    use std::io::{ErrorKind, Read};
    let start = std::time::Instant::now();
    let mut seen = false;
    let mut buf = vec![0u8; 1 << 16];
    while (bytes.len() as u64) < cap {
        match file.read(&mut buf) {
            Ok(0) if seen || start.elapsed() > FIFO_WRITER_WAIT => break,
            Ok(0) => std::thread::sleep(std::time::Duration::from_millis(10)),
            Ok(n) => {
                seen = true;
                let room = usize::try_from(cap - bytes.len() as u64).unwrap_or(usize::MAX);
                bytes.extend_from_slice(&buf[..n.min(room)]);
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                seen = true;
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(seen)
}

fn is_fifo(meta: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        meta.file_type().is_fifo()
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        false
    }
}

/// Why [`read_text`] failed.
#[derive(Debug)]
pub enum ReadTextError {
    /// The file cannot be read, is a directory, or exceeds its size limit
    /// ([`crate::Error::Io`] or [`crate::Error::Limit`], naming the file).
    Io(crate::Error),
    /// The file is not UTF-8.
    NotUtf8,
}

/// Read a UTF-8 text file of `kind` ([`read_bounded`]: bounded by its size limit) and
/// take its directory.
///
/// # Errors
/// [`ReadTextError::Io`] holding [`crate::Error::Io`] or [`crate::Error::Limit`] naming
/// the file, or [`ReadTextError::NotUtf8`].
pub fn read_text(path: &Path, kind: FileKind) -> Result<TextFile, ReadTextError> {
    let bytes = read_bounded(path, kind).map_err(ReadTextError::Io)?;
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

/// Where an output goes: an existing symbolic link is followed to the file it names; an
/// existing file that is not a regular file (a device such as `/dev/null`, a FIFO) is
/// written in place, never replaced.
enum Target {
    /// A regular file (or a new one): replaced by renaming a temporary file over it.
    Replace(PathBuf),
    /// A device or FIFO: written in place.
    InPlace(PathBuf),
}

fn target(path: &Path) -> std::io::Result<Target> {
    let resolved = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::canonicalize(path) {
            Ok(p) => p,
            // A dangling link: create the file it names.
            Err(_) => {
                let link = std::fs::read_link(path)?;
                if link.is_absolute() {
                    link
                } else {
                    file_dir(path).join(link)
                }
            }
        },
        _ => path.to_path_buf(),
    };
    Ok(match std::fs::metadata(&resolved) {
        Ok(m) if m.is_dir() => {
            return Err(std::io::Error::other("is a directory"));
        }
        Ok(m) if !m.is_file() => Target::InPlace(resolved),
        _ => Target::Replace(resolved),
    })
}

/// Write several output files so that none is ever seen half-written: every regular file
/// goes to a temporary file beside its target first (`.NAME.PID.tmp`, synced); only when
/// all of them are written are they renamed over their targets, in order. A symbolic link
/// is followed and the file it names is replaced the same way (the link stays); a device
/// or FIFO is written in place, last (it cannot be staged). On any failure every
/// temporary file is removed and no regular target has been touched (a rename that fails
/// part way leaves the earlier targets complete and the later ones untouched).
///
/// # Errors
/// [`WriteFilesError`] naming the file that could not be written or renamed (a
/// directory, a missing directory, a full disk, no permission).
pub fn write_files_atomically(files: &[(&Path, &[u8])]) -> Result<(), WriteFilesError> {
    use std::io::Write;
    let mut staged: Vec<(PathBuf, PathBuf, &Path)> = Vec::with_capacity(files.len());
    let mut in_place: Vec<(PathBuf, &[u8], &Path)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, PathBuf, &Path)]| {
        for (t, _, _) in staged {
            let _ = std::fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let fail = |message: String| WriteFilesError {
            path: path.to_path_buf(),
            message,
        };
        let dest = match target(path) {
            Ok(Target::InPlace(p)) => {
                in_place.push((p, bytes, path));
                continue;
            }
            Ok(Target::Replace(p)) => p,
            Err(e) => {
                cleanup(&staged);
                return Err(fail(e.to_string()));
            }
        };
        let Some(name) = dest.file_name() else {
            cleanup(&staged);
            return Err(fail("not a file name".into()));
        };
        let tmp = file_dir(&dest).join(format!(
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
            cleanup(&staged);
            return Err(fail(e.to_string()));
        }
        staged.push((tmp, dest, path));
    }
    for (i, (tmp, dest, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, dest) {
            cleanup(&staged[i..]);
            return Err(WriteFilesError {
                path: path.to_path_buf(),
                message: e.to_string(),
            });
        }
    }
    for (dest, bytes, path) in in_place {
        let written = std::fs::OpenOptions::new()
            .write(true)
            .open(&dest)
            .and_then(|mut f| f.write_all(bytes).and_then(|()| f.flush()));
        if let Err(e) = written {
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

    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_special_files_written_in_place() {
        let dir = std::env::temp_dir().join(format!("pgsel-atomic-special-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A symbolic link: the file it names is replaced, the link stays a link.
        let real = dir.join("real.txt");
        std::fs::write(&real, "old").unwrap();
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink("real.txt", &link).unwrap();
        write_files_atomically(&[(&link, b"new")]).unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        // A dangling link: the file it names is created.
        let dangling = dir.join("dangling.txt");
        std::os::unix::fs::symlink("made.txt", &dangling).unwrap();
        write_files_atomically(&[(&dangling, b"made")]).unwrap();
        assert_eq!(std::fs::read(dir.join("made.txt")).unwrap(), b"made");
        // A device: written in place, still a device.
        write_files_atomically(&[(Path::new("/dev/null"), b"gone")]).unwrap();
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        // A full device: a clear error naming it, and the regular file beside it, staged
        // first, is in place (a device cannot be staged, so it is written last).
        if Path::new("/dev/full").exists() {
            let other = dir.join("other.txt");
            let e = write_files_atomically(&[(Path::new("/dev/full"), b"x"), (&other, b"y")])
                .unwrap_err();
            assert_eq!(e.path, Path::new("/dev/full"));
            assert!(e.message.contains("space"), "{}", e.message);
            assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
        }
        // A FIFO: written in place to its reader.
        let fifo = dir.join("fifo");
        if std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .is_ok_and(|s| s.success())
        {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(&fifo).unwrap())
            };
            write_files_atomically(&[(&fifo, b"through")]).unwrap();
            assert_eq!(reader.join().unwrap(), b"through");
            assert!(!std::fs::metadata(&fifo).unwrap().is_file());
        }
        // A directory is refused by name.
        let e = write_files_atomically(&[(&dir, b"x")]).unwrap_err();
        assert!(e.message.contains("directory"), "{}", e.message);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
