//! Issue 15: fuzzing every parser on stable Rust, and replaying the committed corpus.
//!
//! Each target (scene JSON and YAML, URDF with `package://` and relative mesh
//! resolution, STL / OBJ / DAE meshes, the four grasp importers, `.npy`, `.npz`, pickle)
//! starts from seed inputs (its directory in `tests/fuzz-corpus/` and valid files of the
//! repository) and mutates bytes with a deterministic RNG (bit flips, interesting bytes
//! and integers, insertions, deletions, duplicated chunks, splices between seeds, tokens
//! such as `NaN`, `1e308`, `-1`, deep brackets) for `PGSEL_FUZZ_SECONDS` per target
//! (default 2). Every input runs on a worker thread (8 MiB stack, as a main thread)
//! under `catch_unwind`, and fails the test when it panics, runs longer than
//! `PGSEL_FUZZ_INPUT_SECONDS` (default 10) or grows the worker's live heap by more than
//! 512 MiB; a single allocation above 2 GiB saves the input before the process aborts.
//! A failing input is written to `tests/fuzz-corpus/<target>/crash-<sha256 prefix>` and its
//! path printed. `PGSEL_FUZZ_SEED` changes the RNG seed (default 15), so a longer local run
//! explores new inputs: `docs/testing.md`.
//!
//! `corpus_replays_without_failures` runs every committed corpus file (except those in
//! `pending/`, known failures whose fix belongs elsewhere) through its target on every
//! `cargo test`.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use std::cell::Cell;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pgsel_core::collision::{load_mesh_hull, CollisionOptions, CollisionWorld};
use pgsel_core::grasp::import::{read_grasps, GraspFormat, Selection};
use pgsel_core::grasp::scene::Format;
use pgsel_core::grasp::scene_from_text;
use pgsel_core::io::npy::{read_npy, read_npz};
use pgsel_core::io::pickle::unpickle;
use pgsel_core::io::urdf::{from_str_with_geometry, ModelOptions};
use pgsel_core::math::Vec3;
use sha2::{Digest, Sha256};

// ---------------------------------------------------------------- heap accounting

/// Counts each thread's live heap bytes and their peak, so a worker can tell how much one
/// input made it allocate.
struct CountingAlloc;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
    /// Set while a huge request is being reported (the report allocates).
    static REPORTING: Cell<bool> = const { Cell::new(false) };
    /// Where to save the current input if it asks for a huge allocation.
    static CURRENT: Cell<Option<&'static Current>> = const { Cell::new(None) };
}

/// The input a worker is running, for the huge-allocation report.
struct Current {
    target: &'static str,
    input: std::sync::Mutex<Vec<u8>>,
}

/// A single allocation above this is reported with its input, then refused (abort).
const HUGE: usize = 2 << 30;
/// Live-heap growth over one input above this fails it.
const MEMORY_BUDGET: isize = 512 << 20;

fn account(delta: isize) {
    let _ = LIVE.try_with(|l| {
        let v = l.get() + delta;
        l.set(v);
        let _ = PEAK.try_with(|p| {
            if v > p.get() {
                p.set(v)
            }
        });
    });
}

fn report_huge(size: usize) {
    if REPORTING.try_with(|r| r.replace(true)).unwrap_or(true) {
        return;
    }
    if let Ok(Some(cur)) = CURRENT.try_with(Cell::get) {
        if let Ok(input) = cur.input.lock() {
            let path = save_failure(cur.target, &input);
            eprintln!(
                "fuzz {}: an allocation of {size} bytes; input saved to {}",
                cur.target,
                path.display()
            );
        }
    }
    let _ = REPORTING.try_with(|r| r.set(false));
}

