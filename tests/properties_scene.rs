//! Issue 15, property test (proptest): writing a scene and reading it back gives the same
//! scene. Random valid [`SceneFile`]s (robot seed and base, object, keyframes, grasps with
//! awkward ids, every obstacle shape, weights, parameters) are written as JSON and as
//! YAML, parsed back to an equal `SceneFile`, and validated into `Scene`s equal to the
//! one validated from the original (compared field by field through `Debug`, which
//! prints every `f64` exactly).
//!
//! Fixed RNG seed (`RngSeed::Fixed`): failures reproduce.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use pgsel_core::grasp::scene::{parse_scene_text, Format};
use pgsel_core::grasp::scene::{
    BoxSpec, CapsuleSpec, ConvexSpec, CylinderSpec, GraspSpec, HalfspacesSpec, InertiaSpec,
    KeyframeSpec, ManipulabilityJacobian, ObjectSpec, ObstacleEntry, ParamsSpec, PoseSpec,
    RobotSpec, SceneFile, SphereSpec, TrajectorySpec, WeightsSpec,
};
use pgsel_core::grasp::{scene_from_spec, scene_from_text, Profile, Scene};
use pgsel_core::Model;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn unit_quaternion() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0..1.0f64)
        .prop_filter("a direction", |q| {
            q.iter().map(|x| x * x).sum::<f64>() > 0.01
        })
        .prop_map(|q| {
            let u =
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
            [u.i, u.j, u.k, u.w]
        })
}

fn pose(reach: f64) -> impl Strategy<Value = PoseSpec> {
    (prop::array::uniform3(-reach..reach), unit_quaternion()).prop_map(|(position, quaternion)| {
        PoseSpec {
            position,
            quaternion,
        }
    })
}

fn inertia() -> impl Strategy<Value = InertiaSpec> {
    (
        prop::array::uniform3(1e-4..0.1f64),
        prop::array::uniform3(-3.2..3.2f64),
    )
        .prop_map(|(s, a)| {
            let r = Rotation3::from_euler_angles(a[0], a[1], a[2]).into_inner();
            let m = r
                * Matrix3::from_diagonal(&Vector3::new(s[1] + s[2], s[0] + s[2], s[0] + s[1]))
                * r.transpose();
            InertiaSpec {
                ixx: m[(0, 0)],
                iyy: m[(1, 1)],
                izz: m[(2, 2)],
                ixy: m[(0, 1)],
                ixz: m[(0, 2)],
                iyz: m[(1, 2)],
            }
        })
}

/// Ids that YAML must quote: reserved words, numbers, indicators, unicode.
fn id() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z][a-z0-9_-]{0,8}",
        "[ -~]{1,10}",
        "\\PC{1,8}",
        prop::sample::select(vec![
            "yes", "null", "~", "1e3", "0x10", "- a", "a: b", "#c", "&x", "*y", "'q'", "\"d\"",
            " lead", "trail "
        ])
        .prop_map(str::to_string),
    ]
}

