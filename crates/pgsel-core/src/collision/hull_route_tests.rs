//! The hull route (climbing supports, GJK warm-started from the last simplex and
//! support vertices) against plain GJK with the linear-scan support, cold: on the
//! example-robot-data Panda's collision meshes (when `PGSEL_ERD_DIR` finds them) and on
//! synthetic clouds, against boxes, capsules, cylinders and each other, along smooth
//! random motions and at random placements.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use super::distance::distance_warm;
use super::hull::hull_mesh;
use super::hull_support::Hull;
use super::mesh::load_mesh_vertices;
use super::shape::{ConvexShape, GJK_TOLERANCE, SMOOTH_GJK_PRECISION};
use super::warm::WarmStart;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

fn lcg(state: &mut u64) -> Real {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as Real / (1u64 << 53) as Real
}

fn sym(state: &mut u64, s: Real) -> Real {
    s * (2.0 * lcg(state) - 1.0)
}

fn rotation(axis: Vec3, angle: Real) -> crate::math::Mat3 {
    *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
}

fn random_pose(state: &mut u64, spread: Real) -> Se3 {
    let axis = Vec3::new(sym(state, 1.0), sym(state, 1.0), sym(state, 1.0) + 1e-3);
    let t = Vec3::new(sym(state, spread), sym(state, spread), sym(state, spread));
    Se3::new(rotation(axis, sym(state, 3.1)), t)
}

/// The example-robot-data Panda's collision meshes' vertices (empty without
/// `PGSEL_ERD_DIR`; required with `PGSEL_REQUIRE_REFERENCES=1`).
fn erd_meshes() -> Vec<Vec<Vec3>> {
    let require = std::env::var("PGSEL_REQUIRE_REFERENCES").is_ok_and(|v| v == "1");
    let rel = "robots/panda_description/meshes/collision";
    let dir = std::env::var("PGSEL_ERD_DIR").ok().and_then(|d| {
        PathBuf::from(d)
            .ancestors()
            .map(|a| a.join(rel))
            .find(|c| c.is_dir())
    });
    let Some(dir) = dir else {
        assert!(!require, "example-robot-data not found (PGSEL_ERD_DIR)");
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "stl"))
        .collect();
    files.sort();
    assert!(files.len() >= 8, "{files:?}");
    files
        .iter()
        .map(|f| load_mesh_vertices(f, &Vec3::repeat(1.0)).unwrap())
        .collect()
}

fn synthetic() -> Vec<Vec<Vec3>> {
    let mut rng = 3u64;
    let ellipsoid: Vec<Vec3> = (0..300)
        .map(|_| {
            let z = sym(&mut rng, 1.0);
            let t = std::f64::consts::TAU * lcg(&mut rng);
            let r = (1.0 - z * z).sqrt();
            Vec3::new(0.06 * r * t.cos(), 0.04 * r * t.sin(), 0.1 * z)
        })
        .collect();
    // A prism on a 40-gon: coplanar vertices at its ends, plateaus.
    let mut prism = Vec::new();
    for k in 0..40 {
        let t = std::f64::consts::TAU * k as Real / 40.0;
        for z in [-0.07, 0.05] {
            prism.push(Vec3::new(0.04 * t.cos(), 0.03 * t.sin(), z));
        }
    }
    vec![ellipsoid, prism]
}

/// The climbing hull and the linear-scan hull of the same vertices.
fn both(points: &[Vec3]) -> (ConvexShape, ConvexShape) {
    let (vertices, triangles) = hull_mesh(points).unwrap();
    let climbing = Hull::new(vertices.clone(), &triangles);
    assert!(climbing.climbs() || vertices.len() <= super::hull_support::LINEAR_MAX);
    (
        ConvexShape::from_hull(climbing),
        ConvexShape::from_hull(Hull::linear(vertices)),
    )
}

fn tolerance(a: &ConvexShape, b: &ConvexShape, d: Real) -> Real {
    if a.is_smooth() || b.is_smooth() {
        SMOOTH_GJK_PRECISION
    } else {
        GJK_TOLERANCE * (1.0 + d)
    }
}