// SAFETY: forwards to the system allocator; the counters are const-initialised
// thread-locals (no allocation, no lock). A huge request is reported (which allocates
// through this allocator, below the threshold) and then refused with a null pointer.
#[allow(unsafe_code)]
unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if layout.size() > HUGE {
            report_huge(layout.size());
            return std::ptr::null_mut();
        }
        account(layout.size() as isize);
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        if layout.size() > HUGE {
            report_huge(layout.size());
            return std::ptr::null_mut();
        }
        account(layout.size() as isize);
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        account(-(layout.size() as isize));
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new: usize) -> *mut u8 {
        if new > HUGE {
            report_huge(new);
            return std::ptr::null_mut();
        }
        account(new as isize - layout.size() as isize);
        unsafe { std::alloc::System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

// ---------------------------------------------------------------- targets

/// A worker's scratch directory: a package `fuzzpkg` holding `meshes/cube.{stl,obj,dae}`.
struct Ctx {
    dir: PathBuf,
}

impl Ctx {
    fn new(target: &str) -> Ctx {
        // One directory per worker: a replaced worker removes its own when it ends.
        static WORKERS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let k = WORKERS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("pgsel-fuzz-{}-{target}-{k}", std::process::id()));
        let meshes = dir.join("pkg/meshes");
        std::fs::create_dir_all(&meshes).unwrap();
        let corpus = corpus_dir();
        for (from, to) in [
            ("mesh_stl/seed-cube-binary.stl", "cube.stl"),
            ("mesh_obj/seed-cube.obj", "cube.obj"),
            ("mesh_dae/seed-cube.dae", "cube.dae"),
        ] {
            std::fs::copy(corpus.join(from), meshes.join(to)).unwrap();
        }
        Ctx { dir }
    }
}

impl Drop for Ctx {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// What a target does with one input: `true` when the parser accepted it.
type Run = fn(&Ctx, &[u8]) -> bool;

struct Target {
    name: &'static str,
    /// Seed files of the repository: `(directory, name suffixes)`.
    seeds: &'static [(&'static str, &'static [&'static str])],
    run: Run,
}

fn text(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

fn scene(bytes: &[u8], format: Format, name: &str) -> bool {
    let dir = common::repo_root().join("assets/scenes");
    scene_from_text(&text(bytes), format, &dir.join(name), &dir).is_ok()
}

fn urdf(ctx: &Ctx, bytes: &[u8]) -> bool {
    let pkg = ctx.dir.join("pkg");
    let mut options = ModelOptions {
        use_ros_package_path: false,
        ..ModelOptions::default()
    };
    options.package_dirs.insert("fuzzpkg".into(), pkg.clone());
    let Ok((model, geometry)) =
        from_str_with_geometry(&text(bytes), "fuzz.urdf", Some(&pkg), &options)
    else {
        return false;
    };
    CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).is_ok()
}

fn mesh(ctx: &Ctx, bytes: &[u8], ext: &str) -> bool {
    let path = ctx.dir.join(format!("input.{ext}"));
    std::fs::write(&path, bytes).unwrap();
    load_mesh_hull(&path, &Vec3::new(1.0, 1.0, 1.0)).is_ok()
}

fn grasps(bytes: &[u8], format: GraspFormat) -> bool {
    let all = read_grasps(format, bytes, &Selection::default()).is_ok();
    let select = Selection {
        object_id: (format == GraspFormat::Graspnet).then_some(0),
        segment: (format == GraspFormat::ContactGraspnet).then_some(1),
        min_score: Some(0.5),
        top: Some(2),
    };
    read_grasps(format, bytes, &select).is_ok() || all
}

