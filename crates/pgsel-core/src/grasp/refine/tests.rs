//! `refine`: the search on closed-form functions, the manifolds against the sampler's
//! poses, scene (a) (never worse than the start, the start's score as the ranking's), a
//! gantry scene whose optimum is known in closed form, determinism and the grasp file's
//! round trip through a scene.
use std::path::{Path, PathBuf};

use super::manifold::{Manifold, ManifoldKind, Pose};
use super::nelder_mead::{minimize, Problem};
use super::*;
use crate::collision::ShapeSpec;
use crate::grasp::sample::{sample, SampleSpec};
use crate::grasp::{load_scene, rank, RankOptions};
use crate::spatial::Se3;
use rayon::prelude::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Scene (a) without the approach and retreat: these tests were written on the transport
/// alone, and the paths (on by default since issue 20) block its former best grasp
/// side-h2-a150, the start several of them refine.
fn scene_a() -> Scene {
    let mut s = load_scene(&root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap();
    paths_off(&mut s);
    s
}

fn paths_off(s: &mut Scene) {
    s.params.approach = crate::grasp::scene::PathSpec::OFF;
    s.params.retreat = crate::grasp::scene::PathSpec::OFF;
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-refine-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

type Never = std::convert::Infallible;

#[test]
fn nelder_mead_finds_a_quadratic_minimum_and_respects_bounds() {
    // Minimum at (0.3, -0.2, 0.1) inside the box.
    let f = |x: &[Real]| -> Result<Real, Never> {
        Ok((x[0] - 0.3).powi(2) + 4.0 * (x[1] + 0.2).powi(2) + 9.0 * (x[2] - 0.1).powi(2))
    };
    let x0 = [0.0, 0.0, 0.0];
    let p = Problem {
        x0: &x0,
        f0: f(&x0).unwrap(),
        lower: &[-1.0; 3],
        upper: &[1.0; 3],
        steps: &[0.1; 3],
        budget: 2000,
    };
    let out = minimize(&p, f).unwrap();
    assert!(out.converged, "{out:?}");
    for (x, want) in out.x.iter().zip([0.3, -0.2, 0.1]) {
        assert!((x - want).abs() < 1e-5, "{:?}", out.x);
    }
    // The unconstrained minimum at x = 2 lies outside [-1, 1]: the search ends on the
    // bound, and no trial point leaves the box.
    let mut outside = false;
    let g = |x: &[Real]| -> Result<Real, Never> {
        outside |= x.iter().any(|v| v.abs() > 1.0);
        Ok((x[0] - 2.0).powi(2) + x[1].powi(2))
    };
    let x0 = [0.0, 0.5];
    let p = Problem {
        x0: &x0,
        f0: 4.25,
        lower: &[-1.0; 2],
        upper: &[1.0; 2],
        steps: &[0.2; 2],
        budget: 1000,
    };
    let out = minimize(&p, g).unwrap();
    assert!(!outside);
    assert!(
        (out.x[0] - 1.0).abs() < 1e-9 && out.x[1].abs() < 1e-4,
        "{out:?}"
    );
}

#[test]
fn nelder_mead_keeps_the_start_and_the_budget() {
    // Rosenbrock's valley from (-1.2, 1): a budget of 40 stops it early; the value never
    // exceeds the start's, and the evaluations never exceed the budget.
    let f = |x: &[Real]| -> Result<Real, Never> {
        Ok(100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2))
    };
    let x0 = [-1.2, 1.0];
    let f0 = f(&x0).unwrap();
    for budget in [0, 1, 2, 40, 5000] {
        let p = Problem {
            x0: &x0,
            f0,
            lower: &[-5.0; 2],
            upper: &[5.0; 2],
            steps: &[0.1; 2],
            budget,
        };
        let out = minimize(&p, f).unwrap();
        assert!(out.evaluations <= budget);
        assert!(out.f <= f0);
        assert_eq!(out.f, f(&out.x).unwrap());
        if budget == 5000 {
            assert!(
                (out.x[0] - 1.0).abs() < 1e-3 && (out.x[1] - 1.0).abs() < 2e-3,
                "{out:?}"
            );
        }
        // Deterministic.
        assert_eq!(minimize(&p, f).unwrap(), out);
    }
    // A start surrounded by +inf: nothing is accepted, the start is returned.
    let inf = |x: &[Real]| -> Result<Real, Never> {
        Ok(if x == [0.0, 0.0] { 0.0 } else { Real::INFINITY })
    };
    let p = Problem {
        x0: &[0.0, 0.0],
        f0: 0.0,
        lower: &[-1.0; 2],
        upper: &[1.0; 2],
        steps: &[0.1; 2],
        budget: 500,
    };
    let out = minimize(&p, inf).unwrap();
    assert_eq!((out.x.clone(), out.f), (vec![0.0, 0.0], 0.0));
}

fn close(a: &Se3, b: &Se3, tol: Real) -> bool {
    (a.trans - b.trans).norm() < tol && (a.rot - b.rot).abs().max() < tol
}

#[test]
fn sampled_grasps_lie_on_their_manifolds() {
    let spec = |s: &str| -> SampleSpec { serde_json::from_str(s).unwrap() };
    let cases = [
        (
            r#"{"shape": {"cylinder": {"radius": 0.035, "height": 0.12}},
                "side": {"heights": [-0.03, 0.01], "angles": [0, 150, 200], "rolls": [0, 30, 180]},
                "top": {"yaws": [0, 40], "offsets": [[0.01, -0.02]]},
                "bottom": {"yaws": [70]}}"#,
            ShapeSpec::Cylinder {
                radius: 0.035,
                height: 0.12,
            },
        ),
        (
            r#"{"shape": {"box": {"size": [0.06, 0.1, 0.14]}},
                "side": {"heights": [0.02], "angles": [0, 90, 180, 270], "offsets": [-0.01, 0.02], "rolls": [0, 45]},
                "top": {"yaws": [0, 30], "offsets": [[0.01, 0.02]]}}"#,
            ShapeSpec::Box {
                size: [0.06, 0.1, 0.14],
            },
        ),
        (
            r#"{"shape": {"sphere": {"radius": 0.04}},
                "side": {"elevations": [-30, 0, 60], "angles": [10, 200], "rolls": [0, 90]}}"#,
            ShapeSpec::Sphere { radius: 0.04 },
        ),
    ];
    for (text, shape) in cases {
        for g in sample(&spec(text), None).unwrap() {
            let (m, proj) = Manifold::new(Some(&shape), &g.t_cg, 0.01, 0.1).unwrap();
            assert!(!proj.moved(), "{}: {proj:?}", g.id);
            let back = m.pose(&proj.x).unwrap().se3();
            assert!(
                close(&back, &g.t_cg, 1e-12),
                "{}: {back:?} vs {:?}",
                g.id,
                g.t_cg
            );
            let kind = match (&shape, g.id.starts_with("side")) {
                (ShapeSpec::Cylinder { .. }, true) => ManifoldKind::CylinderSide,
                (ShapeSpec::Cylinder { .. }, false) => ManifoldKind::CylinderCap,
                (ShapeSpec::Box { .. }, _) => ManifoldKind::BoxFace,
                _ => ManifoldKind::Sphere,
            };
            assert_eq!(m.kind, kind, "{}", g.id);
        }
    }
    // Every point of the cylinder side manifold is a side grasp: the TCP on the surface
    // (radius from the axis), approaching the axis horizontally, the closing line
    // horizontal... turned by the roll.
    let shape = ShapeSpec::Cylinder {
        radius: 0.035,
        height: 0.12,
    };
    let g = &sample(
        &spec(r#"{"shape": {"cylinder": {"radius": 0.035, "height": 0.12}}, "side": {"angles": [150]}}"#),
        None,
    )
    .unwrap()[0];
    let (m, _) = Manifold::new(Some(&shape), &g.t_cg, 0.01, 0.1).unwrap();
    for x in [[0.02, 1.0, 0.0], [-0.05, -2.0, 0.7]] {
        let t = m.pose(&x).unwrap().se3();
        assert!((t.trans.x.hypot(t.trans.y) - 0.035).abs() < 1e-15);
        assert!((t.trans.z - x[0]).abs() < 1e-15);
        let z = t.rot.column(2);
        let towards = -Vec3::new(t.trans.x, t.trans.y, 0.0).normalize();
        assert!((z - towards).norm() < 1e-12);
        // The roll: roll 0 has the hand's x axis straight down (x₀ = −e_z), so the
        // closing line rises by −sin(ρ)·(x₀·e_z) = sin ρ.
        assert!((t.rot[(2, 1)] - x[2].sin()).abs() < 1e-12, "{t:?}");
    }
}

