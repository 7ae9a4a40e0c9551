//! An in-memory file overlay: the files a scene read, carried with it to another machine
//! (a Ray worker, `docs/batch.md`) that has no copy of them.
//!
//! [`record`] loads a scene on the machine that has the files and keeps what the load
//! saw: every file's bytes ([`super::read_bounded`] is the one way pgsel reads a file),
//! every path canonicalized (mesh URIs resolve through canonical directories) and the
//! `ROS_PACKAGE_PATH` it used. [`install`] puts such a set in front of the file system of
//! this process until its [`Installed`] guard drops: a path it holds is read from memory,
//! anything else from disk as usual. Paths are keys exactly as pgsel formed them (relative
//! ones included), so a scene loaded again from the same text and file name forms the
//! same paths, reads the same bytes and gives the same report, inputs and hashes
//! included, wherever it runs.
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

/// The files, canonical paths and environment a load saw.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Files {
    /// Each file read, by the path it was read at.
    pub files: BTreeMap<PathBuf, Arc<[u8]>>,
    /// Each path canonicalized, with its canonical form.
    pub canonical: BTreeMap<PathBuf, PathBuf>,
    /// `ROS_PACKAGE_PATH` as the load read it (`None`: unset, or not read).
    pub ros_package_path: Option<OsString>,
}

impl Files {
    /// The bytes of all files together.
    pub fn total_bytes(&self) -> usize {
        self.files.values().map(|b| b.len()).sum()
    }

    /// Add `other`'s entries (those of a path already here are kept).
    pub fn merge(&mut self, other: &Files) {
        for (k, v) in &other.files {
            self.files.entry(k.clone()).or_insert_with(|| Arc::clone(v));
        }
        for (k, v) in &other.canonical {
            self.canonical.entry(k.clone()).or_insert_with(|| v.clone());
        }
        if self.ros_package_path.is_none() {
            self.ros_package_path.clone_from(&other.ros_package_path);
        }
    }
}

thread_local! {
    static RECORDING: RefCell<Option<Files>> = const { RefCell::new(None) };
}

/// The overlays installed in this process, newest last.
static ACTIVE: RwLock<Vec<(u64, Arc<Files>)>> = RwLock::new(Vec::new());
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Run `f` (a scene load on this thread) and return what it read beside its result.
/// Nested calls record into the outermost.
pub fn record<T>(f: impl FnOnce() -> T) -> (T, Files) {
    let outer = RECORDING.with(|r| r.borrow().is_some());
    if outer {
        return (f(), Files::default());
    }
    RECORDING.with(|r| *r.borrow_mut() = Some(Files::default()));
    let out = f();
    let files = RECORDING
        .with(|r| r.borrow_mut().take())
        .unwrap_or_default();
    (out, files)
}

fn recording(f: impl FnOnce(&mut Files)) {
    RECORDING.with(|r| {
        if let Some(files) = r.borrow_mut().as_mut() {
            f(files);
        }
    });
}

/// An installed overlay; dropping it removes it.
#[derive(Debug)]
pub struct Installed {
    id: u64,
}

impl Drop for Installed {
    fn drop(&mut self) {
        if let Ok(mut a) = ACTIVE.write() {
            a.retain(|(id, _)| *id != self.id);
        }
    }
}

/// Put `files` in front of the file system for this process until the guard drops.
///
/// # Errors
/// [`crate::Error::Io`] naming the path when another installed overlay holds different
/// bytes at one of its paths (two scenes in flight in one process whose files have the
/// same name and different contents): the caller loads that scene after the other.
pub fn install(files: Arc<Files>) -> crate::Result<Installed> {
    let mut a = ACTIVE.write().map_err(|_| crate::Error::Io {
        path: PathBuf::from("<overlay>"),
        message: "the file overlay's lock is poisoned".into(),
    })?;
    for (_, other) in a.iter() {
        for (path, bytes) in &files.files {
            if other.files.get(path).is_some_and(|b| b != bytes) {
                return Err(crate::Error::Io {
                    path: path.clone(),
                    message: "another scene in flight in this process carries different \
                              contents for this path"
                        .into(),
                });
            }
        }
    }
    let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    a.push((id, files));
    Ok(Installed { id })
}