const TARGETS: &[Target] = &[
    Target {
        name: "scene_json",
        seeds: &[],
        run: |_, b| scene(b, Format::Json, "fuzz.json"),
    },
    Target {
        name: "scene_yaml",
        seeds: &[("assets/scenes", &[".yaml"])],
        run: |_, b| scene(b, Format::Yaml, "fuzz.yaml"),
    },
    Target {
        name: "urdf",
        seeds: &[
            ("tests/data", &[".urdf"]),
            ("assets/robots/panda", &[".urdf"]),
        ],
        run: urdf,
    },
    Target {
        name: "mesh_stl",
        seeds: &[],
        run: |c, b| mesh(c, b, "stl"),
    },
    Target {
        name: "mesh_obj",
        seeds: &[],
        run: |c, b| mesh(c, b, "obj"),
    },
    Target {
        name: "mesh_dae",
        seeds: &[],
        run: |c, b| mesh(c, b, "dae"),
    },
    Target {
        name: "grasps_pgsel",
        seeds: &[],
        run: |_, b| grasps(b, GraspFormat::Pgsel),
    },
    Target {
        name: "grasps_gpd",
        seeds: &[
            (
                "tests/data/grasps/upstream",
                &["gpd_hands.txt", "gpd_hands_1x.txt", ".json", ".yaml"],
            ),
            ("assets/scenes", &[".txt"]),
        ],
        run: |_, b| grasps(b, GraspFormat::Gpd),
    },
    Target {
        name: "grasps_graspnet",
        seeds: &[
            ("tests/data/grasps/upstream", &[".npy"]),
            ("tests/data/npy", &["grasps_f32.npy", "grasps_f64.npy"]),
        ],
        run: |_, b| grasps(b, GraspFormat::Graspnet),
    },
    Target {
        name: "grasps_contact_graspnet",
        seeds: &[
            ("tests/data/grasps/upstream", &[".npz"]),
            ("tests/data/npy", &[".npz"]),
        ],
        run: |_, b| grasps(b, GraspFormat::ContactGraspnet),
    },
    Target {
        name: "npy",
        seeds: &[("tests/data/npy", &[".npy"])],
        run: |_, b| read_npy(b).is_ok(),
    },
    Target {
        name: "npz",
        seeds: &[("tests/data/npy", &[".npz"])],
        run: |_, b| read_npz(b).is_ok(),
    },
    Target {
        name: "pickle",
        seeds: &[],
        run: |_, b| unpickle(b).is_ok(),
    },
];

fn target(name: &str) -> &'static Target {
    TARGETS.iter().find(|t| t.name == name).unwrap()
}

// ---------------------------------------------------------------- corpus

fn corpus_dir() -> PathBuf {
    common::repo_root().join("tests/fuzz-corpus")
}

fn files_in(dir: &Path, suffixes: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| {
        p.is_file()
            && (suffixes.is_empty()
                || p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| suffixes.iter().any(|s| n.ends_with(s))))
    });
    v.sort();
    v
}

/// The committed corpus of a target (not `pending/`), then its repository seeds.
fn seeds(t: &Target) -> Vec<(PathBuf, Vec<u8>)> {
    let root = common::repo_root();
    let mut paths = files_in(&corpus_dir().join(t.name), &[]);
    for (dir, suffixes) in t.seeds {
        paths.extend(files_in(&root.join(dir), suffixes));
    }
    paths
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

fn save_failure(target: &str, input: &[u8]) -> PathBuf {
    let hash = Sha256::digest(input);
    let hex: String = hash.iter().take(8).map(|b| format!("{b:02x}")).collect();
    let dir = corpus_dir().join(target);
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("crash-{hex}"));
    let _ = std::fs::write(&path, input);
    path
}

// ---------------------------------------------------------------- the guarded run

#[derive(Debug)]
enum Outcome {
    Done { accepted: bool },
    Panicked(String),
    Memory(isize),
}

/// A worker thread running one target's inputs.
struct Worker {
    target: &'static Target,
    tx: mpsc::Sender<Vec<u8>>,
    rx: mpsc::Receiver<Outcome>,
    timeout: Duration,
    /// Save failing inputs to the corpus (not when replaying it).
    save: bool,
}

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