fn obstacle() -> impl Strategy<Value = ObstacleEntry> {
    let shape = prop_oneof![
        prop::array::uniform3(0.01..1.0f64).prop_map(|size| (
            Some(BoxSpec { size }),
            None,
            None,
            None,
            None,
            None
        )),
        (0.01..0.5f64).prop_map(|radius| (
            None,
            Some(SphereSpec { radius }),
            None,
            None,
            None,
            None
        )),
        (0.01..0.5f64, 0.01..1.0f64).prop_map(|(radius, height)| (
            None,
            None,
            Some(CylinderSpec { radius, height }),
            None,
            None,
            None
        )),
        (0.01..0.5f64, 0.01..1.0f64).prop_map(|(radius, length)| (
            None,
            None,
            None,
            Some(CapsuleSpec { radius, length }),
            None,
            None
        )),
        prop::array::uniform3(0.01..0.5f64).prop_map(|h| {
            let points = (0..8)
                .map(|k| {
                    [
                        if k & 1 == 0 { -h[0] } else { h[0] },
                        if k & 2 == 0 { -h[1] } else { h[1] },
                        if k & 4 == 0 { -h[2] } else { h[2] },
                    ]
                })
                .collect();
            (None, None, None, None, Some(ConvexSpec { points }), None)
        }),
        prop::array::uniform3(0.01..0.5f64).prop_map(|h| {
            let a = vec![
                [1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, -1.0, 0.0],
                [0.0, 0.0, 1.0],
                [0.0, 0.0, -1.0],
            ];
            let b = vec![h[0], h[0], h[1], h[1], h[2], h[2]];
            (None, None, None, None, None, Some(HalfspacesSpec { a, b }))
        }),
    ];
    (id(), pose(1.5), shape).prop_map(
        |(id, pose, (box_, sphere, cylinder, capsule, convex, halfspaces))| ObstacleEntry {
            id: Some(id),
            pose,
            box_,
            sphere,
            cylinder,
            capsule,
            convex,
            halfspaces,
        },
    )
}

fn scene_file() -> impl Strategy<Value = SceneFile> {
    let robot = (
        prop::collection::vec(0.05..0.95f64, 7),
        pose(0.3),
        pose(1.0),
    )
        .prop_map(|(f, tcp_offset, base)| {
            let panda = Model::panda();
            let seed = panda
                .joints
                .iter()
                .zip(&f)
                .map(|(j, f)| j.lower + f * (j.upper - j.lower))
                .collect::<Vec<_>>();
            let tcp_offset = PoseSpec {
                position: tcp_offset.position.map(|x| x / 3.0),
                ..tcp_offset
            };
            RobotSpec {
                urdf: "builtin:panda".into(),
                tcp: Some("panda_hand_tcp".into()),
                tcp_offset,
                base,
                seed: Some(seed.into()),
                locked: Default::default(),
                package_dirs: Default::default(),
                body_points: Default::default(),
            }
        });
    let object = (
        0.01..5.0f64,
        inertia(),
        prop::option::of((0.01..0.1f64, 0.01..0.3f64)),
    )
        .prop_map(|(mass, inertia, shape)| ObjectSpec {
            mass,
            inertia,
            shape: shape.map(
                |(radius, height)| pgsel_core::collision::ShapeSpec::Cylinder { radius, height },
            ),
        });
    let trajectory = (
        0.005..0.4f64,
        any::<bool>(),
        prop::collection::vec(
            (
                0.2..2.0f64,
                prop::array::uniform3(-0.8..0.8f64),
                unit_quaternion(),
            ),
            2..5,
        ),
    )
        .prop_map(|(dt_fraction, jerk, frames)| {
            let mut t = 0.0;
            let keyframes = frames
                .into_iter()
                .map(|(step, position, quaternion)| {
                    let k = KeyframeSpec {
                        t,
                        position,
                        quaternion,
                    };
                    t += step;
                    k
                })
                .collect::<Vec<KeyframeSpec>>();
            // At least 3 samples: dt at most 0.4 of the duration.
            let dt = keyframes.last().map_or(0.1, |k| k.t) * dt_fraction;
            TrajectorySpec {
                dt,
                profile: if jerk {
                    Profile::MinJerk
                } else {
                    Profile::Linear
                },
                keyframes,
            }
        });
    let grasps = prop::collection::vec(
        (
            id(),
            prop::array::uniform3(-0.1..0.1f64),
            unit_quaternion(),
            prop::option::of(0.0..0.08f64),
        ),
        1..6,
    )
    .prop_map(|g| {
        g.into_iter()
            .enumerate()
            .map(|(i, (id, position, quaternion, width))| GraspSpec {
                id: Some(format!("{id}#{i}")),
                position,
                quaternion,
                width,
            })
            .collect::<Vec<_>>()
    });
    let obstacles = prop::collection::vec(obstacle(), 0..4).prop_map(|o| {
        o.into_iter()
            .enumerate()
            .map(|(i, mut o)| {
                o.id = o.id.map(|s| format!("{s}#{i}"));
                o
            })
            .collect::<Vec<_>>()
    });
    let weights = prop::array::uniform4(0.0..10.0f64).prop_map(|w| WeightsSpec {
        collision: w[0] + 0.1,
        torque: w[1],
        safety: w[2],
        manipulability: w[3],
    });
    let params = (
        0.001..0.1f64,
        any::<bool>(),
        any::<[bool; 5]>(),
        0usize..40,
        1usize..300,
        1e-6..1e-3f64,
        1e-5..1e-2f64,
    )
        .prop_map(|(delta, full, b, restarts, iters, pt, ot)| {
            let mut p = ParamsSpec {
                delta,
                ..ParamsSpec::default()
            };
            p.manipulability_jacobian = if full {
                ManipulabilityJacobian::Full
            } else {
                ManipulabilityJacobian::Linear
            };
            p.allow_collision = b[0];
            p.checks.velocity_limit = b[1];
            p.checks.effort_limit = b[2];
            p.checks.object_collision = b[3];
            p.checks.self_collision = b[4];
            p.ik.restarts = restarts;
            p.ik.max_iterations = iters;
            p.ik.position_tolerance = pt;
            p.ik.orientation_tolerance = ot;
            p
        });
    (
        robot,
        prop::array::uniform3(-10.0..10.0f64),
        object,
        trajectory,
        grasps,
        obstacles,
        weights,
        params,
    )
        .prop_map(
            |(robot, gravity, object, trajectory, grasps, obstacles, weights, params)| SceneFile {
                robot,
                gravity,
                object,
                trajectory,
                grasps,
                grasps_file: Vec::new(),
                grasps_sample: None,
                gripper: None,
                obstacles,
                weights,
                params,
            },
        )
}

