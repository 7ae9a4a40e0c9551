//! Collision field (issue 4): closed forms, identities, coal references, error paths.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use pgsel_core::algorithm::forward_kinematics;
use pgsel_core::collision::{
    distance, distance_warm, load_mesh_hull, load_mesh_vertices, shape_from_spec, CollisionOptions,
    CollisionWorld, ConvexShape, ObjectShape, ObstacleSpec, ShapeSpec, WarmStart, GJK_TOLERANCE,
    SMOOTH_GJK_PRECISION,
};
use pgsel_core::io::{urdf, ModelOptions};
use pgsel_core::math::{Mat3, Real, UnitQuat, Vec3};
use pgsel_core::model::GeometryModel;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rot(axis: [Real; 3], angle: Real) -> Mat3 {
    *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vec3::from(axis)), angle)
        .matrix()
}

fn random_pose(rng: &mut ChaCha8Rng, spread: Real) -> Se3 {
    let q = UnitQuat::from_quaternion(nalgebra::Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ));
    let t = Vec3::new(
        rng.random_range(-spread..spread),
        rng.random_range(-spread..spread),
        rng.random_range(-spread..spread),
    );
    Se3::from_quaternion(t, &q)
}

fn d(a: &ConvexShape, pa: &Se3, b: &ConvexShape, pb: &Se3) -> Real {
    distance(a, pa, b, pb).unwrap().distance
}

fn tetra_hull() -> ConvexShape {
    ConvexShape::hull(&[
        Vec3::new(0.1, 0.0, -0.05),
        Vec3::new(-0.05, 0.09, -0.05),
        Vec3::new(-0.05, -0.09, -0.05),
        Vec3::new(0.0, 0.0, 0.12),
        Vec3::new(0.0, 0.0, 0.0),
    ])
    .unwrap()
}

fn all_kinds() -> Vec<ConvexShape> {
    vec![
        ConvexShape::sphere(0.07).unwrap(),
        ConvexShape::capsule(0.04, 0.2).unwrap(),
        ConvexShape::cuboid([0.2, 0.1, 0.3]).unwrap(),
        ConvexShape::cylinder(0.05, 0.25).unwrap(),
        tetra_hull(),
    ]
}

#[test]
fn sphere_box_closed_form() {
    let b = ConvexShape::cuboid([2.0, 1.0, 0.5]).unwrap();
    let s = ConvexShape::sphere(0.1).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..20 {
        // The same local placements under any rigid motion of the pair.
        let m = random_pose(&mut rng, 2.0);
        let face = Vec3::new(1.5, 0.2, 0.0); // facing the +x face: 0.5 out
        let corner = Vec3::new(1.3, 0.8, 0.5); // beyond the (+x, +y, +z) corner
        let inside = Vec3::new(0.9, 0.1, 0.0);
        let ds = d(&s, &m.mul(&Se3::from_translation(face)), &b, &m);
        assert!((ds - 0.4).abs() < 1e-14, "{ds}");
        let dc = d(&s, &m.mul(&Se3::from_translation(corner)), &b, &m);
        let expected = (0.3f64 * 0.3 + 0.3 * 0.3 + 0.25 * 0.25).sqrt() - 0.1;
        assert!((dc - expected).abs() < 1e-14, "{dc} vs {expected}");
        let r = distance(&s, &m.mul(&Se3::from_translation(inside)), &b, &m).unwrap();
        assert_eq!(r.distance, 0.0);
        assert!(r.penetrating);
    }
}