impl Worker {
    fn new(target: &'static Target) -> Worker {
        let (tx, inputs) = mpsc::channel::<Vec<u8>>();
        let (results, rx) = mpsc::channel();
        let current: &'static Current = Box::leak(Box::new(Current {
            target: target.name,
            input: std::sync::Mutex::new(Vec::new()),
        }));
        std::thread::Builder::new()
            .name(format!("fuzz-{}", target.name))
            .stack_size(8 << 20)
            .spawn(move || {
                let ctx = Ctx::new(target.name);
                CURRENT.with(|c| c.set(Some(current)));
                for input in inputs {
                    if let Ok(mut c) = current.input.lock() {
                        c.clone_from(&input);
                    }
                    let base = LIVE.with(Cell::get);
                    PEAK.with(|p| p.set(base));
                    let r = catch_unwind(AssertUnwindSafe(|| (target.run)(&ctx, &input)));
                    let grew = PEAK.with(Cell::get) - base;
                    let outcome = match r {
                        Err(e) => Outcome::Panicked(
                            e.downcast_ref::<String>()
                                .cloned()
                                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                                .unwrap_or_default(),
                        ),
                        Ok(_) if grew > MEMORY_BUDGET => Outcome::Memory(grew),
                        Ok(accepted) => Outcome::Done { accepted },
                    };
                    if results.send(outcome).is_err() {
                        break;
                    }
                }
            })
            .unwrap();
        Worker {
            target,
            tx,
            rx,
            timeout: Duration::from_secs_f64(env_f64("PGSEL_FUZZ_INPUT_SECONDS", 10.0)),
            save: true,
        }
    }

    /// Run one input: whether the parser accepted it, or the failure (input saved).
    fn run(&self, input: &[u8]) -> Result<bool, String> {
        self.tx.send(input.to_vec()).unwrap();
        let failure = match self.rx.recv_timeout(self.timeout) {
            Ok(Outcome::Done { accepted }) => return Ok(accepted),
            Ok(Outcome::Panicked(m)) => format!("panicked: {m}"),
            Ok(Outcome::Memory(n)) => format!("grew the heap by {} MiB", n >> 20),
            Err(_) => format!("ran longer than {:?}", self.timeout),
        };
        if !self.save {
            return Err(format!("fuzz {}: the input {failure}", self.target.name));
        }
        let path = save_failure(self.target.name, input);
        Err(format!(
            "fuzz {}: the input {failure}; saved to {}",
            self.target.name,
            path.display()
        ))
    }
}

// ---------------------------------------------------------------- mutation

/// xorshift64*: small, deterministic, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const BYTES: &[u8] = b"\x00\xff\x7f\x80\x01\"'\\<>[]{}:,-.#&*!|\n\r\t 09eE";
const TOKENS: &[&str] = &[
    "NaN",
    "nan",
    ".nan",
    "inf",
    "-inf",
    ".inf",
    "1e308",
    "-1e308",
    "1e309",
    "1e-320",
    "0",
    "-0",
    "-1",
    "0.0",
    "4294967296",
    "18446744073709551616",
    "-9223372036854775809",
    "99999999999999999999999999",
    "0x7fffffff",
    "true",
    "null",
    "~",
    "\"\"",
    "''",
    "[]",
    "{}",
    "*a",
    "&a ",
    "!!binary ",
    "<<: ",
    "? ",
    "\u{0}",
    "\u{feff}",
    "\u{1F600}",
    "&lt;",
    "&#0;",
    "<!DOCTYPE r [<!ENTITY e \"x\">]>",
    "&e;",
    "<![CDATA[",
    "]]>",
    "<?xml version=\"1.0\"?>",
    "package://",
    "package://fuzzpkg/",
    "package://nope/",
    "../",
    "meshes/",
    "./",
    "//",
    "file://",
    ".stl",
    ".dae",
    ".obj",
    "\"id\": ",
    "solid ",
    "facet normal",
    "vertex ",
    "v ",
    "f 1 2 3",
    "f -1 -2 -3",
    "f 0 0 0",
    "<p>",
    "count=\"",
    "stride=\"",
    "'descr': '<f8'",
    "'shape': (",
    "'fortran_order': True",
    "PK\u{3}\u{4}",
];
const INTS: &[u64] = &[
    0,
    1,
    0x7f,
    0x80,
    0xff,
    0xffff,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
    0x1_0000_0000,
    u64::MAX,
    i64::MAX as u64,
];

