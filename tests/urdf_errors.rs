//! Issue 2: every malformed URDF gives a clear error naming the element, never a panic.
use pgsel_core::collision::{CollisionOptions, CollisionWorld};
use pgsel_core::io::urdf::{
    from_file, from_file_with_geometry, from_str, from_str_with_geometry, ModelOptions,
};
use pgsel_core::model::PANDA_URDF;
use pgsel_core::Error;
use proptest::prelude::*;

fn opts() -> ModelOptions {
    ModelOptions::with_tcp("panda_hand_tcp")
}

fn err_of(urdf: &str, o: &ModelOptions) -> String {
    match from_str(urdf, "test.urdf", o) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// Replace exactly one occurrence of `from` in the Panda URDF.
fn mutate(from: &str, to: &str) -> String {
    assert_eq!(
        PANDA_URDF.matches(from).count(),
        1,
        "mutation anchor must be unique: {from}"
    );
    PANDA_URDF.replacen(from, to, 1)
}

const J4_ORIGIN: &str = r#"<origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>"#;
const J4_LIMIT: &str = r#"<limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>"#;
const L3_MASS: &str = r#"<mass value="3.228604"/>"#;
const L3_INERTIA: &str = r#"ixx="3.7242e-02""#;

fn assert_err(urdf: &str, o: &ModelOptions, needles: &[&str]) {
    let msg = err_of(urdf, o);
    for n in needles {
        assert!(msg.contains(n), "error {msg:?} should mention {n:?}");
    }
}

#[test]
fn the_bundled_panda_loads() {
    let m = from_str(PANDA_URDF, "panda", &opts()).expect("valid");
    assert_eq!(m.nq(), 7);
    assert_eq!(m.frames.len(), m.links.len());
    // The fingers are locked and their mimic follows.
    assert!(m.locked.iter().any(|l| l.name == "panda_finger_joint1"));
    assert!(m
        .locked
        .iter()
        .any(|l| l.name == "panda_finger_joint2"
            && l.mimic_of.as_deref() == Some("panda_finger_joint1")));
}

#[test]
fn floating_and_planar_joints_are_rejected() {
    for t in ["floating", "planar"] {
        let u = mutate(
            r#"<joint name="panda_joint4" type="revolute">"#,
            &format!(r#"<joint name="panda_joint4" type="{t}">"#),
        );
        assert_err(&u, &opts(), &["panda_joint4", t, "not supported"]);
    }
}

#[test]
fn a_missing_tcp_link_is_an_error() {
    assert_err(
        PANDA_URDF,
        &ModelOptions::with_tcp("no_such_link"),
        &["no_such_link", "no link"],
    );
    // Without a TCP, several leaves are ambiguous.
    assert_err(
        PANDA_URDF,
        &ModelOptions::default(),
        &["no TCP link given", "leaves"],
    );
}

#[test]
fn cycles_and_second_parents_are_errors() {
    // link1 becomes the child of link3 as well: a second parent (cycle).
    let u = mutate(
        "</robot>",
        r#"<joint name="loop" type="fixed"><parent link="panda_link3"/><child link="panda_link1"/></joint></robot>"#,
    );
    assert_err(
        &u,
        &opts(),
        &["loop", "panda_link1", "already has parent joint"],
    );
    // A pure cycle with no root.
    let cyc = r#"<robot name="c"><link name="a"/><link name="b"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert_err(cyc, &ModelOptions::with_tcp("b"), &["cycle"]);
    let selfloop = r#"<robot name="c"><link name="a"/>
      <joint name="aa" type="fixed"><parent link="a"/><child link="a"/></joint></robot>"#;
    assert_err(selfloop, &ModelOptions::with_tcp("a"), &["aa", "itself"]);
    let two_roots = r#"<robot name="c"><link name="a"/><link name="b"/></robot>"#;
    assert_err(
        two_roots,
        &ModelOptions::with_tcp("a"),
        &["several root links"],
    );
}

#[test]
fn a_joint_whose_parent_or_child_link_is_missing_is_named() {
    let u = mutate(
        "</robot>",
        r#"<link name="extra"/><joint name="dangling" type="fixed"><parent link="nowhere"/><child link="extra"/></joint></robot>"#,
    );
    assert_err(
        &u,
        &opts(),
        &["joint 'dangling'", "parent link 'nowhere' does not exist"],
    );
    let u = mutate(
        "</robot>",
        r#"<joint name="orphan" type="fixed"><parent link="panda_link0"/><child link="ghost"/></joint></robot>"#,
    );
    assert_err(
        &u,
        &opts(),
        &["joint 'orphan'", "child link 'ghost' does not exist"],
    );
}

#[test]
fn duplicate_names_are_errors() {
    let u = mutate("</robot>", r#"<link name="panda_link3"/></robot>"#);
    assert_err(&u, &opts(), &["panda_link3", "duplicate link name"]);
    let u = mutate(
        "</robot>",
        r#"<link name="extra"/><joint name="panda_joint2" type="fixed"><parent link="panda_link0"/><child link="extra"/></joint></robot>"#,
    );
    assert_err(&u, &opts(), &["panda_joint2", "duplicate joint name"]);
}

#[test]
fn non_finite_numbers_are_errors() {
    for bad in ["nan", "inf", "NaN", "-inf"] {
        let u = mutate(
            J4_ORIGIN,
            &format!(r#"<origin xyz="0.0825 {bad} 0" rpy="1.5707963267948966 0 0"/>"#),
        );
        assert_err(&u, &opts(), &["panda_joint4", "non-finite"]);
        let u = mutate(L3_MASS, &format!(r#"<mass value="{bad}"/>"#));
        assert_err(&u, &opts(), &["panda_link3", "non-finite"]);
        let u = mutate(L3_INERTIA, &format!(r#"ixx="{bad}""#));
        assert_err(&u, &opts(), &["panda_link3", "non-finite"]);
    }
    let u = mutate(
        J4_LIMIT,
        r#"<limit lower="nan" upper="-0.0698" effort="87" velocity="2.1750"/>"#,
    );
    assert_err(&u, &opts(), &["panda_joint4", "NaN"]);
    let u = mutate(
        r#"<axis xyz="0 0 1"/>
    <limit lower="-3.0718""#,
        r#"<axis xyz="0 nan 1"/>
    <limit lower="-3.0718""#,
    );
    assert_err(&u, &opts(), &["panda_joint4", "axis"]);
}

#[test]
fn bad_limits_are_errors() {
    let u = mutate(
        J4_LIMIT,
        r#"<limit lower="0.5" upper="-0.0698" effort="87" velocity="2.1750"/>"#,
    );
    assert_err(
        &u,
        &opts(),
        &["panda_joint4", "lower limit 0.5 > upper limit -0.0698"],
    );
    let u = mutate(J4_LIMIT, "");
    assert_err(&u, &opts(), &["panda_joint4", "needs <limit"]);
    let u = mutate(
        J4_LIMIT,
        r#"<limit lower="-3.0718" upper="-0.0698" effort="-87" velocity="2.1750"/>"#,
    );
    assert_err(&u, &opts(), &["panda_joint4", ">= 0"]);
    let u = mutate(
        r#"<axis xyz="0 0 1"/>
    <limit lower="-3.0718""#,
        r#"<axis xyz="0 0 0"/>
    <limit lower="-3.0718""#,
    );
    assert_err(&u, &opts(), &["panda_joint4", "zero length"]);
}

#[test]
fn non_physical_inertials_are_errors() {
    let u = mutate(L3_MASS, r#"<mass value="-1"/>"#);
    assert_err(&u, &opts(), &["panda_link3", "negative mass"]);
    let u = mutate(L3_INERTIA, r#"ixx="-3.7242e-02""#);
    assert_err(&u, &opts(), &["panda_link3", "not positive semi-definite"]);
    // Massless links are fine.
    let u = mutate(L3_MASS, r#"<mass value="0"/>"#);
    assert!(from_str(&u, "t", &opts()).is_ok());
}

#[test]
fn locked_joint_problems_are_errors() {
    let mut o = opts();
    o.locked.insert("panda_finger_joint1".into(), 0.5);
    assert_err(
        PANDA_URDF,
        &o,
        &["panda_finger_joint1", "outside its limits"],
    );
    let mut o = opts();
    o.locked.insert("nope".into(), 0.0);
    assert_err(PANDA_URDF, &o, &["nope", "no joint of that name"]);
    let mut o = opts();
    o.locked.insert("panda_joint2".into(), 0.0);
    assert_err(PANDA_URDF, &o, &["panda_joint2", "active"]);
    let mut o = opts();
    o.locked.insert("panda_finger_joint2".into(), 0.01);
    assert_err(PANDA_URDF, &o, &["panda_finger_joint2", "mimic"]);
}

#[test]
fn a_mimic_of_an_active_joint_is_an_error() {
    let u = mutate(
        r#"<mimic joint="panda_finger_joint1""#,
        r#"<mimic joint="panda_joint7""#,
    );
    assert_err(
        &u,
        &opts(),
        &["panda_finger_joint2", "panda_joint7", "active"],
    );
}

#[test]
fn unreadable_and_unparsable_files_are_errors() {
    let e = from_file(std::path::Path::new("/nonexistent/robot.urdf"), &opts())
        .expect_err("missing file");
    assert!(matches!(e, Error::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
    assert_err(
        "<robot name=\"x\"><link name=",
        &opts(),
        &["test.urdf", "not a valid URDF"],
    );
    assert_err("", &opts(), &["test.urdf"]);
    assert_err("hello", &opts(), &["test.urdf"]);
}

#[test]
fn mesh_uris_never_leave_their_roots() {
    let dir = std::env::temp_dir().join(format!("pgsel-resolve-{}", std::process::id()));
    let pkg = dir.join("pkg");
    std::fs::create_dir_all(pkg.join("meshes")).expect("tmp");
    std::fs::write(pkg.join("meshes/a.stl"), b"solid a\nendsolid a\n").expect("tmp");
    std::fs::write(dir.join("secret.stl"), b"x").expect("tmp");
    let mut o = opts();
    o.use_ros_package_path = false;
    o.package_dirs.insert("pkg".into(), pkg.clone());
    let (_, m) = from_str_with_geometry(PANDA_URDF, "t", None, &o).expect("panda");
    assert!(m.resolve_uri("package://pkg/meshes/a.stl").is_ok());
    assert!(m
        .resolve_uri("package://pkg/meshes/../meshes/a.stl")
        .is_ok());
    for bad in [
        "package://pkg/../secret.stl",
        "package://other/meshes/a.stl",
        "package://pkg/meshes/none.stl",
    ] {
        assert!(m.resolve_uri(bad).is_err(), "{bad} must not resolve");
    }
    let abs = format!("file://{}", dir.join("secret.stl").display());
    assert!(
        m.resolve_uri(&abs).is_err(),
        "absolute path outside the roots"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    /// No panic on any file: truncations and byte edits of a real URDF give Ok or Err.
    #[test]
    fn no_panic_on_mangled_urdf(cut in 0usize..PANDA_URDF.len(), pos in 0usize..PANDA_URDF.len(), byte in 0u8..128) {
        let mut bytes = PANDA_URDF.as_bytes().to_vec();
        bytes[pos] = byte;
        bytes.truncate(cut.max(pos + 1));
        let text = String::from_utf8_lossy(&bytes);
        let _ = from_str(&text, "fuzz", &opts());
    }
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

#[test]
fn missing_meshes_load_the_model_and_fail_the_collision_world() {
    let dir = std::env::temp_dir().join(format!("pgsel-missing-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).expect("tmp");
    std::fs::write(dir.join("gone.urdf"), one_mesh_urdf("meshes/gone.stl")).expect("tmp");
    std::fs::write(dir.join("meshes/bad.stl"), b"not a mesh").expect("tmp");
    std::fs::write(dir.join("bad.urdf"), one_mesh_urdf("meshes/bad.stl")).expect("tmp");
    let mut o = opts();
    o.tcp = Some("l1".into());
    o.use_ros_package_path = false;

    // The kinematic model, and the geometry with its URI as written, load.
    let model = from_file(&dir.join("gone.urdf"), &o).expect("the model loads without its mesh");
    assert_eq!(model.nq(), 1);
    let (model, geometry) = from_file_with_geometry(&dir.join("gone.urdf"), &o).expect("loads");
    assert_eq!(geometry.link_collisions(1).len(), 1);
    let Err(Error::Resolve { uri, .. }) = geometry.resolve_uri("meshes/gone.stl") else {
        panic!("a missing mesh must not resolve");
    };
    assert_eq!(uri, "meshes/gone.stl");

    // Building the collision geometry resolves the URI: the error names it and the link.
    let e = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default())
        .expect_err("the mesh is missing");
    let text = e.to_string();
    assert!(
        text.contains("meshes/gone.stl") && text.contains("l1"),
        "{text}"
    );

    // A mesh that resolves but does not load: the error names the file.
    let (model, geometry) = from_file_with_geometry(&dir.join("bad.urdf"), &o).expect("loads");
    let e = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default())
        .expect_err("the mesh does not parse");
    let text = e.to_string();
    assert!(text.contains("bad.stl") && text.contains("l1"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