use crate::math::Vec3;

#[test]
fn off_manifold_starts_are_projected() {
    let shape = ShapeSpec::Cylinder {
        radius: 0.035,
        height: 0.12,
    };
    let g = &sample(
        &serde_json::from_str(
            r#"{"shape": {"cylinder": {"radius": 0.035, "height": 0.12}}, "side": {"heights": [0.01], "angles": [150], "rolls": [20]}}"#,
        )
        .unwrap(),
        None,
    )
    .unwrap()[0];
    // Tilted by 5 degrees about the hand's x and 3 mm inside the surface.
    let tilt = nalgebra::Rotation3::from_axis_angle(&Vec3::x_axis(), 5f64.to_radians());
    let k = 0.032 / 0.035;
    let p = g.t_cg.trans;
    let moved = Se3::new(g.t_cg.rot * tilt.matrix(), Vec3::new(p.x * k, p.y * k, p.z));
    let (m, proj) = Manifold::new(Some(&shape), &moved, 0.01, 0.1).unwrap();
    assert!(proj.moved());
    assert!((proj.angle - 5f64.to_radians()).abs() < 1e-9, "{proj:?}");
    assert!((proj.position - 0.003).abs() < 1e-12, "{proj:?}");
    // Projected onto the original sampled grasp.
    let back = m.pose(&proj.x).unwrap().se3();
    assert!(close(&back, &g.t_cg, 1e-12));
}

