//! The collision field of the bundled Panda against three boxes (the issue-4 benchmark
//! scene) N times along a smooth 200-sample path, warm-started, for instruction counts
//! under `valgrind --tool=callgrind`: `benches/instructions.sh` runs it with N and 0
//! samples and prints the difference / N. With `cold` before N the scratch is reset
//! before every sample (the cold query). With `erd` first, example-robot-data's Panda
//! with its collision meshes (found through `PGSEL_ERD_DIR`) instead of the bundled one.
#![allow(clippy::unwrap_used)]
use pgsel_core::algorithm::forward_kinematics;
use pgsel_core::collision::{CollisionOptions, CollisionWorld, ObstacleSpec, ShapeSpec};
use pgsel_core::io::{urdf, ModelOptions};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::spatial::Se3;
use pgsel_core::Data;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let erd = args.first().map(String::as_str) == Some("erd");
    if erd {
        args.remove(0);
    }
    let cold = args.first().map(String::as_str) == Some("cold");
    let Some(count) = args
        .get(usize::from(cold))
        .and_then(|c| c.parse::<usize>().ok())
    else {
        eprintln!("usage: field_calls [erd] [cold] COUNT");
        std::process::exit(2);
    };
    let b = |id: &str, size: [Real; 3], p: [Real; 3]| ObstacleSpec {
        id: id.into(),
        shape: ShapeSpec::Box { size },
        pose: Se3::from_translation(Vec3::from(p)),
    };
    let boxes = [
        b("table", [1.2, 1.2, 0.04], [0.45, 0.0, -0.02]),
        b("wall", [0.04, 1.0, 1.0], [0.75, 0.0, 0.5]),
        b("shelf", [0.3, 0.2, 0.02], [0.45, 0.35, 0.55]),
    ];
    let (model, geometry) = if erd {
        let root = std::path::PathBuf::from(std::env::var("PGSEL_ERD_DIR").unwrap());
        let mut o = ModelOptions {
            tcp: Some("panda_hand_tcp".into()),
            ..Default::default()
        };
        o.package_dirs
            .insert("example-robot-data".into(), root.clone());
        urdf::from_file_with_geometry(&root.join("robots/panda_description/urdf/panda.urdf"), &o)
            .unwrap()
    } else {
        urdf::panda_with_geometry(&ModelOptions::default()).unwrap()
    };
    let world =
        CollisionWorld::new(&model, &geometry, &boxes, &CollisionOptions::default()).unwrap();
    let a = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let z = [1.2, 0.3, -0.5, -1.2, 0.4, 2.2, -0.3];
    let datas: Vec<Data> = (0..200)
        .map(|k| {
            let s = k as Real / 199.0;
            let q: Vec<Real> = a.iter().zip(&z).map(|(x, y)| x + s * (y - x)).collect();
            let mut d = Data::new(&model);
            forward_kinematics(&model, &mut d, &q).unwrap();
            d
        })
        .collect();
    let mut scratch = world.scratch();
    let mut total = 0.0;
    for k in 0..count {
        // Back and forth along the path: consecutive samples stay close.
        let i = k % 398;
        let i = if i < 200 { i } else { 398 - i };
        if cold {
            scratch.reset();
        }
        total += world.sample(&model, &datas[i], &mut scratch, 0.01).cost;
    }
    println!("{total}");
}
