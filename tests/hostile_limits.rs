//! Issue 15: the file limits, lowered (the limits are process-wide, so this file is its
//! own test binary and its one test sets them in sequence): mesh triangles and hull
//! vertices name the mesh file; grasp files and scenes from `/dev/zero` stop at their
//! byte limits.
use std::path::{Path, PathBuf};

use pgsel_core::collision::load_mesh_hull;
use pgsel_core::grasp::import::read_bytes;
use pgsel_core::grasp::load_scene;
use pgsel_core::limits::{self, Limits};
use pgsel_core::math::Vec3;
use pgsel_core::Error;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-limits-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp");
    d
}

/// An OBJ of a `n`×`n` grid of points on a paraboloid (every point on the hull), in
/// `2 (n-1)²` triangles.
fn bowl(n: usize) -> String {
    let mut s = String::new();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
            s.push_str(&format!("v {x} {y} {}\n", x * x + y * y));
        }
    }
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            let a = i * n + j + 1;
            s.push_str(&format!(
                "f {a} {} {}\nf {} {} {}\n",
                a + 1,
                a + n,
                a + 1,
                a + n + 1,
                a + n
            ));
        }
    }
    s
}

fn limit_of(e: &Error) -> (&'static str, u64) {
    match e {
        Error::Limit { name, value, .. } => (name, *value),
        other => panic!("expected a limit error, got {other}"),
    }
}

#[test]
fn lowered_limits_name_the_file() {
    let dir = tmp("mesh");
    let mesh = dir.join("bowl.obj");
    std::fs::write(&mesh, bowl(10)).expect("tmp");
    let one = Vec3::new(1.0, 1.0, 1.0);
    load_mesh_hull(&mesh, &one).expect("within the defaults");

    limits::set(Limits {
        mesh_triangles: 100,
        ..Limits::default()
    });
    let e = load_mesh_hull(&mesh, &one).expect_err("162 triangles");
    assert_eq!(limit_of(&e), ("mesh_triangles", 162));
    assert!(e.to_string().contains("bowl.obj"), "{e}");
    assert!(e.to_string().contains("--limit mesh_triangles=N"), "{e}");

    limits::set(Limits {
        hull_vertices: 50,
        ..Limits::default()
    });
    let e = load_mesh_hull(&mesh, &one).expect_err("100 distinct vertices");
    assert_eq!(limit_of(&e), ("hull_vertices", 100));
    assert!(e.to_string().contains("bowl.obj"), "{e}");

    limits::set(Limits {
        mesh_bytes: 100,
        ..Limits::default()
    });
    let e = load_mesh_hull(&mesh, &one).expect_err("bytes");
    assert_eq!(limit_of(&e).0, "mesh_bytes");

    if Path::new("/dev/zero").exists() {
        limits::set(Limits {
            grasp_file_bytes: 1 << 20,
            scene_bytes: 1 << 20,
            ..Limits::default()
        });
        let e = read_bytes(Path::new("/dev/zero")).expect_err("grasp file");
        assert_eq!(limit_of(&e), ("grasp_file_bytes", (1 << 20) + 1));
        assert!(e.to_string().contains("/dev/zero: grasp file"), "{e}");
        let e = load_scene(Path::new("/dev/zero")).expect_err("scene");
        assert_eq!(limit_of(&e).0, "scene_bytes");
        assert!(e.to_string().contains("/dev/zero: scene file"), "{e}");
    }
    limits::set(Limits::default());
    let _ = std::fs::remove_dir_all(&dir);
}
