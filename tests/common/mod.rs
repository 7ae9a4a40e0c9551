//! Shared test helpers: fixture loading and reference locations.
#![allow(dead_code)]
use std::path::PathBuf;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// example-robot-data's package directory (holds `robots/`): `PGSEL_ERD_DIR`, set by
/// `scripts/test`. `None` when absent, unless `PGSEL_REQUIRE_REFERENCES=1`, which makes
/// a missing reference a test failure instead of a skip.
pub fn erd_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PGSEL_ERD_DIR").map(PathBuf::from);
    match dir {
        Some(d) if d.join("robots").is_dir() => Some(d),
        other => {
            if std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() == Ok("1") {
                panic!("PGSEL_REQUIRE_REFERENCES=1 but PGSEL_ERD_DIR ({other:?}) is not example-robot-data's package dir");
            }
            eprintln!("skipping: PGSEL_ERD_DIR not set (run ./scripts/test)");
            None
        }
    }
}

/// Relative comparison with an absolute floor: `|a - b| <= rel * max(|a|, |b|) + abs`.
pub fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

/// The smallest valid scene (builtin Panda, one grasp, a 1 s straight move): the base the
/// scene tests edit one field of.
pub const MINIMAL_SCENE: &str = "robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
trajectory:
  dt: 0.02
  keyframes:
    - {t: 0.0, position: [0.5, 0.0, 0.3]}
    - {t: 1.0, position: [0.5, 0.2, 0.3]}
grasps:
  - {id: a, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}
";