fn nesting(rng: &mut Rng) -> String {
    let unit = ["[", "{\"a\":", "<a>", "- ", "  ", "(", "\u{28}\u{5d}"][rng.below(7)];
    unit.repeat(1 + rng.below(400))
}

fn mutate(rng: &mut Rng, input: &[u8], pool: &[Vec<u8>], max_len: usize) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = b.len();
        let at = rng.below(n + 1);
        match rng.below(11) {
            0 if n > 0 => {
                let i = rng.below(n);
                b[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                b[i] = BYTES[rng.below(BYTES.len())];
            }
            2 if n > 0 => {
                let len = 1 + rng.below(64.min(n - at.min(n - 1)));
                let start = at.min(n - 1);
                b.drain(start..(start + len).min(n));
            }
            3 => {
                let len = 1 + rng.below(16);
                let bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
                b.splice(at..at, bytes);
            }
            4 if n > 0 => {
                let start = rng.below(n);
                let len = 1 + rng.below((n - start).min(256));
                let chunk = b[start..start + len].to_vec();
                b.splice(at..at, chunk);
            }
            5 => {
                let other = &pool[rng.below(pool.len())];
                if !other.is_empty() {
                    let start = rng.below(other.len());
                    let len = 1 + rng.below((other.len() - start).min(512));
                    let chunk = other[start..start + len].to_vec();
                    if rng.below(2) == 0 || n == 0 {
                        b.splice(at..at, chunk);
                    } else {
                        let end = (at + len).min(n);
                        b.splice(at.min(n)..end, chunk);
                    }
                }
            }
            6 => {
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes().to_vec();
                b.splice(at..at, t);
            }
            7 => {
                // Replace a number with a token.
                if let Some(start) = (0..n)
                    .map(|k| (at + k) % n.max(1))
                    .find(|&k| b[k].is_ascii_digit())
                {
                    let end = (start..n)
                        .find(|&k| {
                            !(b[k].is_ascii_digit() || b[k] == b'.' || b[k] == b'e' || b[k] == b'-')
                        })
                        .unwrap_or(n);
                    let t = TOKENS[rng.below(20)].as_bytes().to_vec();
                    b.splice(start..end, t);
                }
            }
            8 if n > 0 => {
                let i = rng.below(n);
                b[i] = b[i].wrapping_add((rng.below(70) as u8).wrapping_sub(35));
            }
            9 if n > 0 => {
                let width = [1usize, 2, 4, 8][rng.below(4)];
                let v = INTS[rng.below(INTS.len())].to_le_bytes();
                let i = rng.below(n);
                let w = width.min(n - i);
                b[i..i + w].copy_from_slice(&v[..w]);
            }
            10 => {
                let t = nesting(rng).into_bytes();
                b.splice(at..at, t);
            }
            _ => {}
        }
    }
    b.truncate(max_len);
    b
}

// ---------------------------------------------------------------- the tests

