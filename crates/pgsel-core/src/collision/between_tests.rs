//! The between-samples certifier (`between.rs`): its travel bound against the actual
//! travel of body points on random arms, a clear path without subdivision, a thin plate
//! caught between two samples, and soundness against dense sampling on the Panda.
#![allow(clippy::unwrap_used)]

use super::between::{PathChecks, PathOther, BETWEEN_EPSILON};
use super::distance::separation_unchecked;
use super::spec::{CollisionOptions, ObstacleSpec, ShapeSpec};
use super::world::CollisionWorld;
use crate::algorithm::forward_kinematics;
use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

fn lcg(state: &mut u64) -> Real {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as Real / (1u64 << 53) as Real
}

fn lerp(qa: &[Real], qb: &[Real], s: Real) -> Vec<Real> {
    qa.iter().zip(qb).map(|(a, b)| a + s * (b - a)).collect()
}

/// `count` random points in the cube of edge `side` centred on `c`.
fn probes_around(c: &Vec3, count: usize, side: Real, rng: &mut u64) -> Vec<Vec3> {
    (0..count)
        .map(|_| c + Vec3::new(lcg(rng), lcg(rng), lcg(rng)) * side - Vec3::repeat(side / 2.0))
        .collect()
}

/// The total variation of the distance from each of `probes` to body `j` of `world`
/// along the straight joint path `q0 → q1` (400 steps: at least its change over any
/// part), the largest over the probes.
fn probe_variation(
    model: &Model,
    world: &CollisionWorld,
    j: usize,
    (q0, q1): (&[Real], &[Real]),
    probes: &[Vec3],
) -> Real {
    let point = super::shape::ConvexShape::sphere(0.0).unwrap();
    let mut data = Data::new(model);
    let mut total = vec![0.0; probes.len()];
    let mut last: Option<Vec<Real>> = None;
    for t in 0..=400 {
        forward_kinematics(model, &mut data, &lerp(q0, q1, t as Real / 400.0)).unwrap();
        let pose = world.body_pose(model, &data, j);
        let d: Vec<Real> = probes
            .iter()
            .map(|p| {
                let at = Se3::new(Mat3::identity(), *p);
                let mut warm = super::warm::WarmStart::cold();
                separation_unchecked(
                    world.body_shape(j),
                    &pose,
                    &point,
                    &at,
                    &mut warm,
                    Real::INFINITY,
                )
                .distance
            })
            .collect();
        if let Some(prev) = &last {
            for (v, (a, b)) in total.iter_mut().zip(d.iter().zip(prev)) {
                *v += (a - b).abs();
            }
        }
        last = Some(d);
    }
    total.into_iter().fold(0.0, Real::max)
}

