//! The between-samples certifier (`between.rs`): its travel bound against the actual
//! travel of body points on random arms, a clear path without subdivision, a thin plate
//! caught between two samples, and soundness against dense sampling on the Panda.
#![allow(clippy::unwrap_used)]

use super::between::{PathChecks, PathOther, BETWEEN_EPSILON};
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

/// For random arms (random axes and origins, some prismatic joints) with random body
/// spheres, and random `q_a`, `q_b`: the length of the path that points on each sphere
/// travel (summed over 400 steps, so at least their displacement over any part) never
/// exceeds the bound of that part of the interval.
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
            let pts = vec![[u(-0.2, 0.2), u(-0.2, 0.2), u(-0.2, 0.2), u(0.0, 0.08)]];
            options.body_points.insert(format!("l{l}"), pts);
        }
        let world = CollisionWorld::new(&model, &geometry, &[], &options).unwrap();
        assert_eq!(world.num_bodies(), n);
        let mut data = Data::new(&model);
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
            for j in 0..n {
                let bound = world.travel_bound(j, &q0, &q1);
                let shape = world.body_shape(j);
                let r = shape.bound_radius;
                let dirs: Vec<Vec3> = (0..6)
                    .map(|_| {
                        let v = Vec3::new(
                            2.0 * lcg(&mut rng) - 1.0,
                            2.0 * lcg(&mut rng) - 1.0,
                            2.0 * lcg(&mut rng) - 1.0,
                        );
                        v / v.norm() * r
                    })
                    .collect();
                let mut length = vec![0.0; dirs.len()];
                let mut last: Option<Vec<Vec3>> = None;
                for t in 0..=400 {
                    let q = lerp(&q0, &q1, t as Real / 400.0);
                    forward_kinematics(&model, &mut data, &q).unwrap();
                    let pose = world.body_pose(&model, &data, j);
                    let c = pose.act_point(&shape.bound_center);
                    let pts: Vec<Vec3> = dirs.iter().map(|d| c + d).collect();
                    if let Some(prev) = &last {
                        for (l, (p, o)) in length.iter_mut().zip(pts.iter().zip(prev)) {
                            *l += (p - o).norm();
                        }
                    }
                    last = Some(pts);
                }
                for l in &length {
                    assert!(
                        *l <= bound * (1.0 + 1e-12) + 1e-12,
                        "arm {seed}, body {j}: a point travels {l} > bound {bound}"
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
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
