//! Collision field benchmarks (issue 4): distance per pair (capsule–box, hull–box,
//! hull–hull; ours warm and cold against parry's `query::distance` on the same shapes),
//! and the whole field per sample for the bundled Panda and example-robot-data's Panda
//! (STL hulls; needs `PGSEL_ERD_DIR`) against 3 boxes: warm (consecutive samples of a
//! smooth path, scratch reused), cold (warm starts reset before every sample) and the
//! plain reference (every pair, cold, no pruning).
#![allow(clippy::unwrap_used, missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use parry3d_f64::math::{Isometry, Point};
use parry3d_f64::shape::{Capsule, ConvexPolyhedron, Cuboid};
use pgsel_core::algorithm::forward_kinematics;
use pgsel_core::collision::{
    distance, distance_warm, load_mesh_hull, CollisionOptions, CollisionWorld, ConvexShape,
    ObstacleSpec, ShapeSpec, WarmStart,
};
use pgsel_core::io::{urdf, ModelOptions};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::model::GeometryModel;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};

fn erd_root() -> Option<PathBuf> {
    let d = PathBuf::from(std::env::var("PGSEL_ERD_DIR").ok()?);
    d.ancestors()
        .map(PathBuf::from)
        .find(|c| c.join("robots/panda_description/urdf/panda.urdf").is_file())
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

/// Placements of a pair along a smooth relative motion (consecutive ones close).
fn pair_path(n: usize) -> Vec<(Se3, Se3)> {
    (0..n)
        .map(|k| {
            let s = k as Real / n as Real * std::f64::consts::TAU;
            let r = nalgebra::Rotation3::from_euler_angles(0.3 * s, 0.2 * s.sin(), s);
            let a = Se3::new(*r.matrix(), Vec3::new(0.25 * s.cos(), 0.25 * s.sin(), 0.3));
            (a, Se3::from_translation(Vec3::new(0.0, 0.0, -0.05)))
        })
        .collect()
}

fn iso(p: &Se3) -> Isometry<Real> {
    p.to_isometry()
}

fn bench_pairs(c: &mut Criterion) {
    let path = pair_path(256);
    let boxed = ConvexShape::cuboid([0.3, 0.2, 0.1]).unwrap();
    let parry_box = Cuboid::new(Vector3(0.15, 0.1, 0.05));
    let hull_pts: Vec<Vec3> = match erd_root() {
        Some(r) => pgsel_core::collision::load_mesh_vertices(
            &r.join("robots/panda_description/meshes/collision/link3.stl"),
            &Vec3::repeat(1.0),
        )
        .unwrap(),
        None => (0..150)
            .map(|i| {
                let t = i as Real * 2.399963;
                let z = 1.0 - 2.0 * (i as Real + 0.5) / 150.0;
                let r = (1.0 - z * z).sqrt();
                Vec3::new(0.06 * r * t.cos(), 0.05 * r * t.sin(), 0.1 * z)
            })
            .collect(),
    };
    let hull = ConvexShape::hull(&hull_pts).unwrap();
    let parry_hull = ConvexPolyhedron::from_convex_hull(
        &hull
            .hull_points()
            .unwrap()
            .iter()
            .map(|p| Point::from(*p))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let capsule = ConvexShape::capsule(0.05, 0.2).unwrap();
    // parry's capsules run along y: the same capsule as a segment along z.
    let parry_capsule = Capsule::new(Point::new(0.0, 0.0, -0.1), Point::new(0.0, 0.0, 0.1), 0.05);
    println!("hull: {} vertices", hull.hull_points().unwrap().len());

    let mut g = c.benchmark_group("pair");
    for (name, a, pa) in [
        (
            "capsule_box",
            &capsule,
            &parry_capsule as &dyn parry3d_f64::shape::Shape,
        ),
        (
            "hull_box",
            &hull,
            &parry_hull as &dyn parry3d_f64::shape::Shape,
        ),
    ] {
        let mut warm = WarmStart::cold();
        let mut k = 0;
        g.bench_function(format!("{name}/warm"), |bch| {
            bch.iter(|| {
                k = (k + 1) % path.len();
                let (x, y) = &path[k];
                black_box(distance_warm(a, x, &boxed, y, &mut warm).unwrap().distance)
            })
        });
        g.bench_function(format!("{name}/cold"), |bch| {
            bch.iter(|| {
                k = (k + 1) % path.len();
                let (x, y) = &path[k];
                black_box(distance(a, x, &boxed, y).unwrap().distance)
            })
        });
        g.bench_function(format!("{name}/parry"), |bch| {
            bch.iter(|| {
                k = (k + 1) % path.len();
                let (x, y) = &path[k];
                black_box(parry3d_f64::query::distance(&iso(x), pa, &iso(y), &parry_box).unwrap())
            })
        });
    }
    let shifted: Vec<(Se3, Se3)> = path
        .iter()
        .map(|(a, b)| {
            (
                *a,
                b.mul(&Se3::from_translation(Vec3::new(0.0, 0.0, -0.15))),
            )
        })
        .collect();
    let mut warm = WarmStart::cold();
    let mut k = 0;
    g.bench_function("hull_hull/warm", |bch| {
        bch.iter(|| {
            k = (k + 1) % shifted.len();
            let (x, y) = &shifted[k];
            black_box(
                distance_warm(&hull, x, &hull, y, &mut warm)
                    .unwrap()
                    .distance,
            )
        })
    });
    g.bench_function("hull_hull/cold", |bch| {
        bch.iter(|| {
            k = (k + 1) % shifted.len();
            let (x, y) = &shifted[k];
            black_box(distance(&hull, x, &hull, y).unwrap().distance)
        })
    });
    g.bench_function("hull_hull/parry", |bch| {
        bch.iter(|| {
            k = (k + 1) % shifted.len();
            let (x, y) = &shifted[k];
            black_box(
                parry3d_f64::query::distance(&iso(x), &parry_hull, &iso(y), &parry_hull).unwrap(),
            )
        })
    });
    g.finish();
}

#[allow(non_snake_case)]
fn Vector3(x: Real, y: Real, z: Real) -> Vec3 {
    Vec3::new(x, y, z)
}

/// FK of a smooth path (2 s at 100 Hz between two configurations), as `Data`s.
fn fk_path(model: &Model) -> Vec<Data> {
    let a = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let b = [1.2, 0.3, -0.5, -1.2, 0.4, 2.2, -0.3];
    (0..200)
        .map(|k| {
            let s = k as Real / 199.0;
            let q: Vec<Real> = a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect();
            let mut d = Data::new(model);
            forward_kinematics(model, &mut d, &q).unwrap();
            d
        })
        .collect()
}

fn bench_field_for(c: &mut Criterion, name: &str, (model, geometry): &(Model, GeometryModel)) {
    let world = CollisionWorld::new(
        model,
        geometry,
        &three_boxes(),
        &CollisionOptions::default(),
    )
    .unwrap();
    println!(
        "{name}: {} moving bodies, {} obstacles",
        world.num_bodies(),
        world.num_obstacles()
    );
    let datas = fk_path(model);
    let mut scratch = world.scratch();
    let mut g = c.benchmark_group(format!("field/{name}"));
    let mut k = 0;
    g.bench_function("warm", |bch| {
        bch.iter(|| {
            k = (k + 1) % datas.len();
            black_box(world.sample(model, &datas[k], &mut scratch, 0.01).cost)
        })
    });
    g.bench_function("cold", |bch| {
        bch.iter(|| {
            k = (k + 1) % datas.len();
            scratch.reset();
            black_box(world.sample(model, &datas[k], &mut scratch, 0.01).cost)
        })
    });
    g.bench_function("plain", |bch| {
        bch.iter(|| {
            k = (k + 1) % datas.len();
            black_box(world.sample_reference(model, &datas[k], 0.01).cost)
        })
    });
    g.finish();
}

fn bench_field(c: &mut Criterion) {
    let panda = urdf::panda_with_geometry(&ModelOptions::default()).unwrap();
    bench_field_for(c, "bundled_panda", &panda);
    if let Some(root) = erd_root() {
        let mut o = ModelOptions {
            tcp: Some("panda_hand_tcp".into()),
            ..Default::default()
        };
        o.package_dirs
            .insert("example-robot-data".into(), root.clone());
        let m = urdf::from_file_with_geometry(
            &root.join("robots/panda_description/urdf/panda.urdf"),
            &o,
        )
        .unwrap();
        bench_field_for(c, "erd_panda", &m);
    } else {
        println!("erd_panda: skipped (set PGSEL_ERD_DIR)");
    }
    let _ = load_mesh_hull; // (meshes load through CollisionWorld::new)
}

criterion_group!(benches, bench_pairs, bench_field);
criterion_main!(benches);