/// Fuzz one target for its time budget; panics naming every failing input (each saved).
fn fuzz(name: &str) {
    let t = target(name);
    let seconds = env_f64("PGSEL_FUZZ_SECONDS", 2.0);
    let seed = std::env::var("PGSEL_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
        .unwrap_or(15);
    let seeds = seeds(t);
    assert!(!seeds.is_empty(), "fuzz {name}: no seed inputs");
    let mut pool: Vec<Vec<u8>> = seeds.iter().map(|(_, b)| b.clone()).collect();
    let largest = pool.iter().map(Vec::len).max().unwrap_or(0);
    let max_len = (2 * largest).max(4096);
    let mut rng =
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ Sha256::digest(name)[0] as u64 | 1);
    let mut worker = Worker::new(t);
    let mut failures = Vec::new();
    for (path, bytes) in &seeds {
        if let Err(e) = worker.run(bytes) {
            failures.push(format!("seed {}: {e}", path.display()));
            worker = Worker::new(t);
        }
    }
    let start = Instant::now();
    let mut runs = 0usize;
    let mut accepted = 0usize;
    let mut distinct = BTreeMap::new();
    while start.elapsed().as_secs_f64() < seconds && failures.len() < 5 {
        let base = &pool[rng.below(pool.len())];
        let input = mutate(&mut rng, base, &pool, max_len);
        runs += 1;
        match worker.run(&input) {
            Ok(true) => {
                accepted += 1;
                // Inputs the parser still accepts are kept as new bases (bounded).
                if pool.len() < 256 && distinct.insert(Sha256::digest(&input), ()).is_none() {
                    pool.push(input);
                }
            }
            Ok(false) => {}
            Err(e) => {
                failures.push(e);
                // The worker may be stuck: start a fresh one.
                worker = Worker::new(t);
            }
        }
    }
    eprintln!(
        "fuzz {name}: {runs} inputs in {:.1} s, {accepted} accepted, {} seeds, pool {}",
        start.elapsed().as_secs_f64(),
        seeds.len(),
        pool.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fuzz_scene_json() {
    fuzz("scene_json");
}
#[test]
fn fuzz_scene_yaml() {
    fuzz("scene_yaml");
}
#[test]
fn fuzz_urdf() {
    fuzz("urdf");
}
#[test]
fn fuzz_mesh_stl() {
    fuzz("mesh_stl");
}
#[test]
fn fuzz_mesh_obj() {
    fuzz("mesh_obj");
}
#[test]
fn fuzz_mesh_dae() {
    fuzz("mesh_dae");
}
#[test]
fn fuzz_grasps_pgsel() {
    fuzz("grasps_pgsel");
}
#[test]
fn fuzz_grasps_gpd() {
    fuzz("grasps_gpd");
}
#[test]
fn fuzz_grasps_graspnet() {
    fuzz("grasps_graspnet");
}
#[test]
fn fuzz_grasps_contact_graspnet() {
    fuzz("grasps_contact_graspnet");
}
#[test]
fn fuzz_npy() {
    fuzz("npy");
}
#[test]
fn fuzz_npz() {
    fuzz("npz");
}
#[test]
fn fuzz_pickle() {
    fuzz("pickle");
}

/// Every committed corpus file (seeds and past failures; not `pending/`) runs through its
/// target without a panic, a hang or a memory blow-up.
#[test]
fn corpus_replays_without_failures() {
    let mut failures = Vec::new();
    let mut count = 0;
    let mut pending = Vec::new();
    let dirs = files_in(&corpus_dir(), &[]);
    assert!(
        dirs.iter().all(|p| p.ends_with("README.md")),
        "only target directories in tests/fuzz-corpus: {dirs:?}"
    );
    for t in TARGETS {
        let dir = corpus_dir().join(t.name);
        pending.extend(files_in(&dir.join("pending"), &[]));
        let files = files_in(&dir, &[]);
        if files.is_empty() {
            continue;
        }
        let replayer = || Worker {
            save: false,
            ..Worker::new(t)
        };
        let mut worker = replayer();
        for f in files {
            count += 1;
            let bytes = std::fs::read(&f).unwrap();
            if let Err(e) = worker.run(&bytes) {
                failures.push(format!("{}: {e}", f.display()));
                worker = replayer();
            }
        }
    }
    eprintln!(
        "fuzz corpus: {count} files replayed, {} pending (not replayed): {pending:?}",
        pending.len()
    );
    assert!(count > 0, "the corpus holds seeds");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