fn lookup<T>(f: impl Fn(&Files) -> Option<T>) -> Option<T> {
    let a = ACTIVE.read().ok()?;
    a.iter().rev().find_map(|(_, files)| f(files))
}

/// The bytes an installed overlay holds for `path`.
pub(crate) fn read(path: &Path) -> Option<Arc<[u8]>> {
    lookup(|f| f.files.get(path).cloned())
}

type Interned = std::collections::HashMap<PathBuf, std::sync::Weak<[u8]>>;

/// The bytes recorded still alive, by path: a file read again with the same contents
/// (the same robot's meshes for every scene of a batch) is kept once.
static INTERNED: std::sync::Mutex<Option<Interned>> = std::sync::Mutex::new(None);

fn intern(path: &Path, bytes: &[u8]) -> Arc<[u8]> {
    let Ok(mut guard) = INTERNED.lock() else {
        return Arc::from(bytes);
    };
    let map = guard.get_or_insert_with(Interned::new);
    if let Some(b) = map.get(path).and_then(std::sync::Weak::upgrade) {
        if *b == *bytes {
            return b;
        }
    }
    if map.len() > 4096 {
        map.retain(|_, w| w.strong_count() > 0);
    }
    let b: Arc<[u8]> = Arc::from(bytes);
    map.insert(path.to_path_buf(), Arc::downgrade(&b));
    b
}

/// Note a file read from disk (while recording).
pub(crate) fn note_read(path: &Path, bytes: &[u8]) {
    recording(|f| {
        if !f.files.contains_key(path) {
            f.files.insert(path.to_path_buf(), intern(path, bytes));
        }
    });
}

/// `path` canonicalized: an installed overlay's answer, else the file system's.
///
/// # Errors
/// As [`std::fs::canonicalize`].
pub fn canonicalize(path: &Path) -> std::io::Result<PathBuf> {
    if let Some(c) = lookup(|f| f.canonical.get(path).cloned()) {
        return Ok(c);
    }
    let c = std::fs::canonicalize(path)?;
    recording(|f| {
        f.canonical.insert(path.to_path_buf(), c.clone());
    });
    Ok(c)
}

/// True when `path` is a file in an installed overlay or a regular file on disk.
pub fn is_file(path: &Path) -> bool {
    lookup(|f| f.files.contains_key(path).then_some(())).is_some() || path.is_file()
}

/// `ROS_PACKAGE_PATH`: an installed overlay's, else the environment's.
pub fn ros_package_path() -> Option<OsString> {
    if let Some(v) = lookup(|f| f.ros_package_path.clone()) {
        return Some(v);
    }
    let v = std::env::var_os("ROS_PACKAGE_PATH");
    recording(|f| f.ros_package_path.clone_from(&v));
    v
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn records_then_serves_from_memory() {
        let dir = std::env::temp_dir().join(format!("pgsel-overlay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a.urdf");
        std::fs::write(&file, b"<robot/>").unwrap();
        let (bytes, files) = record(|| {
            canonicalize(&dir).unwrap();
            crate::io::file::read_bounded(&file, crate::io::file::FileKind::Urdf).unwrap()
        });
        assert_eq!(bytes, b"<robot/>");
        assert_eq!(&*files.files[&file], b"<robot/>");
        assert!(files.canonical.contains_key(&dir));
        // Gone from disk, the installed overlay still serves it.
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(!file.is_file());
        let guard = install(Arc::new(files.clone())).unwrap();
        let again = crate::io::file::read_bounded(&file, crate::io::file::FileKind::Urdf).unwrap();
        assert_eq!(again, b"<robot/>");
        assert!(is_file(&file));
        assert_eq!(canonicalize(&dir).unwrap(), files.canonical[&dir]);
        // Different bytes at the same path while it is installed: refused.
        let mut other = files.clone();
        other
            .files
            .insert(file.clone(), Arc::from(&b"<robot name='x'/>"[..]));
        assert!(install(Arc::new(other)).is_err());
        drop(guard);
        assert!(crate::io::file::read_bounded(&file, crate::io::file::FileKind::Urdf).is_err());
    }
}