/// For random arms (random axes and origins, some prismatic joints) with random body
/// spheres, a third of them centred on their own joint's axis (whose turning then leaves
/// them in place), and random `q_a`, `q_b`: the distance from random fixed points to each
/// sphere changes along any part of the interval by no more than that part's bound (the
/// bound is on how far the body as a set moves, `docs/method.md#between-samples`).
#[test]
fn travel_bound_holds_on_random_arms() {
    let mut rng = 0x5eed_2020u64;
    let mut checked = 0;
    for seed in 0..12u64 {
        let n = 3 + (seed as usize % 5);
        let urdf = crate::algorithm::random_arm_urdf(n, seed + 1);
        let opts = crate::io::urdf::ModelOptions::with_tcp("tcp");
        let (model, geometry) =
            crate::io::urdf::from_str_with_geometry(&urdf, "random", None, &opts).unwrap();
        let mut options = CollisionOptions::default();
        for l in 1..=n {
            let mut u = |a: Real, b: Real| a + (b - a) * lcg(&mut rng);
            let mut c = [u(-0.2, 0.2), u(-0.2, 0.2), u(-0.2, 0.2), u(0.0, 0.08)];
            if l % 3 == 0 {
                // On the axis of the link's own joint (through its frame's origin).
                let axis = model.joints[l - 1].axis * u(-0.2, 0.2);
                (c[0], c[1], c[2]) = (axis.x, axis.y, axis.z);
            }
            options.body_points.insert(format!("l{l}"), vec![c]);
        }
        let world = CollisionWorld::new(&model, &geometry, &[], &options).unwrap();
        assert_eq!(world.num_bodies(), n);
        for _ in 0..20 {
            let qa: Vec<Real> = (0..n).map(|_| -2.0 + 4.0 * lcg(&mut rng)).collect();
            let step = 0.05 + lcg(&mut rng);
            let qb: Vec<Real> = qa
                .iter()
                .map(|a| (a + step * (2.0 * lcg(&mut rng) - 1.0)).clamp(-2.0, 2.0))
                .collect();
            // Sub-intervals [s0, s1] of [0, 1], the whole one included.
            let (s0, s1) = if checked % 3 == 0 {
                (0.0, 1.0)
            } else {
                let (a, b) = (lcg(&mut rng), lcg(&mut rng));
                (a.min(b), a.max(b))
            };
            let (q0, q1) = (lerp(&qa, &qb, s0), lerp(&qa, &qb, s1));
            let mut data = Data::new(&model);
            forward_kinematics(&model, &mut data, &q0).unwrap();
            for j in 0..n {
                let bound = world.travel_bound(j, &q0, &q1);
                let c = world.body_pose(&model, &data, j).trans;
                let probes = probes_around(&c, 6, 0.6, &mut rng);
                let v = probe_variation(&model, &world, j, (&q0, &q1), &probes);
                assert!(
                    v <= bound * (1.0 + 1e-9) + 1e-12,
                    "arm {seed}, body {j}: a distance changes by {v} > bound {bound}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
}

/// The bundled Panda (cylinders and spheres, many of them on joint axes, the hand a
/// box): for random joint intervals, every moving body's distance to random points and
/// every candidate self pair's distance change by no more than the bounds, the pairs'
/// with the joint after the lower body capped by that body's own turning about its axis.
#[test]
fn travel_bounds_hold_on_the_panda() {
    let (model, geometry) = panda();
    let world = CollisionWorld::new(&model, &geometry, &[], &CollisionOptions::default()).unwrap();
    let mut rng = 0x7a11_2026u64;
    let nq = model.nq();
    let nb = world.num_moving;
    let mut data = Data::new(&model);
    let mut capped = 0;
    for round in 0..6 {
        let qa: Vec<Real> = (0..nq)
            .map(|i| SEED[i] + 0.8 * (2.0 * lcg(&mut rng) - 1.0))
            .collect();
        let qb: Vec<Real> = qa
            .iter()
            .map(|a| a + 0.4 * (2.0 * lcg(&mut rng) - 1.0))
            .collect();
        forward_kinematics(&model, &mut data, &qa).unwrap();
        for j in (round % 2..nb).step_by(2) {
            let bound = world.travel_bound(j, &qa, &qb);
            let c = world.body_pose(&model, &data, j).trans;
            let probes = probes_around(&c, 4, 0.5, &mut rng);
            let v = probe_variation(&model, &world, j, (&qa, &qb), &probes);
            assert!(v <= bound * (1.0 + 1e-9) + 1e-12, "body {j}: {v} > {bound}");
        }
        let dq: Vec<Real> = qa.iter().zip(&qb).map(|(a, b)| (b - a).abs()).collect();
        let qmax: Vec<Real> = qa
            .iter()
            .zip(&qb)
            .map(|(a, b)| a.abs().max(b.abs()))
            .collect();
        for p in (round..world.self_pairs.len()).step_by(23) {
            let Some(bound) = world.pair_travel(p, &dq, &qmax) else {
                continue;
            };
            let (x, y) = world.self_pairs[p];
            let mut total = 0.0;
            let mut last = None;
            for t in 0..=200 {
                forward_kinematics(&model, &mut data, &lerp(&qa, &qb, t as Real / 200.0)).unwrap();
                let (px, py) = (
                    world.body_pose(&model, &data, x),
                    world.body_pose(&model, &data, y),
                );
                let mut warm = super::warm::WarmStart::cold();
                let d = separation_unchecked(
                    world.body_shape(x),
                    &px,
                    world.body_shape(y),
                    &py,
                    &mut warm,
                    Real::INFINITY,
                )
                .distance;
                if let Some(prev) = last {
                    total += (d - prev as Real).abs();
                }
                last = Some(d);
            }
            let (bx, by) = (world.model_body(x), world.model_body(y));
            let (lower, upper) = if bx <= by { (bx, y) } else { (by, x) };
            let first = lower.map_or(0, |b| b + 1);
            if bound < 0.5 * world.travel.travel(upper, first, &dq, &qmax) {
                capped += 1;
            }
            assert!(
                total <= bound * (1.0 + 1e-9) + 1e-9,
                "pair ({x}, {y}): {total} > {bound}"
            );
        }
    }
    // Pairs whose bound the symmetry made much tighter were among those checked.
    assert!(capped > 5, "{capped}");
}

fn panda() -> (Model, crate::model::GeometryModel) {
    crate::io::urdf::panda_with_geometry(&crate::io::ModelOptions::default()).unwrap()
}

fn plate(id: &str, size: [Real; 3], at: Vec3) -> ObstacleSpec {
    ObstacleSpec {
        id: id.into(),
        shape: ShapeSpec::Box { size },
        pose: Se3::new(Mat3::identity(), at),
    }
}

const SEED: [Real; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// A path of `rows` rows from the seed turning joints 1 and 4 by up to 0.6 rad, its
/// field computed and recorded at each row as the evaluation does.
fn recorded_path(
    model: &Model,
    world: &CollisionWorld,
    scratch: &mut super::world::CollisionScratch,
    rows: usize,
) -> Vec<Vec<Real>> {
    let mut end = SEED.to_vec();
    end[0] += 0.6;
    end[3] += 0.4;
    let path: Vec<Vec<Real>> = (0..rows)
        .map(|k| lerp(&SEED, &end, k as Real / (rows - 1) as Real))
        .collect();
    let mut data = Data::new(model);
    scratch.reset();
    for (k, q) in path.iter().enumerate() {
        forward_kinematics(model, &mut data, q).unwrap();
        let f = world.sample(model, &data, scratch, 0.01);
        assert!(f.contact.is_none(), "row {k} in contact");
        world.record_sample(k, q, scratch);
    }
    path
}

/// A path well clear of the table certifies from the rows' recorded distances alone:
/// no point inside an interval, no distance query.
#[test]
fn clear_path_needs_no_subdivision() {
    let (model, geometry) = panda();
    let obstacles = [plate("table", [1.2, 1.2, 0.04], Vec3::new(0.4, 0.0, -0.3))];
    let world =
        CollisionWorld::new(&model, &geometry, &obstacles, &CollisionOptions::default()).unwrap();
    let mut scratch = world.scratch();
    let path = recorded_path(&model, &world, &mut scratch, 21);
    let mut data = Data::new(&model);
    let checks = PathChecks {
        obstacles: true,
        self_collision: None,
    };
    let stats = world
        .certify_path(&model, &mut data, &mut scratch, &path, checks)
        .unwrap();
    assert_eq!(stats.intervals, 20);
    assert_eq!((stats.subdivided, stats.points, stats.queries), (0, 0, 0));
    // Without the recorded rows the rows are queried, and nothing more.
    scratch.reset();
    let cold = world
        .certify_path(&model, &mut data, &mut scratch, &path, checks)
        .unwrap();
    assert_eq!((cold.subdivided, cold.points), (0, 0));
    assert!(cold.queries >= 21, "{cold:?}");
}

/// A 2 mm plate where the hand is halfway between two rows: both rows clear, the
/// interval caught with the plate named, the distance at the reported point (a plain
/// cold query) within the resolution; the plate 0.3 m higher up is certified clear.
#[test]
fn thin_plate_between_two_rows_is_caught() {
    let (model, geometry) = panda();
    let mut end = SEED.to_vec();
    end[0] += 1.2;
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &lerp(&SEED, &end, 0.5)).unwrap();
    let hand = model.frames[model.tcp_frame].body.unwrap();
    let mid = data.omi[hand].act_point(&Vec3::zeros());
    // Thin across the hand's motion (joint 1 turns it about z: along the tangent).
    let tangent = Vec3::new(-mid.y, mid.x, 0.0).normalize();
    let turn = nalgebra::Rotation3::rotation_between(&Vec3::x(), &tangent).unwrap();
    for (lift, caught) in [(0.0, true), (0.3, false)] {
        let mut o = plate(
            "plate",
            [0.002, 0.05, 0.05],
            mid + Vec3::new(0.0, 0.0, lift),
        );
        o.pose = Se3::new(*turn.matrix(), o.pose.trans);
        let world =
            CollisionWorld::new(&model, &geometry, &[o], &CollisionOptions::default()).unwrap();
        let mut scratch = world.scratch();
        let path = vec![SEED.to_vec(), end.clone()];
        for (k, q) in path.iter().enumerate() {
            forward_kinematics(&model, &mut data, q).unwrap();
            let f = world.sample(&model, &data, &mut scratch, 0.01);
            assert!(f.contact.is_none(), "row {k} touches the plate");
            world.record_sample(k, q, &mut scratch);
        }
        let checks = PathChecks {
            obstacles: true,
            self_collision: None,
        };
        let r = world.certify_path(&model, &mut data, &mut scratch, &path, checks);
        if !caught {
            let stats = r.unwrap();
            assert_eq!(stats.intervals, 1);
            continue;
        }
        let hit = r.unwrap_err();
        assert_eq!((hit.interval, hit.other), (0, PathOther::Obstacle(0)));
        assert!(hit.s > 0.0 && hit.s < 1.0, "{hit:?}");
        forward_kinematics(&model, &mut data, &lerp(&SEED, &end, hit.s)).unwrap();
        let d = world.pair_distance(&model, &data, hit.body, 0).unwrap();
        assert!(d.distance <= BETWEEN_EPSILON, "{hit:?}: {}", d.distance);
        // Deep inside at the middle.
        forward_kinematics(&model, &mut data, &lerp(&SEED, &end, 0.5)).unwrap();
        let f = world.sample(&model, &data, &mut world.scratch(), 0.01);
        assert!(f.contact.is_some());
    }
}

/// Soundness against dense sampling: on random intervals of the Panda among boxes, with
/// both ends clear (steps up to 0.5 rad per joint near the seed, or up to 3 rad through a random
/// configuration), whenever one of 400 evenly spaced points inside touches an
/// obstacle (or overlaps itself) the certifier reports a contact, and every contact it
/// reports is one: the plain distance at its point is within the resolution.
#[test]
fn certifier_agrees_with_dense_sampling() {
    let (model, geometry) = panda();
    let obstacles = [
        plate("table", [1.2, 1.2, 0.04], Vec3::new(0.45, 0.0, -0.02)),
        plate("post", [0.05, 0.05, 0.8], Vec3::new(0.45, 0.25, 0.4)),
        plate("shelf", [0.3, 0.3, 0.01], Vec3::new(0.5, -0.2, 0.45)),
    ];
    let world =
        CollisionWorld::new(&model, &geometry, &obstacles, &CollisionOptions::default()).unwrap();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &SEED).unwrap();
    let filter = world.self_collision_filter(&model, &data);
    let mut scratch = world.scratch();
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    let mut rng = 0x7e57_2020u64;
    let (mut tried, mut hits, mut self_hits) = (0, 0, 0);
    while tried < 150 {
        // Near the seed with steps up to 0.5 rad; one time in three through a random
        // configuration in self-contact, the ends moved apart along a random direction
        // until both are clear.
        let wide = tried % 3 == 2;
        let qa: Vec<Real> = (0..7)
            .map(|i| (SEED[i] + (2.0 * lcg(&mut rng) - 1.0) * 0.8).clamp(lo[i], hi[i]))
            .collect();
        let mut qb: Vec<Real> = qa
            .iter()
            .enumerate()
            .map(|(i, a)| (a + (2.0 * lcg(&mut rng) - 1.0) * 0.5).clamp(lo[i], hi[i]))
            .collect();
        let mut qa = qa;
        if wide {
            let u: Vec<Real> = (0..7).map(|_| 2.0 * lcg(&mut rng) - 1.0).collect();
            let qc: Vec<Real> = (0..7)
                .map(|i| lo[i] + (hi[i] - lo[i]) * lcg(&mut rng))
                .collect();
            forward_kinematics(&model, &mut data, &qc).unwrap();
            scratch.reset();
            if world
                .self_collision(&model, &data, &mut scratch, &filter)
                .is_none()
            {
                continue;
            }
            let mut found = false;
            for t in 1..=15 {
                let t = t as Real * 0.1;
                qa = (0..7)
                    .map(|i| (qc[i] - t * u[i]).clamp(lo[i], hi[i]))
                    .collect();
                qb = (0..7)
                    .map(|i| (qc[i] + t * u[i]).clamp(lo[i], hi[i]))
                    .collect();
                let clear = |q: &[Real], data: &mut Data, scratch: &mut _| {
                    forward_kinematics(&model, data, q).unwrap();
                    world.sample(&model, data, scratch, 0.01).contact.is_none()
                        && world
                            .self_collision(&model, data, scratch, &filter)
                            .is_none()
                };
                scratch.reset();
                if clear(&qa, &mut data, &mut scratch) && clear(&qb, &mut data, &mut scratch) {
                    found = true;
                    break;
                }
            }
            if !found {
                continue;
            }
        }
        let in_contact = |q: &[Real], data: &mut Data, scratch: &mut _| {
            forward_kinematics(&model, data, q).unwrap();
            let f = world.sample(&model, data, scratch, 0.01);
            (
                f.contact.is_some(),
                world
                    .self_collision(&model, data, scratch, &filter)
                    .is_some(),
            )
        };
        scratch.reset();
        if in_contact(&qa, &mut data, &mut scratch) != (false, false)
            || in_contact(&qb, &mut data, &mut scratch) != (false, false)
        {
            continue;
        }
        tried += 1;
        let (mut dense_obstacle, mut dense_self) = (false, false);
        for t in 1..400 {
            let (o, s) = in_contact(&lerp(&qa, &qb, t as Real / 400.0), &mut data, &mut scratch);
            dense_obstacle |= o;
            dense_self |= s;
        }
        let path = vec![qa.clone(), qb.clone()];
        for self_check in [false, true] {
            let checks = PathChecks {
                obstacles: !self_check,
                self_collision: self_check.then_some(&filter),
            };
            scratch.reset();
            let r = world.certify_path(&model, &mut data, &mut scratch, &path, checks);
            let dense = if self_check {
                dense_self
            } else {
                dense_obstacle
            };
            match r {
                Ok(_) => assert!(!dense, "missed a contact (self: {self_check})"),
                Err(hit) => {
                    forward_kinematics(&model, &mut data, &lerp(&qa, &qb, hit.s)).unwrap();
                    let d = match hit.other {
                        PathOther::Obstacle(h) => {
                            hits += 1;
                            world
                                .pair_distance(&model, &data, hit.body, h)
                                .unwrap()
                                .distance
                        }
                        PathOther::Body(b) => {
                            self_hits += 1;
                            super::distance::distance(
                                world.body_shape(hit.body),
                                &world.body_pose(&model, &data, hit.body),
                                world.body_shape(b),
                                &world.body_pose(&model, &data, b),
                            )
                            .unwrap()
                            .distance
                        }
                    };
                    assert!(d <= BETWEEN_EPSILON + 1e-9, "{hit:?}: distance {d}");
                }
            }
        }
    }
    assert!(hits > 5 && self_hits > 0, "{hits} {self_hits}");
}
