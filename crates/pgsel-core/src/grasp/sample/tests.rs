use std::path::{Path, PathBuf};

use super::*;
use crate::grasp::scene::{parse_scene_text, Format, SceneFile};

fn scene(name: &str) -> SceneFile {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/scenes/{name}.yaml"));
    let text = std::fs::read_to_string(&path).unwrap();
    parse_scene_text(&text, Format::Yaml, &path).unwrap()
}

fn spec(yaml: &str) -> SampleSpec {
    serde_saphyr::from_str(yaml).unwrap()
}

/// `T_CG` as the scene validator builds it from a file's position and quaternion.
fn scene_pose(p: &[Real; 3], q: &[Real; 4]) -> Se3 {
    let u = UnitQuat::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
    Se3::from_quaternion(Vec3::from(*p), &u)
}

/// The file's grasps against the sampled ones, id by id, to `tol`; returns the largest
/// difference and how many numbers matched bit for bit.
fn compare(file: &SceneFile, got: &[SampledGrasp], tol: Real) -> (Real, usize) {
    assert_eq!(file.grasps.len(), got.len());
    let (mut worst, mut exact) = (0.0_f64, 0);
    for (f, g) in file.grasps.iter().zip(got) {
        assert_eq!(f.id.as_deref(), Some(g.id.as_str()));
        let pairs = f
            .position
            .iter()
            .zip(&g.position)
            .chain(f.quaternion.iter().zip(&g.quaternion));
        for (a, b) in pairs {
            worst = worst.max((a - b).abs());
            exact += usize::from(a == b);
        }
        let t = scene_pose(&f.position, &f.quaternion);
        assert!((t.rot - g.t_cg.rot).abs().max() <= tol, "{}", g.id);
        assert!((t.trans - g.t_cg.trans).abs().max() <= tol, "{}", g.id);
    }
    assert!(worst <= tol, "largest difference {worst:e}");
    (worst, exact)
}

#[test]
fn reproduces_cylinder_pick_place() {
    let file = scene("cylinder_pick_place");
    let s = spec(
        "side:
  heights: [-0.03, -0.015, 0, 0.015, 0.03]
  angles: [120, 150, 180, 210, 240]
  rolls: [0]
",
    );
    let got = sample(&s, file.object.shape.as_ref()).unwrap();
    assert_eq!(got.len(), 25);
    let (worst, exact) = compare(&file, &got, 1e-12);
    println!(
        "cylinder_pick_place: largest difference {worst:e}, {exact}/175 numbers bit-identical"
    );
    // The same with the shape in the spec.
    let mut with_shape = s.clone();
    with_shape.shape = Some(SampleShape::Cylinder {
        radius: 0.035,
        height: 0.12,
    });
    assert_eq!(sample(&with_shape, None).unwrap(), got);
}