#[test]
fn capsule_capsule_closed_form() {
    let a = ConvexShape::capsule(0.05, 0.4).unwrap();
    let b = ConvexShape::capsule(0.03, 0.6).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..20 {
        let m = random_pose(&mut rng, 1.0);
        // Parallel, side by side: 1.0 apart.
        let pb = Se3::from_translation(Vec3::new(1.0, 0.0, 0.1));
        assert!((d(&a, &m, &b, &m.mul(&pb)) - (1.0 - 0.08)).abs() < 1e-14);
        // Crossed (b along x), 0.7 above a's top end.
        let pb = Se3::new(
            rot([0.0, 1.0, 0.0], std::f64::consts::FRAC_PI_2),
            Vec3::new(0.1, 0.0, 0.2 + 0.7),
        );
        assert!((d(&a, &m, &b, &m.mul(&pb)) - (0.7 - 0.08)).abs() < 1e-14);
        // End to end along z: gap between the segment ends 0.5.
        let pb = Se3::from_translation(Vec3::new(0.0, 0.0, 0.2 + 0.5 + 0.3));
        assert!((d(&a, &m, &b, &m.mul(&pb)) - (0.5 - 0.08)).abs() < 1e-14);
        // Skew segments whose closest points are interior: x-axis line at z = 0 vs a
        // y-parallel segment at z = 0.4.
        let pb = Se3::new(
            rot([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2),
            Vec3::new(0.0, 0.05, 0.0),
        );
        let pa = Se3::new(
            rot([0.0, 1.0, 0.0], std::f64::consts::FRAC_PI_2),
            Vec3::new(0.0, 0.0, 0.4),
        );
        assert!((d(&a, &m.mul(&pa), &b, &m.mul(&pb)) - (0.4 - 0.08)).abs() < 1e-14);
    }
}

#[test]
fn box_box_closed_form() {
    let a = ConvexShape::cuboid([1.0, 1.0, 1.0]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let m = random_pose(&mut rng, 1.0);
        // Face to face.
        let pb = Se3::from_translation(Vec3::new(1.3, 0.2, -0.1));
        assert!((d(&a, &m, &a, &m.mul(&pb)) - 0.3).abs() < 1e-12);
        // Vertex to vertex along the diagonal.
        let pb = Se3::from_translation(Vec3::new(1.5, 1.5, 1.5));
        assert!((d(&a, &m, &a, &m.mul(&pb)) - 0.75f64.sqrt()).abs() < 1e-12);
        // An edge of b (turned 45° about z) facing a's +x face.
        let pb = Se3::new(
            rot([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_4),
            Vec3::new(1.5, 0.0, 0.0),
        );
        let expected = 1.5 - 0.5f64.sqrt() - 0.5;
        assert!((d(&a, &m, &a, &m.mul(&pb)) - expected).abs() < 1e-12);
        let _ = expected;
        // Along the x-y diagonal, b turned 45° about z: b's vertical edge, sqrt(0.5) from
        // its centre, faces a's vertical edge at (0.5, 0.5).
        let r = rot([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_4);
        let pb = Se3::new(r, Vec3::new(1.5, 1.5, 0.0));
        // Turned 45°, b shows a face to a's vertical corner edge: centres 4.5^0.5 apart
        // along the diagonal, a reaches 0.5^0.5 along it, b 0.5.
        let gap = 4.5f64.sqrt() - 0.5f64.sqrt() - 0.5;
        assert!((d(&a, &m, &a, &m.mul(&pb)) - gap).abs() < 1e-12);
    }
}

#[test]
fn cylinder_closed_form() {
    // Against a sphere (closed form) and a box (GJK), placements with known answers.
    let c = ConvexShape::cylinder(0.1, 0.4).unwrap();
    let s = ConvexShape::sphere(0.05).unwrap();
    let b = ConvexShape::cuboid([0.2, 0.2, 0.2]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..20 {
        let m = random_pose(&mut rng, 1.0);
        let side = Se3::from_translation(Vec3::new(0.3, 0.0, 0.1));
        assert!((d(&c, &m, &s, &m.mul(&side)) - 0.15).abs() < 1e-14);
        let rim = Se3::from_translation(Vec3::new(0.3 / 2f64.sqrt(), 0.3 / 2f64.sqrt(), 0.5));
        let e = ((0.3f64 - 0.1).powi(2) + 0.3f64.powi(2)).sqrt() - 0.05;
        assert!((d(&c, &m, &s, &m.mul(&rim)) - e).abs() < 1e-14);
        // Box above the cap: 0.25 above the top face.
        let top = Se3::from_translation(Vec3::new(0.02, -0.03, 0.2 + 0.25 + 0.1));
        assert!((d(&c, &m, &b, &m.mul(&top)) - 0.25).abs() < 1e-10);
        // Box beside the curved side: the box face at x = 0.35 → 0.25 from the side.
        let beside = Se3::from_translation(Vec3::new(0.45, 0.0, 0.0));
        assert!((d(&c, &m, &b, &m.mul(&beside)) - 0.25).abs() < 1e-10);
    }
}

/// Two queries of the same pair agree to this: both end within the GJK tolerance above
/// the exact distance (closed forms agree exactly).
fn pair_tolerance(a: &ConvexShape, b: &ConvexShape, d: Real) -> Real {
    if a.is_smooth() || b.is_smooth() {
        SMOOTH_GJK_PRECISION
    } else {
        GJK_TOLERANCE * (1.0 + d)
    }
}

/// `max_{x in shape at pose} n·x` for a capsule, a cylinder or a box, written here from
/// their definitions (not the library's support maps).
fn support_value(shape: &str, dims: (Real, Real, Vec3), pose: &Se3, n: &Vec3) -> Real {
    let local = pose.rot.transpose() * n;
    let (radius, half, box_half) = dims;
    let centre = n.dot(&pose.trans);
    centre
        + match shape {
            "capsule" => half * local.z.abs() + radius * local.norm(),
            "cylinder" => half * local.z.abs() + radius * local.xy().norm(),
            _ => box_half.dot(&local.abs()),
        }
}

/// The box `half` as a polytope `{x : ±x_i <= half_i}`, which goes to GJK.
fn box_polytope(half: &Vec3) -> ConvexShape {
    shape_from_spec(
        &ShapeSpec::Halfspaces {
            a: (0..6)
                .map(|r| {
                    let mut row = [0.0; 3];
                    row[r / 2] = if r % 2 == 0 { 1.0 } else { -1.0 };
                    row
                })
                .collect(),
            b: (0..6).map(|r| half[r / 2]).collect(),
        },
        "test",
    )
    .unwrap()
}

/// A shape of [`certified_distances`]: its kind and dimensions for [`support_value`],
/// the shape, and the same shape as GJK sees it when it is a box.
struct Certified {
    kind: &'static str,
    dims: (Real, Real, Vec3),
    shape: ConvexShape,
    reference: ConvexShape,
}

fn certified_shapes() -> Vec<Certified> {
    let shape = |kind: &'static str, radius: Real, half: Real, box_half: [Real; 3]| {
        let box_half = Vec3::from(box_half);
        let shape = match kind {
            "capsule" => ConvexShape::capsule(radius, 2.0 * half).unwrap(),
            "cylinder" => ConvexShape::cylinder(radius, 2.0 * half).unwrap(),
            _ => ConvexShape::cuboid((box_half * 2.0).into()).unwrap(),
        };
        let reference = if kind == "box" {
            box_polytope(&box_half)
        } else {
            shape.clone()
        };
        Certified {
            kind,
            dims: (radius, half, box_half),
            shape,
            reference,
        }
    };
    vec![
        shape("capsule", 0.04, 0.1, [0.0; 3]),
        shape("cylinder", 0.05, 0.125, [0.0; 3]),
        shape("cylinder", 0.12, 0.01, [0.0; 3]),
        shape("box", 0.0, 0.0, [0.011, 0.013, 0.0275]),
        shape("box", 0.0, 0.0, [0.2, 0.05, 0.1]),
    ]
}

/// Checks the pair query of `a` at `pa` against the box `half` at `pb` (`r`) by a
/// certificate independent of how it was computed: the closest points lie on their
/// shapes and realise the distance, and the support planes normal to them are no
/// further apart than the distance, so it is the exact distance within the pair's
/// precision; overlaps agree with GJK on the box written as a polytope. True when the
/// pair is apart.
fn check_certified(
    a: &Certified,
    pa: &Se3,
    half: &Vec3,
    pb: &Se3,
    r: &pgsel_core::collision::PairDistance,
) -> bool {
    let Certified {
        kind,
        dims,
        reference: ref_a,
        ..
    } = a;
    let (radius, half_a, box_a) = *dims;
    let reference = distance(ref_a, pa, &box_polytope(half), pb).unwrap();
    assert_eq!(
        r.penetrating, reference.penetrating,
        "{kind}: {r:?} {reference:?}"
    );
    if r.penetrating {
        return false;
    }
    let v = r.point_a - r.point_b;
    assert!((v.norm() - r.distance).abs() <= 1e-14, "{kind}: {r:?}");
    let n = v / v.norm();
    let lower =
        -support_value(kind, *dims, pa, &-n) - support_value("box", (0.0, 0.0, *half), pb, &n);
    // Closed forms close the gap to round-off; a GJK fallback (a rim grazing a box edge)
    // to the cylinder pairs' documented precision.
    let tol = pair_tolerance(&a.shape, ref_a, r.distance);
    assert!(
        r.distance - lower <= tol,
        "{kind} {dims:?} at {pa:?} vs {pb:?}: gap {} d {} ref {} {:?}",
        r.distance - lower,
        r.distance,
        reference.distance,
        reference
    );
    // Both points on (within round-off of) their shapes.
    let on_box = pb.inv_act_point(&r.point_b);
    assert!((on_box.abs() - half).max() <= 1e-12, "{kind}: {on_box:?}");
    let local = pa.inv_act_point(&r.point_a);
    let off = match *kind {
        "capsule" => {
            let z = local.z.clamp(-half_a, half_a);
            (local - Vec3::new(0.0, 0.0, z)).norm() - radius
        }
        "cylinder" => (local.xy().norm() - radius).max(local.z.abs() - half_a),
        _ => (local.abs() - box_a).max(),
    };
    assert!(off <= 1e-12, "{kind}: {off}");
    assert!(
        (r.distance - reference.distance).abs() <= tol,
        "{kind}: {r:?} {reference:?}"
    );
    true
}

/// A rotation a right angle about a random axis of the box frame composed with a
/// rotation by `tiny` about a random axis: faces and axes nearly parallel.
fn nearly_aligned(rng: &mut ChaCha8Rng, tiny: Real) -> Mat3 {
    let quarter = std::f64::consts::FRAC_PI_2 * Real::from(rng.random_range(0..4u8));
    let mut axis = [0.0; 3];
    axis[rng.random_range(0..3usize)] = 1.0;
    let wobble = [
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ];
    rot(axis, quarter) * rot(wobble, tiny)
}

/// Capsule–box, cylinder–box and box–box (closed forms, certified routes, GJK as the
/// last resort) checked by [`check_certified`]: cold queries at random placements and
/// at nearly aligned ones, and warm-started ones along smooth random motions.
#[test]
fn capsule_cylinder_and_box_box_distances_are_certified() {
    let box_half = Vec3::new(0.1, 0.05, 0.15);
    let cube = ConvexShape::cuboid((box_half * 2.0).into()).unwrap();
    let shapes = certified_shapes();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let (mut separated, mut overlapping) = (0, 0);
    let mut count = |apart: bool| {
        if apart {
            separated += 1;
        } else {
            overlapping += 1;
        }
    };
    for _ in 0..3000 {
        for a in &shapes {
            let pa = random_pose(&mut rng, 0.35);
            let pb = random_pose(&mut rng, 0.35);
            let r = distance(&a.shape, &pa, &cube, &pb).unwrap();
            count(check_certified(a, &pa, &box_half, &pb, &r));
            // Nearly aligned: face to face, edge along face, axis normal to a face.
            let tiny = [0.0, 1e-17, 1e-12, 1e-9, 1e-6][rng.random_range(0..5usize)];
            let pb = Se3::new(nearly_aligned(&mut rng, tiny), pb.trans);
            let pa = Se3::new(pb.rot * nearly_aligned(&mut rng, tiny), pa.trans);
            let r = distance(&a.shape, &pa, &cube, &pb).unwrap();
            count(check_certified(a, &pa, &box_half, &pb, &r));
        }
    }
    // Warm: smooth motions (a constant twist, 2 mm and 0.01 rad per step at most).
    for _ in 0..150 {
        for a in &shapes {
            let mut pa = random_pose(&mut rng, 0.3);
            let pb = random_pose(&mut rng, 0.3);
            let step = |rng: &mut ChaCha8Rng, s: Real| {
                [
                    rng.random_range(-s..s),
                    rng.random_range(-s..s),
                    rng.random_range(-s..s),
                ]
            };
            let dv = Vec3::from(step(&mut rng, 0.002));
            let dw = rot(step(&mut rng, 1.0), rng.random_range(0.0..0.01));
            let mut warm = WarmStart::cold();
            for _ in 0..40 {
                pa = Se3::new(dw * pa.rot, pa.trans + dv);
                let r = distance_warm(&a.shape, &pa, &cube, &pb, &mut warm).unwrap();
                count(check_certified(a, &pa, &box_half, &pb, &r));
            }
        }
    }
    assert!(
        separated > 20000 && overlapping > 2000,
        "{separated} {overlapping}"
    );
}

#[test]
fn symmetric_and_warm_equals_cold() {
    let shapes = all_kinds();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..200 {
        for a in &shapes {
            for b in &shapes {
                let pa = random_pose(&mut rng, 0.4);
                let pb = random_pose(&mut rng, 0.4);
                let ab = distance(a, &pa, b, &pb).unwrap();
                let ba = distance(b, &pb, a, &pa).unwrap();
                assert!(
                    (ab.distance - ba.distance).abs() <= pair_tolerance(a, b, ab.distance),
                    "{a:?} {b:?}: {} vs {}",
                    ab.distance,
                    ba.distance
                );
                assert_eq!(ab.penetrating, ba.penetrating);
                if !ab.penetrating {
                    // The reported points are on the shapes and realise the distance.
                    assert!(((ab.point_b - ab.point_a).norm() - ab.distance).abs() < 1e-9);
                }
                // A warm start from a nearby pose gives the cold answer.
                let mut warm = WarmStart::cold();
                let near = pb.mul(&Se3::new(
                    rot([0.3, 0.2, 1.0], 0.05),
                    Vec3::new(0.01, -0.02, 0.01),
                ));
                distance_warm(a, &pa, b, &near, &mut warm).unwrap();
                let w = distance_warm(a, &pa, b, &pb, &mut warm).unwrap();
                // Both stop within GJK_TOLERANCE (+ 1e-12 relative) above the exact distance.
                let tol = pair_tolerance(a, b, ab.distance);
                assert!(
                    (w.distance - ab.distance).abs() <= tol,
                    "{a:?} {b:?} {pa:?} {pb:?}: warm {} vs cold {}",
                    w.distance,
                    ab.distance
                );
            }
        }
    }
}

#[test]
fn touching_and_overlapping_give_zero_and_the_flag() {
    let b = ConvexShape::cuboid([1.0, 1.0, 1.0]).unwrap();
    let s = ConvexShape::sphere(0.25).unwrap();
    let c = ConvexShape::capsule(0.1, 0.5).unwrap();
    let touch = distance(
        &s,
        &Se3::from_translation(Vec3::new(0.75, 0.0, 0.0)),
        &b,
        &Se3::identity(),
    )
    .unwrap();
    assert_eq!(touch.distance, 0.0);
    assert!(touch.penetrating);
    let touch = distance(
        &b,
        &Se3::identity(),
        &b,
        &Se3::from_translation(Vec3::new(1.0, 0.3, 0.0)),
    )
    .unwrap();
    assert_eq!(touch.distance, 0.0);
    assert!(touch.penetrating);
    for shape in all_kinds() {
        let over = distance(
            &shape,
            &Se3::from_translation(Vec3::new(0.4, 0.1, 0.0)),
            &b,
            &Se3::identity(),
        )
        .unwrap();
        assert_eq!(over.distance, 0.0, "{shape:?}");
        assert!(over.penetrating);
        let over = distance(
            &c,
            &Se3::from_translation(Vec3::new(0.02, 0.0, 0.0)),
            &shape,
            &Se3::identity(),
        )
        .unwrap();
        assert_eq!(over.distance, 0.0);
        assert!(over.penetrating);
    }
    let apart = distance(
        &s,
        &Se3::from_translation(Vec3::new(0.76, 0.0, 0.0)),
        &b,
        &Se3::identity(),
    )
    .unwrap();
    assert!(!apart.penetrating);
    assert!((apart.distance - 0.01).abs() < 1e-15);
}

#[test]
fn halfspace_polytope_equals_the_box() {
    let spec = ShapeSpec::Halfspaces {
        a: vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ],
        b: vec![0.1, 0.1, 0.4, 0.2, 0.15, 0.15],
    };
    let poly = shape_from_spec(&spec, "test").unwrap();
    let cube = shape_from_spec(
        &ShapeSpec::Box {
            size: [0.2, 0.4, 0.3],
        },
        "test",
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..300 {
        for other in all_kinds() {
            let p = random_pose(&mut rng, 0.5);
            let q = random_pose(&mut rng, 0.5);
            let a = distance(&poly, &p, &other, &q).unwrap();
            let b = distance(&cube, &p, &other, &q).unwrap();
            // The box takes the closed forms, the polytope GJK: they agree to the pair's
            // precision (GJK_TOLERANCE, or SMOOTH_GJK_PRECISION with a cylinder).
            assert!(
                (a.distance - b.distance).abs() <= pair_tolerance(&cube, &other, b.distance),
                "{} vs {}",
                a.distance,
                b.distance
            );
            assert_eq!(a.penetrating, b.penetrating);
        }
    }
    let unbounded = ShapeSpec::Halfspaces {
        a: vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        b: vec![1.0; 5],
    };
    let e = shape_from_spec(&unbounded, "obstacles[3] (shelf)")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unbounded") && e.contains("obstacles[3]"), "{e}");
    let empty = ShapeSpec::Halfspaces {
        a: vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ],
        b: vec![-1.0, -1.0, 1.0, 1.0, 1.0, 1.0],
    };
    let e = shape_from_spec(&empty, "obstacles[4]")
        .unwrap_err()
        .to_string();
    assert!(e.contains("empty"), "{e}");
}

#[test]
fn shape_spec_serde_form() {
    let s: ShapeSpec =
        serde_json::from_str(r#"{"halfspaces": {"A": [[1, 0, 0]], "b": [1]}}"#).unwrap();
    assert_eq!(
        s,
        ShapeSpec::Halfspaces {
            a: vec![[1.0, 0.0, 0.0]],
            b: vec![1.0]
        }
    );
    let s: ShapeSpec =
        serde_json::from_str(r#"{"cylinder": {"radius": 0.1, "height": 0.2}}"#).unwrap();
    assert_eq!(
        s,
        ShapeSpec::Cylinder {
            radius: 0.1,
            height: 0.2
        }
    );
    assert!(
        serde_json::from_str::<ShapeSpec>(r#"{"box": {"size": [1, 1, 1], "colour": 1}}"#).is_err()
    );
}

fn tmp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgsel-collision-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_obj(path: &Path, points: &[Vec3]) {
    let mut s = String::new();
    for p in points {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for i in 0..points.len().saturating_sub(2) {
        s += &format!("f {} {} {}\n", i + 1, i + 2, i + 3);
    }
    std::fs::write(path, s).unwrap();
}

/// Every mesh vertex is inside the hull: no direction sees it beyond the hull's support,
/// and every hull vertex is a mesh vertex.
fn check_hull_contains(vertices: &[Vec3], hull: &ConvexShape, rng: &mut ChaCha8Rng) {
    let hp = hull.hull_points().unwrap();
    for h in hp {
        assert!(vertices.iter().any(|v| (v - h).norm() < 1e-12));
    }
    let mut dirs: Vec<Vec3> = (0..500)
        .map(|_| {
            Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        })
        .collect();
    dirs.extend(vertices.iter().copied()); // directions toward each vertex
    for dir in dirs {
        let support = hp.iter().map(|p| p.dot(&dir)).fold(Real::MIN, Real::max);
        for v in vertices {
            assert!(
                v.dot(&dir) <= support + 1e-12 * (1.0 + dir.norm()),
                "vertex {v:?} outside the hull"
            );
        }
    }
}

#[test]
fn mesh_files_hulls_and_errors() {
    let dir = tmp_dir("mesh");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let pts: Vec<Vec3> = (0..200)
        .map(|_| {
            Vec3::new(
                rng.random_range(-0.1..0.1),
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.2..0.2),
            )
        })
        .collect();
    let obj = dir.join("cloud.obj");
    write_obj(&obj, &pts);
    let scale = Vec3::new(1.0, 2.0, 0.5);
    let verts = load_mesh_vertices(&obj, &scale).unwrap();
    // (OBJ faces expand into per-corner vertices: every one is a scaled input point.)
    for v in &verts {
        assert!(pts
            .iter()
            .any(|p| (p.component_mul(&scale) - v).norm() < 1e-7));
    }
    let hull = load_mesh_hull(&obj, &scale).unwrap();
    check_hull_contains(&verts, &hull, &mut rng);
    // ASCII STL: a tetrahedron.
    let stl = dir.join("tet.stl");
    std::fs::write(
        &stl,
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
         facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    let h = load_mesh_hull(&stl, &Vec3::repeat(1.0)).unwrap();
    let far = Se3::from_translation(Vec3::new(3.0, 0.0, 0.0));
    let ball = ConvexShape::sphere(0.5).unwrap();
    assert!((d(&h, &Se3::identity(), &ball, &far) - 1.5).abs() < 1e-12);
    // Degenerate meshes name the file.
    let flat = dir.join("flat.obj");
    write_obj(
        &flat,
        &[
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ],
    );
    let e = load_mesh_hull(&flat, &Vec3::repeat(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("flat.obj") && e.contains("non-coplanar"), "{e}");
    let nan = dir.join("nan.obj");
    std::fs::write(
        &nan,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\nf 1 2 3\nf 1 2 4\n",
    )
    .unwrap();
    let e = load_mesh_hull(&nan, &Vec3::repeat(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nan.obj"), "{e}");
    let missing = dir.join("missing.stl");
    let e = load_mesh_hull(&missing, &Vec3::repeat(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.stl"), "{e}");
}

#[test]
fn nan_poses_are_errors() {
    let b = ConvexShape::cuboid([1.0, 1.0, 1.0]).unwrap();
    let nan = Se3::from_translation(Vec3::new(Real::NAN, 0.0, 0.0));
    assert!(distance(&b, &nan, &b, &Se3::identity()).is_err());
    let (model, geometry) = panda();
    let world = CollisionWorld::new(
        &model,
        &geometry,
        &three_boxes(),
        &CollisionOptions::default(),
    )
    .unwrap();
    let mut data = Data::new(&model);
    data.omi[3].trans.x = Real::NAN;
    let mut scratch = world.scratch();
    assert!(world.try_sample(&model, &data, &mut scratch, 0.01).is_err());
    let f = world.sample(&model, &data, &mut scratch, 0.01);
    assert!(f.cost.is_nan() && f.closest.is_none());
    let bad = ObstacleSpec {
        id: "x".into(),
        shape: ShapeSpec::Sphere { radius: 0.1 },
        pose: nan,
    };
    assert!(CollisionWorld::new(&model, &geometry, &[bad], &CollisionOptions::default()).is_err());
}

fn three_boxes() -> Vec<ObstacleSpec> {
    let b = |id: &str, size: [Real; 3], p: [Real; 3]| ObstacleSpec {
        id: id.into(),
        shape: ShapeSpec::Box { size },
        pose: Se3::from_translation(Vec3::from(p)),
    };
    vec![
        b("table", [1.2, 1.2, 0.04], [0.45, 0.0, -0.02]),
        b("wall", [0.04, 1.0, 1.0], [0.75, 0.0, 0.5]),
        b("shelf", [0.3, 0.2, 0.02], [0.45, 0.35, 0.55]),
    ]
}

fn mixed_obstacles() -> Vec<ObstacleSpec> {
    let mut o = three_boxes();
    let pose = |p: [Real; 3], ang: Real| Se3::new(rot([1.0, 0.5, 0.0], ang), Vec3::from(p));
    o.push(ObstacleSpec {
        id: "post".into(),
        shape: ShapeSpec::Cylinder {
            radius: 0.05,
            height: 1.0,
        },
        pose: pose([0.3, -0.4, 0.5], 0.2),
    });
    o.push(ObstacleSpec {
        id: "ball".into(),
        shape: ShapeSpec::Sphere { radius: 0.1 },
        pose: pose([0.2, 0.4, 0.9], 0.0),
    });
    o.push(ObstacleSpec {
        id: "rod".into(),
        shape: ShapeSpec::Capsule {
            radius: 0.02,
            length: 0.5,
        },
        pose: pose([-0.3, 0.3, 0.6], 1.0),
    });
    o.push(ObstacleSpec {
        id: "hull".into(),
        shape: ShapeSpec::Convex {
            points: vec![
                [0.0, 0.0, 0.0],
                [0.2, 0.0, 0.0],
                [0.0, 0.2, 0.0],
                [0.0, 0.0, 0.2],
                [0.1, 0.1, 0.1],
            ],
        },
        pose: pose([-0.4, -0.3, 0.3], 0.7),
    });
    o
}

#[test]
fn bundled_panda_bodies_load() {
    let (model, geometry) = panda();
    let world = CollisionWorld::new(
        &model,
        &geometry,
        &three_boxes(),
        &CollisionOptions::default(),
    )
    .unwrap();
    let elements = |moving: bool| -> usize {
        model
            .links
            .iter()
            .zip(&geometry.collisions)
            .filter(|(l, _)| l.body.is_some() == moving)
            .map(|(_, c)| c.len())
            .sum()
    };
    let (moving, fixed) = (elements(true), elements(false));
    assert!(moving > 20);
    assert_eq!(world.num_bodies(), moving);
    assert_eq!(world.num_fixed_bodies(), fixed);
    for b in 0..world.num_bodies() {
        let link = world.body_link(b);
        assert_ne!(link, "panda_link0");
        let hand = matches!(
            link,
            "panda_link7"
                | "panda_link8"
                | "panda_hand"
                | "panda_leftfinger"
                | "panda_rightfinger"
                | "panda_hand_tcp"
        );
        assert_eq!(world.is_hand_body(b), hand, "{link}");
    }
    assert_eq!(world.obstacle_id(1), "wall");
}

/// A smooth joint path through the bundled Panda's range.
fn path(model: &Model, n: usize, seed: u64) -> Vec<Vec<Real>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lo = model.lower_limits();
    let hi = model.upper_limits();
    let a: Vec<Real> = (0..model.nq())
        .map(|i| rng.random_range(lo[i]..hi[i]))
        .collect();
    let b: Vec<Real> = (0..model.nq())
        .map(|i| rng.random_range(lo[i]..hi[i]))
        .collect();
    (0..n)
        .map(|k| {
            let s = k as Real / (n - 1) as Real;
            a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect()
        })
        .collect()
}

/// Boxes only (the field's passes: spheres in lanes, cylinders, the rest), some turned
/// about oblique axes.
fn turned_boxes() -> Vec<ObstacleSpec> {
    let mut o = three_boxes();
    o[1].pose = Se3::new(rot([0.3, 1.0, 0.2], 0.4), o[1].pose.trans);
    o[2].pose = Se3::new(rot([1.0, 0.0, 0.0], 0.3), o[2].pose.trans);
    o.push(ObstacleSpec {
        id: "crate".into(),
        shape: ShapeSpec::Box {
            size: [0.2, 0.3, 0.25],
        },
        pose: Se3::new(rot([0.2, 0.5, 1.0], 0.7), Vec3::new(0.35, -0.3, 0.45)),
    });
    o
}

#[test]
fn warm_pruned_field_equals_the_plain_query() {
    let mixed = check_warm_pruned_field(&mixed_obstacles());
    let boxes = check_warm_pruned_field(&three_boxes());
    let turned = check_warm_pruned_field(&turned_boxes());
    eprintln!("largest warm-vs-plain pair difference: mixed {mixed:e} m, boxes {boxes:e} m, turned boxes {turned:e} m");
}

/// The warm-started pruned field, the cold one, the plain reference and a plain loop
/// over the public pair query along random smooth paths against `obstacles`; the
/// largest warm-versus-plain pair difference.
fn check_warm_pruned_field(obstacles: &[ObstacleSpec]) -> Real {
    let (model, geometry) = panda();
    let mut options = CollisionOptions::default();
    options.body_points.insert(
        "panda_link5".into(),
        vec![[0.0, 0.0, -0.1, 0.06], [0.0, 0.05, -0.2, 0.05]],
    );
    options
        .allowed_contacts
        .push(("panda_hand".into(), "wall".into()));
    // A link allowed to touch every obstacle: its bodies add nothing, warm or cold.
    for o in obstacles {
        options
            .allowed_contacts
            .push(("panda_link3".into(), o.id.clone()));
    }
    let world = CollisionWorld::new(&model, &geometry, obstacles, &options).unwrap();
    assert_eq!(
        (0..world.num_bodies())
            .filter(|&b| world.body_link(b) == "panda_link5")
            .count(),
        2
    );
    let mut data = Data::new(&model);
    let mut scratch = world.scratch();
    let delta = 0.01;
    let mut contacts = 0;
    let mut worst: Real = 0.0;
    let mut pair_warm = vec![WarmStart::cold(); world.num_bodies() * world.num_obstacles()];
    for seed in 0..6 {
        for q in path(&model, 60, seed) {
            forward_kinematics(&model, &mut data, &q).unwrap();
            let fast = world.sample(&model, &data, &mut scratch, delta);
            let plain = world.sample_reference(&model, &data, delta);
            // Independent plain loop over the public pair query.
            let mut cost = 0.0;
            let mut min = Real::INFINITY;
            let mut slope = 0.0;
            let mut fresh = world.scratch();
            let cold = world.sample(&model, &data, &mut fresh, delta);
            for b in 0..world.num_bodies() {
                let mut best = Real::INFINITY;
                for h in 0..world.num_obstacles() {
                    if !world.is_allowed_contact(b, h) {
                        let plain = world.pair_distance(&model, &data, b, h).unwrap();
                        let w = distance_warm(
                            world.body_shape(b),
                            &world.body_pose(&model, &data, b),
                            world.obstacle_shape(h),
                            world.obstacle_pose(h),
                            &mut pair_warm[b * world.num_obstacles() + h],
                        )
                        .unwrap();
                        assert!(
                            (w.distance - plain.distance).abs()
                                <= pair_tolerance(
                                    world.body_shape(b),
                                    world.obstacle_shape(h),
                                    plain.distance
                                ),
                            "{} vs {}: warm {} plain {}",
                            world.body_link(b),
                            world.obstacle_id(h),
                            w.distance,
                            plain.distance
                        );
                        worst = worst.max((w.distance - plain.distance).abs());
                        best = best.min(plain.distance);
                    }
                }
                cost += 1.0 / (best + delta);
                slope += 1.0 / (best + delta).powi(2);
                min = min.min(best);
            }
            // Each C_j within SMOOTH_GJK_PRECISION (the bundled Panda has cylinders), so
            // the cost within that times Σ 1/(C_j + δ)².
            let tol = SMOOTH_GJK_PRECISION;
            assert!((fast.min_clearance - min).abs() < tol);
            assert!((plain.min_clearance - min).abs() < tol);
            assert_eq!(cold.cost, plain.cost, "pruning changes nothing when cold");
            assert!(
                (fast.cost - cost).abs() <= tol * slope + 1e-12 * cost,
                "warm {} cold {} plain {} loop {cost}",
                fast.cost,
                cold.cost,
                plain.cost
            );
            assert!((plain.cost - cost).abs() <= 1e-12 * cost);
            assert_eq!(fast.closest, plain.closest);
            assert_eq!(fast.contact, plain.contact);
            if fast.contact.is_some() {
                contacts += 1;
            }
        }
    }
    assert!(contacts > 0, "the paths should touch something");
    worst
}

#[test]
fn unknown_names_in_options_are_errors() {
    let (model, geometry) = panda();
    let error = |edit: &dyn Fn(&mut CollisionOptions)| {
        let mut o = CollisionOptions::default();
        edit(&mut o);
        CollisionWorld::new(&model, &geometry, &three_boxes(), &o)
            .unwrap_err()
            .to_string()
    };
    let e = error(&|o| {
        o.allowed_contacts
            .push(("panda_link99".into(), "wall".into()))
    });
    assert!(e.contains("panda_link99"), "{e}");
    let e = error(&|o| {
        o.allowed_contacts
            .push(("panda_hand".into(), "door".into()))
    });
    assert!(e.contains("door"), "{e}");
    let e = error(&|o| {
        o.allowed_self_contacts
            .push(("panda_link5".into(), "nope".into()))
    });
    assert!(e.contains("nope"), "{e}");
    let e = error(&|o| {
        o.body_points
            .insert("ghost".into(), vec![[0.0, 0.0, 0.0, 0.1]]);
    });
    assert!(e.contains("ghost"), "{e}");
}

/// A planar three-link arm with a base sphere, spheres per link and a hand.
const ARM: &str = r#"<robot name="arm">
  <link name="base"><collision><origin xyz="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="hand"><collision><origin xyz="0.1 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="finger"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.03"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="jh" type="fixed"><parent link="l3"/><child link="hand"/><origin xyz="1 0 0"/></joint>
  <joint name="jf" type="prismatic"><parent link="hand"/><child link="finger"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
</robot>"#;

fn arm() -> (Model, GeometryModel) {
    let o = ModelOptions {
        tcp: Some("hand".into()),
        ..Default::default()
    };
    urdf::from_str_with_geometry(ARM, "arm.urdf", None, &o).unwrap()
}

fn panda() -> (Model, GeometryModel) {
    urdf::panda_with_geometry(&ModelOptions::default()).unwrap()
}

#[test]
fn self_collision_non_adjacent_only_and_seed_filter() {
    let (model, geometry) = arm();
    let world = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).unwrap();
    assert_eq!(world.num_bodies(), 5);
    assert_eq!(world.num_fixed_bodies(), 1);
    let mut data = Data::new(&model);
    let mut scratch = world.scratch();
    // Straight: nothing overlaps.
    forward_kinematics(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
    let filter = world.self_collision_filter(&model, &data);
    assert_eq!(filter.num_allowed(), 0);
    assert_eq!(
        world.self_collision(&model, &data, &mut scratch, &filter),
        None
    );
    // j2 = j3 = 3.1 (about pi): l2 folds back onto l1 (parent and child: allowed) and
    // l3 forward again, its sphere at about (0.5, 0), on l1's: non-adjacent, reported.
    forward_kinematics(&model, &mut data, &[0.0, 3.1, 3.1]).unwrap();
    let hit = world
        .self_collision(&model, &data, &mut scratch, &filter)
        .unwrap();
    assert_eq!(
        (world.body_link(hit.0), world.body_link(hit.1)),
        ("l1", "l3")
    );
    // Only l2 folded back (j3 = 0): l2 on l1 is adjacent, nothing reported.
    forward_kinematics(&model, &mut data, &[0.0, 3.1, 0.0]).unwrap();
    assert_eq!(
        world.self_collision(&model, &data, &mut scratch, &filter),
        None
    );
    // Pairs touching at the seed are allowed.
    forward_kinematics(&model, &mut data, &[0.0, 3.1, 3.1]).unwrap();
    let seeded = world.self_collision_filter(&model, &data);
    assert_eq!(seeded.num_allowed(), 1);
    assert_eq!(
        world.self_collision(&model, &data, &mut scratch, &seeded),
        None
    );
    // And so are the listed link pairs.
    let mut o = CollisionOptions::default();
    o.allowed_self_contacts.push(("l3".into(), "l1".into()));
    let w2 = CollisionWorld::new(&model, &geometry, &[], &o).unwrap();
    let mut s2 = w2.scratch();
    let f2 = w2.self_collision_filter(&model, &Data::new(&model));
    assert_eq!(w2.self_collision(&model, &data, &mut s2, &f2), None);
    // The arm against its own (base-fixed) base: an equilateral triangle brings l3's end,
    // the hand box at about (-0.05, -0.09), onto the base sphere at the origin.
    forward_kinematics(&model, &mut data, &[0.0, 2.0944, 2.0944]).unwrap();
    let hit = world
        .self_collision(&model, &data, &mut scratch, &filter)
        .unwrap();
    assert_eq!(
        (world.body_link(hit.0), world.body_link(hit.1)),
        ("hand", "base")
    );
    assert!(hit.1 >= world.num_bodies());
}

/// The broad phase (rigid groups in spheres) and the axis test for cylinder pairs give
/// the plain loop's answer: the bundled Panda at random configurations, about a third of
/// them self-colliding, and with the seed filter of the first.
#[test]
fn self_collision_equals_the_plain_query() {
    let (model, geometry) = panda();
    let world = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).unwrap();
    let mut scratch = world.scratch();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut data = Data::new(&model);
    let random_q = |rng: &mut ChaCha8Rng| -> Vec<Real> {
        model
            .joints
            .iter()
            .map(|j| rng.random_range(j.lower..=j.upper))
            .collect()
    };
    forward_kinematics(&model, &mut data, &random_q(&mut rng)).unwrap();
    let filters = [
        pgsel_core::collision::SelfCollisionFilter::default(),
        world.self_collision_filter(&model, &data),
    ];
    let mut hits = 0;
    for k in 0..3000 {
        let q = random_q(&mut rng);
        forward_kinematics(&model, &mut data, &q).unwrap();
        let filter = &filters[k % 2];
        let fast = world.self_collision(&model, &data, &mut scratch, filter);
        let plain = world.self_collision_reference(&model, &data, filter);
        assert_eq!(fast, plain, "q = {q:?}");
        hits += usize::from(fast.is_some());
    }
    println!("{hits} of 3000 self-colliding");
    assert!(hits > 300 && hits < 2700, "{hits}");
    // Smooth paths, where the bounds carried between samples skip most pairs.
    let mut hits = 0;
    for _ in 0..40 {
        let (a, b) = (random_q(&mut rng), random_q(&mut rng));
        forward_kinematics(&model, &mut data, &a).unwrap();
        let seed = world.self_collision_filter(&model, &data);
        scratch.reset();
        for k in 0..=100 {
            let s = k as Real / 100.0;
            let q: Vec<Real> = a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect();
            forward_kinematics(&model, &mut data, &q).unwrap();
            let fast = world.self_collision(&model, &data, &mut scratch, &seed);
            let plain = world.self_collision_reference(&model, &data, &seed);
            assert_eq!(fast, plain, "q = {q:?}");
            hits += usize::from(fast.is_some());
        }
    }
    println!("{hits} of 4040 path samples self-colliding");
    assert!(hits > 400 && hits < 3600, "{hits}");
}

#[test]
fn object_overlap_exempts_the_hand() {
    let (model, geometry) = arm();
    let world = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).unwrap();
    let mut data = Data::new(&model);
    let mut scratch = world.scratch();
    forward_kinematics(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
    let object = ObjectShape::new(&ShapeSpec::Sphere { radius: 0.08 }).unwrap();
    // The hand box (x = 3.1), the finger below it (x = 3.2) and l3 (x = 2.5, the same
    // rigid body as the TCP link `hand` after the fixed joint merges) are exempt.
    for x in [3.15, 2.55] {
        let at = Se3::from_translation(Vec3::new(x, 0.0, 0.0));
        assert_eq!(
            world.object_overlap(&model, &data, &mut scratch, &object, &at),
            None
        );
    }
    // On l2's sphere (x = 1.5): reported.
    let on_l2 = Se3::from_translation(Vec3::new(1.55, 0.0, 0.0));
    let b = world
        .object_overlap(&model, &data, &mut scratch, &object, &on_l2)
        .unwrap();
    assert_eq!(world.body_link(b), "l2");
    assert!(
        (0..world.num_bodies())
            .filter(|&b| world.is_hand_body(b))
            .count()
            == 3
    );
    assert!(ObjectShape::new(&ShapeSpec::Sphere { radius: -1.0 })
        .unwrap_err()
        .to_string()
        .contains("object.shape"));
}

/// The object check (group spheres first) equals the plain loop over the arm's bodies
/// with the pair query, on the bundled Panda at random configurations with the object
/// placed near its links.
#[test]
fn object_overlap_equals_the_plain_loop() {
    let (model, geometry) = panda();
    let world = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).unwrap();
    let object = ObjectShape::new(&ShapeSpec::Cylinder {
        radius: 0.04,
        height: 0.2,
    })
    .unwrap();
    let plain_shape = ConvexShape::cylinder(0.04, 0.2).unwrap();
    let mut data = Data::new(&model);
    let mut scratch = world.scratch();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut hits, mut total) = (0, 0);
    for q in path(&model, 400, 5) {
        forward_kinematics(&model, &mut data, &q).unwrap();
        // Near a random body of the arm.
        let b = rng.random_range(0..world.num_bodies());
        let near = world.body_pose(&model, &data, b).trans;
        let pose = Se3::new(
            random_pose(&mut rng, 0.1).rot,
            near + random_pose(&mut rng, 0.12).trans,
        );
        let fast = world.object_overlap(&model, &data, &mut scratch, &object, &pose);
        let plain = (0..world.num_bodies()).find(|&j| {
            !world.is_hand_body(j)
                && distance(
                    world.body_shape(j),
                    &world.body_pose(&model, &data, j),
                    &plain_shape,
                    &pose,
                )
                .unwrap()
                .penetrating
        });
        assert_eq!(fast, plain, "{q:?} {pose:?}");
        hits += usize::from(fast.is_some());
        total += 1;
    }
    assert!(hits > 50 && hits < total - 50, "{hits} of {total}");
}

// ------------------------------------------------------------------ coal references

fn erd_dir() -> Option<PathBuf> {
    let require = std::env::var("PGSEL_REQUIRE_REFERENCES").is_ok_and(|v| v == "1");
    let rel = "robots/panda_description/urdf/panda.urdf";
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Ok(d) = std::env::var("PGSEL_ERD_DIR") {
        let p = PathBuf::from(d);
        candidates.extend(p.ancestors().map(Path::to_path_buf));
    }
    if let Ok(py) = std::env::var("PGSEL_PYTHON") {
        let out = std::process::Command::new(py)
            .args(["-c", "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data'))"])
            .output();
        if let Ok(o) = out {
            candidates.push(PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
        }
    }
    let found = candidates.into_iter().find(|c| c.join(rel).is_file());
    if found.is_none() {
        assert!(!require, "example-robot-data not found (PGSEL_ERD_DIR / PGSEL_PYTHON) but PGSEL_REQUIRE_REFERENCES=1");
        eprintln!("skipping: example-robot-data not found (set PGSEL_ERD_DIR)");
    }
    found
}

fn fixture() -> serde_json::Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/coal_distances.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn pose4(v: &serde_json::Value) -> Se3 {
    let m: Vec<Vec<Real>> = serde_json::from_value(v.clone()).unwrap();
    let mut h = pgsel_core::math::Mat4::zeros();
    for i in 0..4 {
        for j in 0..4 {
            h[(i, j)] = m[i][j];
        }
    }
    Se3::from_homogeneous(&h)
}

#[test]
fn erd_panda_meshes_match_coal() {
    let Some(root) = erd_dir() else { return };
    let fx = fixture();
    let mut cache: BTreeMap<String, ConvexShape> = BTreeMap::new();
    let mut shape = |v: &serde_json::Value| -> ConvexShape {
        if let Some(m) = v.get("mesh") {
            let rel = m.as_str().unwrap().to_string();
            cache
                .entry(rel.clone())
                .or_insert_with(|| load_mesh_hull(&root.join(&rel), &Vec3::repeat(1.0)).unwrap())
                .clone()
        } else {
            let s: Vec<Real> = serde_json::from_value(v["box"]["size"].clone()).unwrap();
            ConvexShape::cuboid([s[0], s[1], s[2]]).unwrap()
        }
    };
    let pairs = fx["pairs"].as_array().unwrap();
    let (mut apart, mut over) = (0, 0);
    for p in pairs {
        let a = shape(&p["a"]);
        let b = shape(&p["b"]);
        let r = distance(&a, &pose4(&p["pose_a"]), &b, &pose4(&p["pose_b"])).unwrap();
        let coal = p["distance"].as_f64().unwrap();
        if coal < 0.0 {
            assert!(
                r.penetrating && r.distance == 0.0,
                "coal says overlap ({coal}), we say {}",
                r.distance
            );
            over += 1;
        } else {
            assert!(
                (r.distance - coal).abs() < 1e-6,
                "{} vs coal {coal}",
                r.distance
            );
            apart += 1;
        }
    }
    assert!(apart > 20 && over > 5);

    // The whole field: FK + URDF origins + hulls, against Pinocchio + coal.
    let f = &fx["field"];
    let mut mo = ModelOptions {
        tcp: Some(f["tcp"].as_str().unwrap().into()),
        ..Default::default()
    };
    mo.locked.insert(
        "panda_finger_joint1".into(),
        f["locked"]["panda_finger_joint1"].as_f64().unwrap(),
    );
    mo.package_dirs
        .insert("example-robot-data".into(), root.clone());
    let (model, geometry) =
        urdf::from_file_with_geometry(&root.join(f["urdf"].as_str().unwrap()), &mo).unwrap();
    let obstacles: Vec<ObstacleSpec> = f["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let s: Vec<Real> = serde_json::from_value(o["size"].clone()).unwrap();
            let p: Vec<Real> = serde_json::from_value(o["position"].clone()).unwrap();
            ObstacleSpec {
                id: o["id"].as_str().unwrap().into(),
                shape: ShapeSpec::Box {
                    size: [s[0], s[1], s[2]],
                },
                pose: Se3::from_translation(Vec3::new(p[0], p[1], p[2])),
            }
        })
        .collect();
    let world =
        CollisionWorld::new(&model, &geometry, &obstacles, &CollisionOptions::default()).unwrap();
    let mut data = Data::new(&model);
    let mut scratch = world.scratch();
    let delta = 0.01;
    let mut checked = 0;
    for s in f["samples"].as_array().unwrap() {
        let q: Vec<Real> = serde_json::from_value(s["q"].clone()).unwrap();
        forward_kinematics(&model, &mut data, &q).unwrap();
        let field = world.sample(&model, &data, &mut scratch, delta);
        let mut cost = 0.0;
        let mut min = Real::INFINITY;
        for b in s["bodies"].as_array().unwrap() {
            let link = b["link"].as_str().unwrap();
            let k = b["index"].as_u64().unwrap() as usize;
            let ours: Vec<usize> = (0..world.num_bodies())
                .filter(|&j| world.body_link(j) == link)
                .collect();
            if ours.is_empty() {
                assert_eq!(link, "panda_link0", "only the base is left out");
                continue;
            }
            let j = ours[k];
            let c = b["distance"].as_f64().unwrap().max(0.0);
            for (h, ch) in b["distances"].as_array().unwrap().iter().enumerate() {
                let ch = ch.as_f64().unwrap().max(0.0);
                let r = world.pair_distance(&model, &data, j, h).unwrap();
                assert!(
                    (r.distance - ch).abs() < 1e-6,
                    "{link}[{k}] vs {}: {} vs coal {ch}",
                    world.obstacle_id(h),
                    r.distance
                );
            }
            cost += 1.0 / (c + delta);
            min = min.min(c);
            checked += 1;
        }
        assert!((field.min_clearance - min).abs() < 1e-6);
        assert!((field.cost - cost).abs() < 1e-6 * 1e4 * world.num_bodies() as Real);
    }
    assert!(checked > 100);
}

/// A world re-placed for moved fingers (`with_moved_frames`) is the world built from the
/// moved model: the same field, clearances and self-collision answers over random
/// configurations, and the open fingers change them.
#[test]
fn moved_frames_match_a_rebuilt_world() {
    use pgsel_core::collision::{CollisionOptions, CollisionWorld, ObstacleSpec, ShapeSpec};
    use pgsel_core::spatial::Se3;
    let (model, geometry) = pgsel_core::io::urdf::panda_with_geometry(&Default::default()).unwrap();
    let obstacles = vec![ObstacleSpec {
        id: "ball".into(),
        shape: ShapeSpec::Sphere { radius: 0.05 },
        pose: Se3::from_translation(pgsel_core::math::Vec3::new(0.45, 0.1, 0.35)),
    }];
    let opts = CollisionOptions::default();
    let base = CollisionWorld::new(&model, &geometry, &obstacles, &opts).unwrap();
    let moved = model
        .with_locked_values(&[("panda_finger_joint1".into(), 0.035)])
        .unwrap();
    let rebuilt = CollisionWorld::new(&moved, &geometry, &obstacles, &opts).unwrap();
    let fast = base.with_moved_frames(&model, &moved);
    let mut data = pgsel_core::model::Data::new(&model);
    let (mut s1, mut s2, mut s0) = (rebuilt.scratch(), fast.scratch(), base.scratch());
    let mut rng = 12345u64;
    let mut differs = 0;
    for _ in 0..300 {
        let q: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                rng = rng
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                j.lower + (j.upper - j.lower) * ((rng >> 11) as f64 / (1u64 << 53) as f64)
            })
            .collect();
        pgsel_core::algorithm::forward_kinematics(&model, &mut data, &q).unwrap();
        s1.reset();
        s2.reset();
        s0.reset();
        let a = rebuilt.sample(&model, &data, &mut s1, 0.01);
        let b = fast.sample(&model, &data, &mut s2, 0.01);
        let c = base.sample(&model, &data, &mut s0, 0.01);
        assert!(
            (a.cost - b.cost).abs() <= 1e-9 * a.cost.abs(),
            "{} {}",
            a.cost,
            b.cost
        );
        assert!((a.min_clearance - b.min_clearance).abs() <= 1e-12);
        assert_eq!(a.closest, b.closest);
        assert_eq!(a.contact, b.contact);
        differs += usize::from((a.cost - c.cost).abs() > 1e-9 * a.cost.abs());
    }
    assert!(differs > 0, "opening the fingers never changed the field");
}

/// The example-robot-data Panda (mesh hulls, finger boxes): the warm-started pruned
/// field (climbing hull supports, GJK from the last simplex, the hulls' carried and
/// bounding-box bounds) against the plain every-pair reference along random smooth
/// paths, against plain and turned boxes and mixed obstacles; cold, the same bits.
#[test]
fn erd_panda_warm_field_equals_the_plain_reference() {
    let Some(root) = erd_dir() else { return };
    let mut mo = ModelOptions {
        tcp: Some("panda_hand_tcp".into()),
        ..Default::default()
    };
    mo.package_dirs
        .insert("example-robot-data".into(), root.clone());
    let (model, geometry) =
        urdf::from_file_with_geometry(&root.join("robots/panda_description/urdf/panda.urdf"), &mo)
            .unwrap();
    let delta = 0.01;
    let mut checked = 0;
    for obstacles in [three_boxes(), turned_boxes(), mixed_obstacles()] {
        let world =
            CollisionWorld::new(&model, &geometry, &obstacles, &CollisionOptions::default())
                .unwrap();
        assert!(
            (0..world.num_bodies())
                .filter(|&j| world.body_shape(j).hull_points().is_some())
                .count()
                >= 8
        );
        let mut data = Data::new(&model);
        let mut scratch = world.scratch();
        for seed in 0..4 {
            for q in path(&model, 80, 100 + seed) {
                forward_kinematics(&model, &mut data, &q).unwrap();
                let fast = world.sample(&model, &data, &mut scratch, delta);
                let plain = world.sample_reference(&model, &data, delta);
                let cold = world.sample(&model, &data, &mut world.scratch(), delta);
                assert_eq!(cold.cost, plain.cost, "pruning changes nothing when cold");
                let mut slope = 0.0;
                for j in 0..world.num_bodies() {
                    let best = (0..world.num_obstacles())
                        .map(|h| world.pair_distance(&model, &data, j, h).unwrap().distance)
                        .fold(Real::INFINITY, Real::min);
                    slope += 1.0 / (best + delta).powi(2);
                }
                // Each C_j within SMOOTH_GJK_PRECISION (a post is a cylinder).
                let tol = SMOOTH_GJK_PRECISION;
                assert!((fast.min_clearance - plain.min_clearance).abs() < tol);
                assert!(
                    (fast.cost - plain.cost).abs() <= tol * slope + 1e-12 * plain.cost,
                    "warm {} plain {}",
                    fast.cost,
                    plain.cost
                );
                assert_eq!(fast.closest, plain.closest);
                assert_eq!(fast.contact, plain.contact);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3 * 4 * 80);
}