#[test]
fn the_neighbourhood_keeps_the_closing_line_through_the_object() {
    let shape = ShapeSpec::Capsule {
        radius: 0.02,
        length: 0.1,
    };
    // The TCP on the capsule's axis, closing along y: the line crosses the capsule
    // (radius 2 cm) while the TCP stays within 2 cm of the axis across it.
    let t = Se3::new(
        *nalgebra::Rotation3::from_axis_angle(&Vec3::y_axis(), -std::f64::consts::FRAC_PI_2)
            .matrix(),
        Vec3::new(0.0, 0.0, 0.0),
    );
    let (m, proj) = Manifold::new(Some(&shape), &t, 0.05, 0.2).unwrap();
    assert_eq!(m.kind, ManifoldKind::Neighbourhood);
    assert!(!proj.moved());
    assert!(m.pose(&[0.015, 0.0, 0.0, 0.0, 0.0, 0.0]).is_some());
    // 2.5 cm along x: the closing line (along y) passes 2.5 cm from the axis.
    assert!(m.pose(&[0.025, 0.0, 0.0, 0.0, 0.0, 0.0]).is_none());
    // Along y (the closing line itself): still through it.
    assert!(m.pose(&[0.0, 0.045, 0.0, 0.0, 0.0, 0.0]).is_some());
    // Beyond the radii: outside.
    assert!(m.pose(&[0.0, 0.0, 0.06, 0.0, 0.0, 0.0]).is_none());
    assert!(m.pose(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.25]).is_none());
    let _ = Pose::of(&t);
}