/// The mug scene reads its 43 grasps from a GPD file that generate_scenes.py writes from
/// these sampled grasps plus seeded detector noise (σ 1.5 mm per axis, σ 1.5° turn): row
/// k of the file is sampled grasp k within 5σ.
#[test]
fn mug_gpd_file_is_the_sampler_plus_noise() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/mug_line_obstacle.yaml");
    let scene = crate::grasp::scene::load_scene(&path).unwrap();
    let angles: Vec<String> = (90..=270).step_by(15).map(|d| d.to_string()).collect();
    let s = spec(&format!(
        "side: {{heights: [-0.02, 0, 0.02], angles: [{}]}}
top: {{yaws: [0, 45, 90, -45]}}
",
        angles.join(", ")
    ));
    let got = sample(&s, scene.object.shape.as_ref()).unwrap();
    assert_eq!(got.len(), 43);
    assert_eq!(got.iter().filter(|g| g.id.starts_with("top-")).count(), 4);
    assert_eq!(scene.grasps.len(), 43);
    let (mut dp, mut da) = (0.0_f64, 0.0_f64);
    for (k, (file, sampled)) in scene.grasps.iter().zip(&got).enumerate() {
        assert_eq!(file.source.as_ref().unwrap().row, k);
        dp = dp.max((file.t_cg.trans - sampled.t_cg.trans).norm());
        let r = file.t_cg.rot * sampled.t_cg.rot.transpose();
        da = da.max(((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos());
    }
    assert!(dp <= 5.0 * 0.0015 * 3f64.sqrt(), "position noise {dp}");
    assert!(da <= 5.0 * 1.5f64.to_radians(), "rotation noise {da}");
    assert!(dp > 1e-4 && da > 1e-3, "the file carries noise");
}

/// Every grasp of a few specs on the three shapes, for the geometric checks.
fn all_shapes() -> Vec<(SampleShape, SampleSpec, Vec<SampledGrasp>)> {
    let cases = [
        "shape: {cylinder: {radius: 0.04, height: 0.1}}
side: {heights: [-0.05, -0.02, 0, 0.05], angles: [0, 37.5, 90, 200, -45], rolls: [0, 30, 90, 180, -90], standoff: 0.01}
top: {yaws: [0, 45, 90, -45, 170], offsets: [[0, 0], [0.01, -0.02]], standoff: 0.005}
bottom: {yaws: [0, 90]}
",
        "shape: {box: {size: [0.1, 0.06, 0.2]}}
side: {heights: [-0.1, 0, 0.05], angles: [0, 90, 180, 270], offsets: [-0.03, 0, 0.02], rolls: [0, 90], standoff: 0.02}
top: {yaws: [0, 90], offsets: [[0, 0], [0.05, -0.03]]}
bottom: {standoff: 0.01}
",
        "shape: {sphere: {radius: 0.05}}
side: {elevations: [-90, -30, 0, 30, 60, 90], angles: [0, 45, 90, 135, 180, 225, 270, 315], rolls: [0, 180], standoff: 0.003}
top: {yaws: [0, 60, 120]}
bottom: {yaws: [10]}
",
    ];
    cases
        .iter()
        .map(|y| {
            let s = spec(y);
            let g = sample(&s, None).unwrap();
            (s.shape.unwrap(), s, g)
        })
        .collect()
}

#[test]
fn counts_ids_and_order() {
    let all = all_shapes();
    let counts: Vec<usize> = all.iter().map(|(_, _, g)| g.len()).collect();
    // cylinder: 4·5·5 + 2·5 + 2; box: 3·4·3·2 + 2·2 + 1; sphere: 6·8·2 + 3 + 1.
    assert_eq!(counts, [100 + 10 + 2, 72 + 4 + 1, 96 + 3 + 1]);
    for (_, _, g) in &all {
        let ids: std::collections::BTreeSet<_> = g.iter().map(|g| &g.id).collect();
        assert_eq!(ids.len(), g.len(), "ids are unique");
    }
    let ids = |k: usize| all[k].2.iter().map(|g| g.id.clone()).collect::<Vec<_>>();
    let cyl = ids(0);
    assert_eq!(
        &cyl[..6],
        [
            "side-h0-a0-r0",
            "side-h0-a0-r30",
            "side-h0-a0-r90",
            "side-h0-a0-r180",
            "side-h0-a0-r-90",
            "side-h0-a37.5-r0"
        ]
    );
    assert_eq!(cyl[100], "top-o0-y0");
    assert_eq!(cyl[109], "top-o1-y170");
    assert_eq!(cyl[111], "bottom-y90");
    let bx = ids(1);
    assert_eq!(
        &bx[..3],
        ["side-h0-a0-o0-r0", "side-h0-a0-o0-r90", "side-h0-a0-o1-r0"]
    );
    assert_eq!(bx[6], "side-h0-a90-o0-r0");
    assert_eq!(bx[76], "bottom-y0");
    let sph = ids(2);
    assert_eq!(
        &sph[..3],
        ["side-e-90-a0-r0", "side-e-90-a0-r180", "side-e-90-a45-r0"]
    );
    assert_eq!(sph[96], "top-y0");
    assert_eq!(fmt_deg(-0.0), "0");
    assert_eq!(fmt_deg(22.5), "22.5");
    assert_eq!(fmt_deg(-45.0), "-45");
}

#[test]
fn deterministic() {
    for (_, s, g) in all_shapes() {
        assert_eq!(sample(&s, None).unwrap(), g);
        // Through a serde round trip of the spec as well.
        let again: SampleSpec = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(sample(&again, None).unwrap(), g);
    }
}

#[test]
fn rotations_are_orthonormal_and_right_handed() {
    for (_, _, grasps) in all_shapes() {
        for g in &grasps {
            let r = g.t_cg.rot;
            assert!(
                (r.transpose() * r - crate::math::Mat3::identity())
                    .abs()
                    .max()
                    < 1e-12,
                "{}",
                g.id
            );
            assert!((r.determinant() - 1.0).abs() < 1e-12, "{}", g.id);
            let qn = g.quaternion.iter().map(|x| x * x).sum::<Real>().sqrt();
            assert!((qn - 1.0).abs() < 1e-12, "{}", g.id);
        }
    }
}

/// Closed-form checks: the TCP sits `standoff` outside the surface, the approach axis
/// (z) points at the axis / face / centre from there, and roll 0 closes the fingers
/// horizontally.
#[test]
fn tcp_on_the_surface_and_approach_into_the_shape() {
    for (shape, s, grasps) in all_shapes() {
        let side_off = s.side.as_ref().map_or(0.0, |x| x.standoff);
        for g in &grasps {
            let p = g.t_cg.trans;
            let z = g.t_cg.rot.column(2).into_owned();
            let y = g.t_cg.rot.column(1).into_owned();
            let close = |a: Real, b: Real| (a - b).abs() < 1e-12;
            let cap = g.id.starts_with("top") || g.id.starts_with("bottom");
            if cap {
                let (c, sign) = if g.id.starts_with("top") {
                    (s.top.as_ref().unwrap(), 1.0)
                } else {
                    (s.bottom.as_ref().unwrap(), -1.0)
                };
                let half = match shape {
                    SampleShape::Cylinder { height, .. } => height / 2.0,
                    SampleShape::Box { size } => size[2] / 2.0,
                    SampleShape::Sphere { radius } => radius,
                };
                assert!(close(p.z, sign * (half + c.standoff)), "{}", g.id);
                assert!(close(z.z, -sign) && close(y.z, 0.0), "{}", g.id);
                continue;
            }
            match shape {
                SampleShape::Cylinder { radius, height } => {
                    let rho = p.x.hypot(p.y);
                    assert!(close(rho, radius + side_off), "{}", g.id);
                    assert!(p.z.abs() <= height / 2.0, "{}", g.id);
                    assert!(
                        close(z.x, -p.x / rho) && close(z.y, -p.y / rho) && close(z.z, 0.0),
                        "{}",
                        g.id
                    );
                }
                SampleShape::Box { size } => {
                    // The face's outward normal is −z; the TCP is half + standoff along it.
                    let n = -z;
                    let axis = if n.x.abs() > 0.5 { 0 } else { 1 };
                    assert!(close(n[axis].abs(), 1.0) && close(n.z, 0.0), "{}", g.id);
                    assert!(close(p.dot(&n), size[axis] / 2.0 + side_off), "{}", g.id);
                    assert!(p[1 - axis].abs() <= size[1 - axis] / 2.0, "{}", g.id);
                    assert!(p.z.abs() <= size[2] / 2.0, "{}", g.id);
                }
                SampleShape::Sphere { radius } => {
                    assert!(close(p.norm(), radius + side_off), "{}", g.id);
                    assert!((z + p / p.norm()).norm() < 1e-12, "{}", g.id);
                }
            }
            if g.id.ends_with("-r0") || g.id.ends_with("-r180") {
                assert!(close(y.z, 0.0), "{}: fingers close horizontally", g.id);
            }
        }
    }
}

/// Roll 180 is generate_scenes.py's `up=True` hand exactly (and roll 0 its `up=False`).
#[test]
fn roll_180_is_up_true() {
    let s = spec("shape: {cylinder: {radius: 0.035, height: 0.12}}\nside: {angles: [120, 195], rolls: [0, 180]}\n");
    let g = sample(&s, None).unwrap();
    for (k, deg) in [120.0_f64, 195.0].iter().enumerate() {
        let phi = deg.to_radians();
        let (c, sn) = (phi.cos(), phi.sin());
        let z = [-c, -sn, 0.0];
        for (j, y) in [[sn, -c, 0.0], [-sn, c, 0.0]].iter().enumerate() {
            let x = cross(*y, z);
            let q = mat_to_quat(x, *y, z);
            let got = &g[2 * k + j];
            for (a, b) in q.iter().zip(&got.quaternion) {
                assert!(
                    (a - b).abs() < 1e-15,
                    "{}: {q:?} vs {:?}",
                    got.id,
                    got.quaternion
                );
            }
        }
    }
}

#[test]
fn lists_of_specs() {
    let one: SampleSpecs =
        serde_saphyr::from_str("shape: {sphere: {radius: 0.05}}\ntop: {}\n").unwrap();
    assert!(matches!(one, SampleSpecs::One(_)));
    assert_eq!(one.sample(None, "grasps_sample").unwrap().len(), 1);
    let two = "- shape: {sphere: {radius: 0.05}}\n  top: {}\n- shape: {box: {size: [0.1, 0.1, 0.1]}}\n  top: {}\n";
    let many: SampleSpecs = serde_saphyr::from_str(two).unwrap();
    let e = many.sample(None, "grasps_sample").unwrap_err();
    assert_eq!(e.field, "grasps_sample[1].id_prefix");
    assert!(
        e.message.contains("top-y0") && e.message.contains("grasps_sample[0]"),
        "{e}"
    );
    let many: SampleSpecs =
        serde_saphyr::from_str(&two.replace("- shape: {box", "- id_prefix: lid-\n  shape: {box"))
            .unwrap();
    let ids: Vec<_> = many
        .sample(None, "grasps_sample")
        .unwrap()
        .into_iter()
        .map(|g| g.id)
        .collect();
    assert_eq!(ids, ["top-y0", "lid-top-y0"]);
    let empty: SampleSpecs = serde_json::from_str("[]").unwrap();
    assert_eq!(
        empty.sample(None, "grasps_sample").unwrap_err().field,
        "grasps_sample"
    );
    let bad =
        serde_saphyr::from_str::<SampleSpecs>("side: {angles: [0], hieghts: [0]}\n").unwrap_err();
    assert!(bad.to_string().contains("hieghts"), "{bad}");
    let bad = serde_json::from_str::<SampleSpecs>("3").unwrap_err();
    assert!(bad.to_string().contains("a grasp sampler spec"), "{bad}");
}

/// Every error path: the field named and the problem said.
#[test]
fn impossible_specs_are_rejected_with_their_field() {
    let cyl = "shape: {cylinder: {radius: 0.04, height: 0.1}}\n";
    let bx = "shape: {box: {size: [0.1, 0.06, 0.2]}}\n";
    let sph = "shape: {sphere: {radius: 0.05}}\n";
    let cases: Vec<(String, Option<ShapeSpec>, &str, &str)> = vec![
        (
            "side: {angles: [0]}\n".into(),
            None,
            "grasps_sample.shape",
            "no shape",
        ),
        (
            "side: {angles: [0]}\n".into(),
            Some(ShapeSpec::Capsule {
                radius: 0.1,
                length: 0.2,
            }),
            "object.shape",
            "capsule",
        ),
        (
            "side: {angles: [0]}\n".into(),
            Some(ShapeSpec::Cylinder {
                radius: -0.1,
                height: 0.2,
            }),
            "object.shape.cylinder.radius",
            "> 0",
        ),
        (
            "shape: {cylinder: {radius: -0.04, height: 0.1}}\nside: {angles: [0]}\n".into(),
            None,
            "grasps_sample.shape.cylinder.radius",
            "> 0",
        ),
        (
            "shape: {cylinder: {radius: 0.04, height: .nan}}\nside: {angles: [0]}\n".into(),
            None,
            "grasps_sample.shape.cylinder.height",
            "NaN",
        ),
        (
            "shape: {box: {size: [0.1, 0, 0.1]}}\ntop: {}\n".into(),
            None,
            "grasps_sample.shape.box.size[1]",
            "> 0",
        ),
        (
            "shape: {sphere: {radius: .inf}}\ntop: {}\n".into(),
            None,
            "grasps_sample.shape.sphere.radius",
            "finite",
        ),
        (cyl.into(), None, "grasps_sample", "nothing to sample"),
        (
            format!("{cyl}side: {{angles: []}}\n"),
            None,
            "grasps_sample.side.angles",
            "empty",
        ),
        (
            format!("{cyl}side: {{angles: [0], heights: []}}\n"),
            None,
            "grasps_sample.side.heights",
            "empty",
        ),
        (
            format!("{cyl}side: {{angles: [0], heights: [0, 0.01, 0.09]}}\n"),
            None,
            "grasps_sample.side.heights[2]",
            "outside the cylinder",
        ),
        (
            format!("{cyl}side: {{angles: [0], heights: [0, .nan]}}\n"),
            None,
            "grasps_sample.side.heights[1]",
            "finite",
        ),
        (
            format!("{cyl}side: {{angles: [0], heights: [0.01, 0.01]}}\n"),
            None,
            "grasps_sample.side.heights[1]",
            "repeat",
        ),
        (
            format!("{cyl}side: {{angles: [0, 90, 360]}}\n"),
            None,
            "grasps_sample.side.angles[2]",
            "same direction as grasps_sample.side.angles[0]",
        ),
        (
            format!("{cyl}side: {{angles: [0, .nan]}}\n"),
            None,
            "grasps_sample.side.angles[1]",
            "finite",
        ),
        (
            format!("{cyl}side: {{angles: [0], rolls: []}}\n"),
            None,
            "grasps_sample.side.rolls",
            "empty",
        ),
        (
            format!("{cyl}side: {{angles: [0], rolls: [-90, 270]}}\n"),
            None,
            "grasps_sample.side.rolls[1]",
            "same direction",
        ),
        (
            format!("{cyl}side: {{angles: [0], standoff: -0.01}}\n"),
            None,
            "grasps_sample.side.standoff",
            ">= 0",
        ),
        (
            format!("{cyl}side: {{angles: [0], elevations: [0]}}\n"),
            None,
            "grasps_sample.side.elevations",
            "only a sphere",
        ),
        (
            format!("{cyl}side: {{angles: [0], offsets: [0]}}\n"),
            None,
            "grasps_sample.side.offsets",
            "only a box",
        ),
        (
            format!("{cyl}top: {{yaws: []}}\n"),
            None,
            "grasps_sample.top.yaws",
            "empty",
        ),
        (
            format!("{cyl}top: {{yaws: [0, 360]}}\n"),
            None,
            "grasps_sample.top.yaws[1]",
            "same direction",
        ),
        (
            format!("{cyl}top: {{standoff: -1}}\n"),
            None,
            "grasps_sample.top.standoff",
            ">= 0",
        ),
        (
            format!("{cyl}top: {{standoff: .nan}}\n"),
            None,
            "grasps_sample.top.standoff",
            "finite",
        ),
        (
            format!("{cyl}top: {{offsets: [[0.03, 0.03]]}}\n"),
            None,
            "grasps_sample.top.offsets[0]",
            "outside the cylinder",
        ),
        (
            format!("{cyl}bottom: {{offsets: []}}\n"),
            None,
            "grasps_sample.bottom.offsets",
            "empty",
        ),
        (
            format!("{cyl}bottom: {{offsets: [[0, .nan]]}}\n"),
            None,
            "grasps_sample.bottom.offsets[0]",
            "finite",
        ),
        (
            format!("{cyl}bottom: {{offsets: [[0, 0.01], [0, 0.01]]}}\n"),
            None,
            "grasps_sample.bottom.offsets[1]",
            "repeat",
        ),
        (
            format!("{bx}side: {{angles: [0, 45]}}\n"),
            None,
            "grasps_sample.side.angles[1]",
            "multiple of 90",
        ),
        (
            format!("{bx}side: {{angles: [0, 90], offsets: [0.04]}}\n"),
            None,
            "grasps_sample.side.offsets[0]",
            "outside the +x face (angle 0)",
        ),
        (
            format!("{bx}side: {{angles: [90], heights: [-0.11]}}\n"),
            None,
            "grasps_sample.side.heights[0]",
            "outside the box",
        ),
        (
            format!("{bx}top: {{offsets: [[0, 0.031]]}}\n"),
            None,
            "grasps_sample.top.offsets[0][1]",
            "outside the box",
        ),
        (
            format!("{sph}side: {{angles: [0], heights: [0]}}\n"),
            None,
            "grasps_sample.side.heights",
            "elevations",
        ),
        (
            format!("{sph}side: {{angles: [0], elevations: [0, 91]}}\n"),
            None,
            "grasps_sample.side.elevations[1]",
            "[-90, 90]",
        ),
        (
            format!("{sph}side: {{angles: [0], elevations: [.nan]}}\n"),
            None,
            "grasps_sample.side.elevations[0]",
            "finite",
        ),
        (
            format!("{sph}top: {{offsets: [[0, 0]]}}\n"),
            None,
            "grasps_sample.top.offsets",
            "poles",
        ),
    ];
    for (yaml, object, field, needle) in cases {
        let s: SampleSpec = serde_saphyr::from_str(&yaml).unwrap_or_else(|e| panic!("{yaml}: {e}"));
        let e = sample(&s, object.as_ref()).unwrap_err();
        assert_eq!(e.field, field, "{yaml}: {e}");
        assert!(
            e.message.contains(needle),
            "{yaml}: '{needle}' missing in: {e}"
        );
        assert!(e.to_string().starts_with(field), "{e}");
    }
    // The root is the caller's: empty for a spec file of its own.
    let s = spec("side: {angles: [0]}\n");
    let e = sample_at(&s, None, "").unwrap_err();
    assert_eq!(e.field, "shape");
    let _ = Path::new("");
}

/// The JSON Schema the scene schema will embed: one spec or a list, every field
/// described.
#[test]
fn schema_describes_every_field() {
    let v = serde_json::to_value(schemars::schema_for!(SampleSpecs)).unwrap();
    assert_eq!(v["anyOf"].as_array().map(Vec::len), Some(2), "{v:#}");
    let defs = v["$defs"].as_object().unwrap();
    for name in ["SampleSpec", "SideSpec", "CapSpec", "SampleShape"] {
        assert!(defs.contains_key(name), "{name} missing: {v:#}");
    }
    for (name, def) in defs {
        for (field, s) in def["properties"].as_object().into_iter().flatten() {
            let d = s["description"].as_str().unwrap_or("");
            assert!(!d.is_empty(), "{name}.{field} has no description");
        }
    }
    assert_eq!(defs["SampleSpec"]["additionalProperties"], false);
}
