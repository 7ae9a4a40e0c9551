//! Issue 15: hostile files (URDF, XML, meshes, special files) give a clear error naming
//! the file, never a panic, a stack overflow, a hang or unbounded memory. The limits are
//! the defaults here (tests/hostile_limits.rs lowers them, in its own process).
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pgsel_core::collision::{load_mesh_hull, CollisionOptions, CollisionWorld};
use pgsel_core::io::urdf::{from_file, from_file_with_geometry, from_str, ModelOptions};
use pgsel_core::io::{read_text, FileKind};
use pgsel_core::math::Vec3;
use pgsel_core::Error;

/// A fresh temporary directory for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp");
    d
}

fn opts(tcp: &str) -> ModelOptions {
    let mut o = ModelOptions::with_tcp(tcp);
    o.use_ros_package_path = false;
    o
}

fn nested(levels: usize) -> String {
    format!(
        "<robot name=\"deep\">\n{}{}</robot>\n",
        "<a>".repeat(levels),
        "</a>".repeat(levels)
    )
}

fn limit_name(e: &Error) -> Option<&'static str> {
    match e {
        Error::Limit { name, .. } => Some(name),
        _ => None,
    }
}

#[test]
fn deep_nesting_is_refused_before_parsing_and_fast() {
    let dir = tmp("deep");
    for levels in [20_000, 1_000_000] {
        let path = dir.join(format!("deep{levels}.urdf"));
        std::fs::write(&path, nested(levels)).expect("tmp");
        let start = Instant::now();
        let e = from_file(&path, &opts("a")).expect_err("too deep");
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "{levels}: too slow"
        );
        assert_eq!(limit_name(&e), Some("xml_depth"), "{e}");
        let text = e.to_string();
        assert!(text.contains(&path.display().to_string()), "{text}");
        assert!(text.contains("line 2: nesting of XML elements"), "{text}");
        assert!(text.contains("--limit xml_depth=N"), "{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn entity_declarations_are_refused() {
    let lol = r#"<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY a "aaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
  <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
]>
<robot name="&c;"><link name="l"/></robot>"#;
    let e = from_str(lol, "lol.urdf", &opts("l")).expect_err("entities");
    assert!(matches!(e, Error::UrdfParse { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("lol.urdf") && text.contains("line 3"),
        "{text}"
    );
    assert!(text.contains("<!ENTITY"), "{text}");
}

#[test]
fn a_word_in_a_numeric_attribute_is_named() {
    let urdf = r#"<robot name="r">
  <link name="base"/><link name="l1"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 zero 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let e = from_str(urdf, "w.urdf", &opts("l1")).expect_err("zero");
    let text = e.to_string();
    assert!(text.contains("w.urdf: joint 'j1' <origin>"), "{text}");
    assert!(text.contains("'zero' is not a number"), "{text}");
    assert!(text.contains("xyz"), "{text}");
    assert!(!text.contains("expected 3 found 2"), "{text}");
}

#[test]
fn too_many_links_are_a_limit_error() {
    let mut urdf = String::from("<robot name=\"many\">\n");
    for i in 0..10_001 {
        urdf.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    urdf.push_str("</robot>\n");
    let e = from_str(&urdf, "many.urdf", &opts("l0")).expect_err("links");
    assert_eq!(limit_name(&e), Some("links"), "{e}");
    assert!(
        e.to_string()
            .contains("many.urdf: <link> elements: 10001 links"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn special_files_are_read_bounded() {
    for dev in ["/dev/zero", "/dev/urandom"] {
        if !Path::new(dev).exists() {
            continue;
        }
        let start = Instant::now();
        let e = from_file(Path::new(dev), &opts("a")).expect_err(dev);
        assert!(start.elapsed() < Duration::from_secs(20), "{dev}: too slow");
        assert_eq!(limit_name(&e), Some("urdf_bytes"), "{e}");
        assert!(e.to_string().contains(dev), "{e}");
    }
    // A directory: named as such.
    let dir = tmp("special");
    let e = from_file(&dir, &opts("a")).expect_err("a directory");
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert!(e.to_string().contains("is a directory"), "{e}");
    // A regular file over the limit is refused by its length, before it is read.
    let big = dir.join("big.urdf");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len((64 << 20) + 1))
        .expect("sparse file");
    let start = Instant::now();
    let e = from_file(&big, &opts("a")).expect_err("too big");
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "read instead of refused"
    );
    assert!(
        e.to_string()
            .contains("67108865 bytes exceeds the limit of 67108864"),
        "{e}"
    );
    // A FIFO is read like a file.
    let fifo = dir.join("robot.urdf");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let writer = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                std::fs::write(&fifo, "<robot name=\"f\"><link name=\"a\"/></robot>")
            })
        };
        let text = read_text(&fifo, FileKind::Urdf).expect("a FIFO reads");
        writer.join().expect("writer").expect("written");
        assert!(text.text.contains("<link name=\"a\"/>"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A URDF whose link `l1` has one collision mesh, `mesh`.
fn one_mesh_urdf(mesh: &str) -> String {
    format!(
        r#"<robot name="m">
  <link name="base"/>
  <link name="l1"><collision><geometry><mesh filename="{mesh}"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#
    )
}

/// The collision world's error for a URDF in `dir` whose mesh is `mesh`.
fn world_error(dir: &Path, mesh: &str, o: &ModelOptions) -> String {
    let urdf = dir.join("robot.urdf");
    std::fs::write(&urdf, one_mesh_urdf(mesh)).expect("tmp");
    let (model, geometry) = from_file_with_geometry(&urdf, o).expect("the model loads");
    match CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()) {
        Ok(_) => panic!("{mesh} must not load"),
        Err(e) => e.to_string(),
    }
}

fn ascii_stl(triangles: &[[[f64; 3]; 3]]) -> String {
    let mut s = String::from("solid t\n");
    for t in triangles {
        s.push_str(" facet normal 0 0 1\n  outer loop\n");
        for v in t {
            s.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid t\n");
    s
}

#[cfg(unix)]
#[test]
fn mesh_paths_that_leave_their_roots_say_so() {
    let dir = tmp("roots");
    let outside = tmp("roots-outside");
    let pkg = dir.join("pkg");
    std::fs::create_dir_all(pkg.join("meshes")).expect("tmp");
    let tetra = ascii_stl(&[
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
    ]);
    std::fs::write(outside.join("secret.stl"), &tetra).expect("tmp");
    std::os::unix::fs::symlink(outside.join("secret.stl"), dir.join("escape.stl")).expect("link");
    std::os::unix::fs::symlink(outside.join("secret.stl"), pkg.join("meshes/escape.stl"))
        .expect("link");
    let mut o = opts("l1");
    o.package_dirs.insert("pkg".into(), pkg.clone());

    // A symbolic link out of the URDF's directory: the link, its target and the roots.
    let e = world_error(&dir, "escape.stl", &o);
    assert!(e.contains("'escape.stl'") && e.contains("l1"), "{e}");
    assert!(e.contains("outside the allowed roots"), "{e}");
    assert!(e.contains("secret.stl"), "{e}");
    assert!(!e.contains("no such file in"), "{e}");
    let e = world_error(&dir, "package://pkg/meshes/escape.stl", &o);
    assert!(
        e.contains("outside the allowed roots") && e.contains("secret.stl"),
        "{e}"
    );
    // `..` out of the directory or the package, and absolute paths.
    let e = world_error(&dir, "../../etc/passwd", &o);
    assert!(
        e.contains("'../../etc/passwd'") && e.contains("leaves the URDF's directory"),
        "{e}"
    );
    let e = world_error(&dir, "package://pkg/../../etc/passwd", &o);
    assert!(e.contains("leaves its package"), "{e}");
    let e = world_error(&dir, "/etc/passwd", &o);
    assert!(
        e.contains("'/etc/passwd'") && e.contains("outside the allowed roots"),
        "{e}"
    );
    let e = world_error(&dir, "file:///etc/passwd", &o);
    assert!(e.contains("outside the allowed roots"), "{e}");
    // A missing file names the path looked for.
    let e = world_error(&dir, "meshes/none.stl", &o);
    assert!(
        e.contains("no such file") && e.contains("meshes/none.stl"),
        "{e}"
    );
    // A device through a link inside the root: refused, never read.
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.stl")).expect("link");
    let e = world_error(&dir, "zero.stl", &o);
    assert!(
        e.contains("outside the allowed roots") && e.contains("/dev/zero"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&outside);
}

#[test]
fn degenerate_meshes_name_the_file() {
    let dir = tmp("degenerate");
    let one = Vec3::new(1.0, 1.0, 1.0);
    let cases: [(&str, String, &str); 6] = [
        ("empty.stl", ascii_stl(&[]), "no vertices"),
        (
            "flat.stl",
            ascii_stl(&[
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                [[1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            ]),
            "coplanar",
        ),
        (
            "line.stl",
            ascii_stl(&[
                [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]],
                [[3.0, 3.0, 3.0], [4.0, 4.0, 4.0], [5.0, 5.0, 5.0]],
            ]),
            "coplanar or collinear",
        ),
        (
            "one.stl",
            ascii_stl(&[[[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]]),
            "1 distinct points",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\nf 1 2 3\nf 1 2 4\n".into(),
            "not finite",
        ),
        (
            "garbage.xyz",
            "\u{1}\u{2} not a mesh at all".into(),
            "unrecognised mesh format",
        ),
    ];
    for (name, text, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("tmp");
        let e = match load_mesh_hull(&path, &one) {
            Ok(_) => panic!("{name} must not hull"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(name), "{name}: {e}");
        assert!(e.contains(needle), "{name}: {e:?} should say {needle:?}");
        assert!(!e.contains("{path:?}"), "{e}");
    }
    // A mesh file over mesh_bytes is refused by its length.
    let big = dir.join("big.stl");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len((256 << 20) + 1))
        .expect("sparse file");
    let e = load_mesh_hull(&big, &one).expect_err("too big");
    assert_eq!(limit_name(&e), Some("mesh_bytes"), "{e}");
    assert!(e.to_string().contains("big.stl"), "{e}");
    // A directory named like a mesh.
    let d = dir.join("dir.stl");
    std::fs::create_dir_all(&d).expect("tmp");
    let e = load_mesh_hull(&d, &one)
        .expect_err("a directory")
        .to_string();
    assert!(e.contains("is a directory"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