#[test]
fn hull_route_matches_linear_scan_gjk() {
    let mut clouds = erd_meshes();
    let erd = clouds.len();
    clouds.extend(synthetic());
    let hulls: Vec<(ConvexShape, ConvexShape)> = clouds.iter().map(|c| both(c)).collect();
    let others = [
        ConvexShape::cuboid([0.3, 0.2, 0.1]).unwrap(),
        ConvexShape::capsule(0.03, 0.12).unwrap(),
        ConvexShape::cylinder(0.04, 0.1).unwrap(),
        ConvexShape::sphere(0.02).unwrap(),
    ];
    let mut rng = 11u64;
    let (mut compared, mut overlapping, mut worst) = (0usize, 0usize, 0.0 as Real);
    for (i, (climb, linear)) in hulls.iter().enumerate() {
        let partners: Vec<(&ConvexShape, &ConvexShape)> = others
            .iter()
            .map(|o| (o, o))
            .chain(std::iter::once((
                &hulls[(i + 1) % hulls.len()].0,
                &hulls[(i + 1) % hulls.len()].1,
            )))
            .collect();
        for (b_climb, b_linear) in partners {
            for _ in 0..20 {
                // A smooth motion from a random start (up to 3 mm and 0.02 rad a step),
                // warm all along, against cold linear-scan GJK at every step.
                let mut pa = random_pose(&mut rng, 0.25);
                let pb = random_pose(&mut rng, 0.25);
                let dv = Vec3::new(
                    sym(&mut rng, 0.003),
                    sym(&mut rng, 0.003),
                    sym(&mut rng, 0.003),
                );
                let axis = Vec3::new(sym(&mut rng, 1.0), sym(&mut rng, 1.0), 1.0);
                let dw = rotation(axis, sym(&mut rng, 0.02));
                let mut warm = WarmStart::cold();
                for _ in 0..30 {
                    pa = Se3::new(dw * pa.rot, pa.trans + dv);
                    let w = distance_warm(climb, &pa, b_climb, &pb, &mut warm).unwrap();
                    let cold =
                        distance_warm(climb, &pa, b_climb, &pb, &mut WarmStart::cold()).unwrap();
                    let plain =
                        distance_warm(linear, &pa, b_linear, &pb, &mut WarmStart::cold()).unwrap();
                    let tol = tolerance(climb, b_climb, plain.distance);
                    assert_eq!(w.penetrating, plain.penetrating, "mesh {i}");
                    for d in [w.distance, cold.distance] {
                        assert!(
                            (d - plain.distance).abs() <= tol,
                            "mesh {i} (erd: {}): {d} vs linear scan {}",
                            i < erd,
                            plain.distance
                        );
                        worst = worst.max((d - plain.distance).abs());
                    }
                    compared += 1;
                    overlapping += usize::from(plain.penetrating);
                }
            }
        }
    }
    assert!(
        compared > 1000 && overlapping > 50,
        "{compared} {overlapping}"
    );
    eprintln!("hull route vs linear scan: {compared} queries, {overlapping} overlapping, largest difference {worst:e} m");
}

/// One warm start carried across different pairs, in both orders (what a warm start is
/// not meant for): every re-placed simplex point is still a point of the shapes, so the
/// distances stay the cold ones.
#[test]
fn a_warm_start_from_another_pair_changes_nothing() {
    let mut shapes: Vec<ConvexShape> = synthetic().iter().map(|c| both(c).0).collect();
    shapes.extend(erd_meshes().iter().take(3).map(|c| both(c).0));
    shapes.push(ConvexShape::cuboid([0.3, 0.2, 0.1]).unwrap());
    shapes.push(ConvexShape::capsule(0.03, 0.12).unwrap());
    shapes.push(ConvexShape::cylinder(0.04, 0.1).unwrap());
    shapes.push(ConvexShape::sphere(0.02).unwrap());
    let mut rng = 5u64;
    let mut warm = WarmStart::cold();
    let mut compared = 0;
    for _ in 0..3000 {
        let i = (lcg(&mut rng) * shapes.len() as Real) as usize % shapes.len();
        let j = (lcg(&mut rng) * shapes.len() as Real) as usize % shapes.len();
        let (a, b) = (&shapes[i], &shapes[j]);
        let pa = random_pose(&mut rng, 0.15);
        let pb = random_pose(&mut rng, 0.15);
        let w = distance_warm(a, &pa, b, &pb, &mut warm).unwrap();
        let cold = distance_warm(a, &pa, b, &pb, &mut WarmStart::cold()).unwrap();
        assert!(
            (w.distance - cold.distance).abs() <= tolerance(a, b, cold.distance),
            "{i} {j}: {} vs cold {}",
            w.distance,
            cold.distance
        );
        compared += 1;
    }
    assert_eq!(compared, 3000);
}