/// Everything a ranking reads from a scene, exactly (`{:?}` prints each `f64` so that it
/// reads back to the same bits).
fn contents(s: &Scene) -> String {
    format!(
        "{:?}",
        (
            &s.spec,
            (&s.base, &s.gravity, &s.tcp, &s.seed),
            (&s.object.mass, &s.object.inertia, &s.object.shape),
            &s.trajectory,
            s.grasps
                .iter()
                .map(|g| (&g.id, &g.t_cg, &g.width))
                .collect::<Vec<_>>(),
            &s.gripper,
            &s.obstacles,
            (&s.weights, &s.params),
            (&s.collision.body_points, &s.collision.allowed_contacts),
        )
    )
}

proptest! {
    #![proptest_config(Config { cases: 120, rng_seed: RngSeed::Fixed(0x15_0f), ..Config::default() })]

    #[test]
    fn a_scene_written_and_read_back_is_the_same_scene(spec in scene_file()) {
        let dir = Path::new(".");
        let original = scene_from_spec(spec.clone(), Path::new("<random>"), dir)
            .map_err(|e| TestCaseError::fail(format!("the generated scene is valid: {e}")))?;
        let want = contents(&original);
        let json = serde_json::to_string_pretty(&spec).unwrap();
        let yaml = serde_saphyr::to_string(&spec).unwrap();
        for (format, text, file) in [(Format::Json, &json, "s.json"), (Format::Yaml, &yaml, "s.yaml")] {
            let back = parse_scene_text(text, format, Path::new(file))
                .map_err(|e| TestCaseError::fail(format!("{format:?} reads back: {e}\n{text}")))?;
            prop_assert_eq!(&back, &spec, "{:?} round trip\n{}", format, text);
            let scene = scene_from_text(text, format, Path::new(file), dir)
                .map_err(|e| TestCaseError::fail(format!("{format:?} validates: {e}")))?;
            prop_assert_eq!(contents(&scene), want.clone(), "{:?}: the same Scene", format);
        }
    }
}
