//! The reader against urdf-rs's own (`urdf_rs::read_from_string`, an independent XML
//! pipeline): the same `urdf_rs::Robot` to the last bit (their `Debug` texts, which
//! print every number exactly) on the bundled Panda, on documents that exercise every
//! element and version rule, and on every URDF of example-robot-data.
#![allow(clippy::unwrap_used)]

use super::read;

fn same_as_urdf_rs(text: &str, what: &str) {
    let theirs = urdf_rs::read_from_string(text)
        .unwrap_or_else(|e| panic!("{what}: urdf-rs refuses it: {e}"));
    let ours = read(text, what).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(format!("{ours:?}"), format!("{theirs:?}"), "{what}");
}

const EVERY_ELEMENT: &str = r#"<?xml version="1.0"?>
<!-- a comment -->
<robot name="every" VERSION>
  <material name="blue"><color rgba="0 0 0.8 1"/></material>
  <material name="tex"><texture filename="t.png"/></material>
  <link name="base">
    <visual name="v0"><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/>
      <geometry><box size="0.1 0.2 0.3"/></geometry><material name="blue"/></visual>
    <collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
    <collision name="c1"><origin xyz="0 0 1"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="l1">
    <inertial><origin xyz="0.01 0 0.02" QUAT/><mass value="1.5"/>
      <inertia ixx="0.1" ixy="-0.001" ixz="0.002" iyy="0.2" iyz="0.003" izz="0.3"/></inertial>
    <collision><geometry><mesh filename="package://pkg/m.stl" scale="0.001 0.001 0.001"/></geometry></collision>
    <collision><geometry><mesh filename="m.dae"/></geometry></collision>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision>
  </link>
  <link name="l2"/>
  <link name="l3"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 1.5707963267948966"/>
    <parent link="base"/><child link="l1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175" acceleration="15" jerk="7500"/>
    <dynamics damping="0.1"/><calibration rising="0.5"/>
    <safety_controller soft_lower_limit="-2.8" k_position="100" k_velocity="40"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>
    <limit upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="j3" type="continuous">
    <origin xyz="0.1 0 0"/><parent link="l2"/><child link="l3"/>
    <mimic joint="j1" multiplier="-1" offset="0.25"/>
  </joint>
  <unknown_element attr="x"><nested/></unknown_element>
</robot>
"#;

#[test]
fn every_element_every_version_as_urdf_rs() {
    for version in [
        "",
        r#"version="1.0""#,
        r#"version="1.1""#,
        r#"version=" 1.2 ""#,
        r#"version="x""#,
    ] {
        for quat in [
            "",
            r#"quat_xyzw="0.1 0.2 0.3 0.9""#,
            r#"quat_xyzw="0 0.7071067811865476 0 0.7071067811865476""#,
        ] {
            let text = EVERY_ELEMENT
                .replace("VERSION", version)
                .replace("QUAT", quat);
            same_as_urdf_rs(&text, &format!("every element, {version} {quat}"));
        }
    }
}

#[test]
fn bundled_panda_as_urdf_rs() {
    same_as_urdf_rs(crate::model::PANDA_URDF, "builtin:panda");
}

#[test]
fn refusals_name_the_element_and_line() {
    let cases: &[(&str, &[&str])] = &[
        ("<robot><link name=\"a\"/><joint name=\"j\" type=\"hinge\"><parent link=\"a\"/><child link=\"a\"/></joint></robot>", &["joint 'j'", "unknown joint type 'hinge'"]),
        ("<robot><link name=\"a\"/><joint name=\"j\" type=\"fixed\"><child link=\"a\"/></joint></robot>", &["joint 'j'", "missing <parent>"]),
        ("<robot><link name=\"a\"/><joint name=\"j\" type=\"fixed\"><origin/><origin/><parent link=\"a\"/><child link=\"a\"/></joint></robot>", &["joint 'j'", "more than one <origin>"]),
        ("<robot><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"a\"/><limit lower=\"0\"/></joint></robot>", &["joint 'j' <limit>", "velocity"]),
        ("<robot>\n<link name=\"a\"><collision><geometry/></collision></link></robot>", &["link 'a' <collision> #0", "line 2", "no shape"]),
        ("<robot><link name=\"a\"><collision><geometry><cone radius=\"1\"/></geometry></collision></link></robot>", &["unknown shape <cone>"]),
        ("<robot><link name=\"a\"><collision><geometry><box size=\"1 1 1\"/><sphere radius=\"1\"/></geometry></collision></link></robot>", &["more than one shape"]),
        ("<robot version=\"1.2\"><link name=\"a\"><collision><geometry><sphere radius=\"0\"/></geometry></collision></link></robot>", &["positive finite"]),
        ("<robot version=\"1.2\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"a\"/><limit lower=\"1\" upper=\"0\"/></joint></robot>", &["joint 'j' <limit>", "smaller than lower"]),
        ("<robot version=\"1.1\"><link name=\"a\"><inertial><origin rpy=\"0 0 0\" quat_xyzw=\"0 0 0 1\"/><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link></robot>", &["both rpy and quat_xyzw"]),
        ("<robot><link name=\"a\"><inertial><mass value=\"1\"/></inertial></link></robot>", &["link 'a' <inertial>", "missing <inertia>"]),
        ("<robot><link/></robot>", &["robot <link>", "name"]),
        ("<notarobot/>", &["root element is <notarobot>"]),
        ("<robot><link name=\"a\"></robot>", &["t.urdf"]),
    ];
    for (text, needles) in cases {
        let e = read(text, "t.urdf").map(|_| ()).unwrap_err().to_string();
        for n in *needles {
            assert!(e.contains(n), "{text}: error {e:?} should mention {n:?}");
        }
    }
}

/// example-robot-data's `robots` directory, from `PGSEL_ERD_DIR` (it or a directory
/// above it); required when `PGSEL_REQUIRE_REFERENCES=1`.
fn erd_robots() -> Option<std::path::PathBuf> {
    let found = std::env::var("PGSEL_ERD_DIR").ok().and_then(|d| {
        let p = std::path::PathBuf::from(d);
        [p.join("robots"), p]
            .into_iter()
            .find(|c| c.join("ur_description/urdf/ur5_robot.urdf").is_file())
    });
    if found.is_none() {
        assert!(
            std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() != Ok("1"),
            "PGSEL_REQUIRE_REFERENCES=1 but example-robot-data was not found (set PGSEL_ERD_DIR)"
        );
        eprintln!("example-robot-data not found (set PGSEL_ERD_DIR): skipped");
    }
    found
}

fn urdfs(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            urdfs(&p, out);
        } else if p.extension().is_some_and(|x| x == "urdf") {
            out.push(p);
        }
    }
}

#[test]
fn every_example_robot_data_urdf_as_urdf_rs() {
    let Some(dir) = erd_robots() else { return };
    let mut files = Vec::new();
    urdfs(&dir, &mut files);
    files.sort();
    assert!(
        files.len() >= 40,
        "only {} URDFs under {}",
        files.len(),
        dir.display()
    );
    let mut compared = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let what = f.display().to_string();
        match urdf_rs::read_from_string(&text) {
            Ok(_) => {
                same_as_urdf_rs(&text, &what);
                compared += 1;
            }
            Err(e) => assert!(
                read(&text, &what).is_err(),
                "{what}: urdf-rs refuses it ({e}), we read it"
            ),
        }
    }
    assert!(
        compared >= 40,
        "only {compared} of {} compared",
        files.len()
    );
}