/// The climb against the linear scan on every example-robot-data Panda mesh (parry's
/// hulls of real meshes have nearly coplanar faces, where a climb could stop early):
/// from every start, in random and axis-aligned directions, the support value is the
/// scan's to the rounding of a dot product.
#[test]
fn climb_matches_the_linear_scan_on_every_erd_mesh() {
    use super::hull_support::NO_HINT;
    let meshes = erd_meshes();
    let mut rng = 17u64;
    for cloud in &meshes {
        let (points, triangles) = hull_mesh(cloud).unwrap();
        let hull = Hull::new(points.clone(), &triangles);
        if !hull.climbs() {
            assert!(points.len() <= super::hull_support::LINEAR_MAX);
            continue;
        }
        let reach = points.iter().map(|p| p.norm()).fold(0.0, Real::max);
        let mut dirs: Vec<Vec3> = (0..3000)
            .map(|_| Vec3::new(sym(&mut rng, 1.0), sym(&mut rng, 1.0), sym(&mut rng, 1.0)))
            .collect();
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = 1.0;
            dirs.extend([e, -e]);
        }
        let mut hint = NO_HINT;
        for d in &dirs {
            let want = points[hull.support_linear(d)].dot(d);
            let slack = 8.0 * Real::EPSILON * reach * d.norm();
            for start in [hint, NO_HINT, 0, (points.len() - 1) as u32] {
                let mut h = start;
                let got = points[hull.support_index(d, &mut h)].dot(d);
                assert!(want - got <= slack, "{d:?} from {start}: {got} < {want}");
            }
            hull.support_index(d, &mut hint);
        }
    }
}

/// The distance of plain GJK (cold, no route) between two shapes, as the pair query
/// reports it (0 within the contact tolerance).
fn plain_gjk(a: &ConvexShape, pa: &Se3, b: &ConvexShape, pb: &Se3) -> Real {
    let c = super::gjk::gjk_distance(
        &a.core,
        pa,
        &b.core,
        pb,
        &mut WarmStart::cold(),
        Real::INFINITY,
    );
    let d = c.dist - a.radius - b.radius;
    if d <= super::shape::CONTACT_TOLERANCE {
        0.0
    } else {
        d
    }
}

/// The hull–box route (a hull vertex against its closest point of the box, certified
/// by the hull's support plane, else GJK; `distance_hull_cuboid.rs`) against plain GJK with the linear-scan support, in both
/// orders, warm along smooth motions that pass over the box's faces, edges and corners,
/// and cold: the same distances to GJK's tolerance, the closest points at that distance,
/// and the route deciding most queries (else this would test GJK against itself).
#[test]
fn hull_box_route_matches_plain_gjk() {
    use super::warm::Hint;
    let mut clouds = erd_meshes();
    clouds.extend(synthetic());
    let boxes = [
        ConvexShape::cuboid([0.3, 0.2, 0.1]).unwrap(),
        ConvexShape::cuboid([1.2, 1.2, 0.04]).unwrap(),
        ConvexShape::cuboid([0.04, 0.5, 0.3]).unwrap(),
    ];
    let mut rng = 23u64;
    let (mut compared, mut by_vertex, mut worst) = (0usize, 0usize, 0.0 as Real);
    for cloud in &clouds {
        let (climb, linear) = both(cloud);
        for bx in &boxes {
            for _ in 0..12 {
                let pb = random_pose(&mut rng, 0.1);
                let mut pa = random_pose(&mut rng, 0.4);
                let dv = Vec3::new(
                    sym(&mut rng, 0.01),
                    sym(&mut rng, 0.01),
                    sym(&mut rng, 0.01),
                );
                let axis = Vec3::new(sym(&mut rng, 1.0), sym(&mut rng, 1.0), 1.0);
                let dw = rotation(axis, sym(&mut rng, 0.03));
                let (mut warm_ab, mut warm_ba) = (WarmStart::cold(), WarmStart::cold());
                for _ in 0..40 {
                    pa = Se3::new(dw * pa.rot, pa.trans + dv);
                    let plain = plain_gjk(&linear, &pa, bx, &pb);
                    let tol = GJK_TOLERANCE * (1.0 + plain);
                    let ab = distance_warm(&climb, &pa, bx, &pb, &mut warm_ab).unwrap();
                    by_vertex += usize::from(warm_ab.hint == Hint::HullVertex);
                    let ba = distance_warm(bx, &pb, &climb, &pa, &mut warm_ba).unwrap();
                    let cold_ab = distance_warm(&climb, &pa, bx, &pb, &mut WarmStart::cold());
                    let cold_ba = distance_warm(bx, &pb, &climb, &pa, &mut WarmStart::cold());
                    for d in [ab, ba, cold_ab.unwrap(), cold_ba.unwrap()] {
                        assert!(
                            (d.distance - plain).abs() <= tol,
                            "{} vs plain GJK {plain}",
                            d.distance
                        );
                        assert_eq!(d.penetrating, plain == 0.0);
                        worst = worst.max((d.distance - plain).abs());
                    }
                    if plain > 0.0 {
                        for (p, q) in [(ab.point_a, ab.point_b), (ba.point_b, ba.point_a)] {
                            assert!(((q - p).norm() - plain).abs() <= tol);
                        }
                    }
                    compared += 1;
                }
            }
        }
    }
    assert!(
        compared >= 2000 && by_vertex * 2 >= compared && by_vertex * 20 < compared * 19,
        "{compared} queries, {by_vertex} by a hull vertex"
    );
    eprintln!("hull–box route vs plain GJK: {compared} queries, {by_vertex} decided by a hull vertex, largest difference {worst:e} m");
}