fn refine_in(scene: &Scene, grasp: StartGrasp, budget: usize) -> RefineReport {
    refine(
        scene,
        &RefineOptions {
            grasp,
            budget,
            ..RefineOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn scene_a_every_feasible_start_is_kept_or_improved() {
    let scene = scene_a();
    let ranked = rank(&scene, &RankOptions::default()).unwrap();
    let feasible: Vec<usize> = (0..scene.grasps.len())
        .filter(|&g| ranked.grasps[g].feasible)
        .collect();
    assert_eq!(feasible.len(), 20);
    let reports: Vec<RefineReport> = feasible
        .par_iter()
        .map(|&g| refine_in(&scene, StartGrasp::Id(scene.grasps[g].id.clone()), 120))
        .collect();
    let mut improved = Vec::new();
    for (&g, r) in feasible.iter().zip(&reports) {
        let start = r.start.as_ref().unwrap();
        // The start scores exactly as the ranking scored it (frozen μ, σ = the list's).
        assert_eq!(start.score, ranked.grasps[g].score, "{}", r.message);
        assert_eq!(start.costs, ranked.grasps[g].costs);
        let m = r.manifold.as_ref().unwrap();
        assert_eq!(m.kind, ManifoldKind::CylinderSide);
        assert!(!m.projected, "{m:?}");
        let refined = r.refined.as_ref().unwrap();
        let (s0, s1) = (start.score.unwrap(), refined.score.unwrap());
        assert!(s1 <= s0, "{}: {s1} > {s0}", r.message);
        assert!(r.search.evaluations <= 120);
        assert_eq!(r.improvement, Some(s0 - s1));
        if s1 < s0 {
            assert_eq!(r.status, RefineStatus::Improved);
            improved.push((scene.grasps[g].id.clone(), s0 - s1));
        } else {
            assert_eq!(r.status, RefineStatus::Kept);
        }
    }
    eprintln!(
        "scene (a), budget 120: {} of 20 starts improved: {improved:?}",
        improved.len()
    );
    assert!(improved.len() >= 10, "{improved:?}");
    // The best grasp improves (it is listed on a 15 mm / 30 degree grid).
    let best = ranked.best.unwrap();
    assert!(improved.iter().any(|(id, _)| *id == scene.grasps[best].id));
}

#[test]
fn refine_is_deterministic_on_one_and_two_threads() {
    let scene = scene_a();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| refine_in(&scene, StartGrasp::Best, 60))
    };
    let a = run(1);
    let b = run(2);
    let c = run(2);
    assert_eq!(a.to_json_string(), b.to_json_string());
    assert_eq!(b.to_json_string(), c.to_json_string());
}

#[test]
fn bad_options_and_infeasible_starts() {
    let scene = scene_a();
    let e = refine(
        &scene,
        &RefineOptions {
            grasp: StartGrasp::Id("nope".into()),
            ..RefineOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("no grasp 'nope'"), "{e}");
    assert!(e.to_string().contains("side-h0-a120"), "{e}");
    for (budget, pr) in [
        (0, 0.01),
        (MAX_BUDGET + 1, 0.01),
        (10, -1.0),
        (10, Real::NAN),
    ] {
        let o = RefineOptions {
            budget,
            position_radius: pr,
            ..RefineOptions::default()
        };
        assert!(refine(&scene, &o).is_err());
    }
    // side-h1-a180 fails IK: reported, no search, no refined grasp.
    let r = refine_in(&scene, StartGrasp::Id("side-h1-a180".into()), 50);
    assert_eq!(r.status, RefineStatus::InfeasibleStart);
    assert!(r.refined.is_none() && r.manifold.is_none());
    assert!(r.message.contains("infeasible"), "{}", r.message);
    assert!(r.grasp_file(false).is_none());
    assert_eq!(r.search.evaluations, 1);
}

/// Scene (a) with its grasps replaced by `grasps_file` (the paths off, as [`scene_a`]).
fn scene_from_grasp_file(dir: &Path, file: &str) -> Scene {
    let text =
        std::fs::read_to_string(root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap();
    let mut out = String::new();
    let mut in_grasps = false;
    for line in text.lines() {
        if line.starts_with("grasps:") {
            in_grasps = true;
            out.push_str(&format!("grasps_file: {{format: pgsel, path: {file}}}\n"));
            continue;
        }
        if in_grasps && line.starts_with("  ") {
            continue;
        }
        in_grasps = false;
        out.push_str(line);
        out.push('\n');
    }
    let path = dir.join("scene.yaml");
    std::fs::write(&path, out).unwrap();
    let mut s = load_scene(&path).unwrap();
    paths_off(&mut s);
    s
}

#[test]
fn the_grasp_file_round_trips_through_a_scene() {
    let scene = scene_a();
    let r = refine_in(&scene, StartGrasp::Best, 80);
    assert_eq!(r.status, RefineStatus::Improved);
    let refined = r.refined.clone().unwrap();
    let dir = tmp_dir("roundtrip");
    for (name, json) in [("refined.yaml", false), ("refined.json", true)] {
        std::fs::write(dir.join(name), r.grasp_file(json).unwrap()).unwrap();
        let s = scene_from_grasp_file(&dir, name);
        assert_eq!(s.grasps.len(), 1);
        assert_eq!(s.grasps[0].id, "side-h2-a150-refined");
        assert_eq!(
            s.grasps[0].t_cg,
            Pose {
                position: refined.position,
                quaternion: refined.quaternion
            }
            .se3()
        );
        let ranked = rank(&s, &RankOptions::default()).unwrap();
        let g = &ranked.grasps[0];
        assert!(g.feasible);
        // The same costs, bit for bit (a one-grasp list has other μ and σ).
        let b = refined.branch.unwrap();
        assert_eq!(g.branches.list[b].costs, refined.costs, "{name}");
    }
}

/// The gantry of `tests/data/gantry.urdf` (a spherical wrist whose links' masses all sit
/// at the wrist centre) holding a 1 kg cylinder whose axis is horizontal (`C`'s z along
/// the world's x), lifted straight up with a fixed orientation. The wrist joints then
/// carry only the payload's moment about the wrist centre `o`, `(c − o) × m(g + a)`,
/// with the force vertical at every sample; the prismatic joints carry forces that do
/// not depend on the grasp. So with torque the only weighted objective, the score is
/// smallest exactly where the wrist centre is straight above (or below) the object's
/// centre: on the side manifold, height 0 and angle 90° (the TCP on top), for any roll.
fn gantry_scene(dir: &Path) -> Scene {
    let urdf = root().join("tests/data/gantry.urdf");
    let text = format!(
        r#"
robot:
  urdf: {urdf}
  tcp: tool
  tcp_offset: {{position: [0, 0, -0.1], quaternion: [0, 1, 0, 0]}}
  seed: [0.5, 0, 0.33, 0, 0, 0]
object:
  mass: 1.0
  inertia: {{ixx: 1.0e-3, iyy: 1.0e-3, izz: 5.0e-4}}
  shape: {{cylinder: {{radius: 0.03, height: 0.12}}}}
trajectory:
  dt: 0.05
  profile: min_jerk
  keyframes:
    - {{t: 0.0, position: [0.5, 0.0, 0.2], quaternion: [0.5, 0.5, 0.5, 0.5]}}
    - {{t: 2.0, position: [0.5, 0.0, 0.45], quaternion: [0.5, 0.5, 0.5, 0.5]}}
grasps_sample:
  side: {{heights: [-0.03, 0.02], angles: [55, 75, 115, 130]}}
weights: {{collision: 0, torque: 1, safety: 0, manipulability: 0}}
params:
  ik: {{branches: 1}}
"#,
        urdf = urdf.display()
    );
    let path = dir.join("gantry.yaml");
    std::fs::write(&path, text).unwrap();
    load_scene(&path).unwrap()
}

#[test]
fn the_gantry_scene_refines_to_its_closed_form_optimum() {
    let dir = tmp_dir("gantry");
    let scene = gantry_scene(&dir);
    let ranked = rank(&scene, &RankOptions::default()).unwrap();
    assert!(
        ranked.grasps.iter().all(|g| g.feasible),
        "{:?}",
        ranked.grasps[0].reason
    );
    for start in ["side-h1-a75", "side-h0-a130", "side-h1-a55"] {
        let r = refine_in(&scene, StartGrasp::Id(start.into()), 400);
        assert_eq!(r.status, RefineStatus::Improved, "{}", r.message);
        let x = r.refined.as_ref().unwrap().parameters.clone().unwrap();
        let (h, phi) = (x[0], x[1].to_degrees().rem_euclid(360.0));
        eprintln!(
            "gantry from {start}: height {h:.3e} m, angle {phi:.5} deg ({} evaluations)",
            r.search.evaluations
        );
        // Within the manifold's tolerance: 0.5 mm in height, 0.1 degree in angle.
        assert!(h.abs() < 5e-4, "{start}: height {h}");
        assert!((phi - 90.0).abs() < 0.1, "{start}: angle {phi}");
    }
}

#[test]
fn an_off_manifold_start_is_projected_and_still_never_worse() {
    // Scene (a) with one more grasp: side-h2-a150 tilted 4 degrees about its x axis and
    // 2 mm inside the surface, as a detector might give it (the manifold keeps a start's
    // standoff outside the surface, and puts a start inside it on the surface).
    let scene = scene_a();
    let g = scene
        .grasps
        .iter()
        .find(|g| g.id == "side-h2-a150")
        .unwrap();
    let tilt = nalgebra::Rotation3::from_axis_angle(&Vec3::x_axis(), 4f64.to_radians());
    let p = g.t_cg.trans * (0.033 / 0.035);
    let pose = Pose::new(p, &(g.t_cg.rot * tilt.matrix()));
    let list = |v: &[Real]| {
        let s: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", s.join(", "))
    };
    let text = std::fs::read_to_string(root().join("assets/scenes/cylinder_pick_place.yaml"))
        .unwrap()
        .replace(
            "obstacles:",
            &format!(
                "  - {{id: tilted, position: {}, quaternion: {}}}\nobstacles:",
                list(&pose.position),
                list(&pose.quaternion)
            ),
        );
    let dir = tmp_dir("tilted");
    let path = dir.join("scene.yaml");
    std::fs::write(&path, text).unwrap();
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.grasps.len(), 26);
    let r = refine_in(&scene, StartGrasp::Id("tilted".into()), 60);
    let m = r.manifold.as_ref().unwrap();
    assert!(m.projected);
    assert!((m.projection_distance - 0.002).abs() < 1e-9, "{m:?}");
    assert!(
        (m.projection_angle - 4f64.to_radians()).abs() < 1e-9,
        "{m:?}"
    );
    let projected = r.projected_start.as_ref().unwrap();
    // Projected onto side-h2-a150's pose (height 0, angle 150 degrees, roll 0).
    let x = projected.parameters.as_ref().unwrap();
    assert!(x[0].abs() < 1e-12 && (x[1].to_degrees() - 150.0).abs() < 1e-9 && x[2].abs() < 1e-9);
    let s0 = r.start.as_ref().unwrap().score.unwrap();
    let s1 = r.refined.as_ref().unwrap().score.unwrap();
    assert!(s1 <= s0 && s1 <= projected.score.unwrap_or(Real::INFINITY));
    assert!(r.search.evaluations <= 60);
}

#[test]
fn sphere_and_box_objects_refine_on_their_manifolds() {
    let text =
        std::fs::read_to_string(root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap();
    let cylinder = "shape: {cylinder: {radius: 0.035, height: 0.12}}";
    assert!(text.contains(cylinder));
    let dir = tmp_dir("shapes");
    // A sphere through the cylinder grasps' TCPs at height 0 (they lie on it), a box
    // inside the cylinder (the a150 grasps 5.3 mm off its -x face, 30 degrees off its
    // normal: projected onto the face at that standoff).
    for (name, shape, kind, projected) in [
        (
            "sphere",
            "shape: {sphere: {radius: 0.035}}",
            ManifoldKind::Sphere,
            false,
        ),
        (
            "box",
            "shape: {box: {size: [0.05, 0.05, 0.1]}}",
            ManifoldKind::BoxFace,
            true,
        ),
    ] {
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, text.replace(cylinder, shape)).unwrap();
        let mut scene = load_scene(&path).unwrap();
        paths_off(&mut scene);
        let r = refine_in(&scene, StartGrasp::Id("side-h2-a150".into()), 60);
        let m = r.manifold.as_ref().unwrap();
        assert_eq!(m.kind, kind, "{name}");
        assert_eq!(m.projected, projected, "{name}: {m:?}");
        if projected {
            assert!(
                (m.projection_angle - 30f64.to_radians()).abs() < 1e-9,
                "{m:?}"
            );
        }
        let s0 = r.start.as_ref().unwrap().score.unwrap();
        let s1 = r.refined.as_ref().unwrap().score.unwrap();
        assert!(s1 <= s0, "{name}: {}", r.message);
        eprintln!("{name}: {}", r.message);
    }
}
