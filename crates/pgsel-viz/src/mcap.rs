//! A Foxglove recording of a ranking (`pgsel rank --mcap`, `docs/visualization.md`).
//!
//! Written with the `mcap` crate's own [`mcap::Writer`] (header `library` "pgsel
//! VERSION", zstd chunks) into any `Write + Seek`; messages are Foxglove's published
//! schemas, protobuf-encoded from the typed structs of the `foxglove` crate (schema data:
//! their `FileDescriptorSet`), plus one JSON channel of our own (`pgsel.Sample`). Nothing
//! is global: two recordings can be written at once from two threads, and the bytes
//! depend only on the inputs.
//!
//! Each chosen grasp is replayed in its own time window, one after the other, with a
//! [`GAP`] between windows; an infeasible grasp is replayed up to the sample where it
//! failed ([`replayed`]), its failing link highlighted. Topics:
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | `world` → every link, `object`, `tcp`, per sample |
//! | `/pgsel/robot` | `foxglove.SceneUpdate` | the robot, once, frame-locked to its links |
//! | `/pgsel/obstacles` | `foxglove.SceneUpdate` | obstacles coloured by this grasp's clearance, per window |
//! | `/pgsel/object` | `foxglove.SceneUpdate` | the held object on frame `object`, per window |
//! | `/pgsel/grasp` | `foxglove.SceneUpdate` | TCP path, label, highlighted failing link, per window |
//! | `/pgsel/series` | `pgsel.Sample` (JSON) | per-sample clearance, torque, effort, mass, manipulability |
mod channels;
mod entities;
mod geometry;
mod series;
mod types;

use std::io::{Cursor, Seek, Write};

use foxglove::messages::FrameTransforms;
use pgsel_core::algorithm::{forward_kinematics, update_frame_placements};
use pgsel_core::collision::CollisionWorld;
use pgsel_core::grasp::{GraspReport, RankReport, ReasonCode, Scene};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::model::Data;
use pgsel_core::spatial::Se3;

use channels::{Channels, Topic};
pub use entities::{clearance_color, label_text};
use entities::{
    delete_all, highlight_entities, label_entity, object_entity, obstacle_entities, path_entity,
    robot_entities, secs, transform,
};
pub use series::{sample_schema, SAMPLE_SCHEMA_NAME};
pub use types::{
    Attachment, GraspChoice, McapError, McapOptions, Recording, Window, GAP, WORLD_FRAME,
};

/// The options `pgsel rank --mcap` uses: these grasps, and the scene file and the
/// ranking's JSON document (with trajectories and series, compact) attached.
pub fn options_with_inputs(grasps: GraspChoice, scene: &Scene, report: &RankReport) -> McapOptions {
    let name = scene
        .source
        .file
        .file_name()
        .map_or_else(|| "scene".into(), |f| f.to_string_lossy().into_owned());
    let media_type = match scene.source.format {
        pgsel_core::grasp::scene::Format::Json => "application/json",
        pgsel_core::grasp::scene::Format::Yaml => "application/yaml",
    };
    McapOptions {
        grasps,
        attachments: vec![
            Attachment {
                name,
                media_type: media_type.into(),
                data: scene.source.text.clone().into_bytes(),
            },
            Attachment {
                name: "ranking.json".into(),
                media_type: "application/json".into(),
                data: serde_json::to_vec(&report.to_json(true)).unwrap_or_default(),
            },
        ],
    }
}

/// The recording as bytes (see [`write_mcap`]).
///
/// # Errors
/// As [`write_mcap`].
pub fn mcap_bytes(
    scene: &Scene,
    report: &RankReport,
    options: &McapOptions,
) -> Result<(Vec<u8>, Recording), McapError> {
    let mut out = Cursor::new(Vec::new());
    let rec = write_mcap(&mut out, scene, report, options)?;
    Ok((out.into_inner(), rec))
}

/// Write the recording of `report` (ranked from `scene`, with trajectories) to `out`.
///
/// # Errors
/// [`McapError`]: grasps that are not in the scene, a report without trajectories, a
/// collision world that does not build, or a failed write.
pub fn write_mcap<W: Write + Seek>(
    out: W,
    scene: &Scene,
    report: &RankReport,
    options: &McapOptions,
) -> Result<Recording, McapError> {
    let chosen = choose(report, &options.grasps)?;
    let mut rec = Recording::default();
    let model = scene.placed_model();
    let world = CollisionWorld::new(&model, &scene.geometry, &scene.obstacles, &scene.collision)
        .map_err(|e| McapError::Scene(e.to_string()))?;
    let mut w = Channels::new(out)?;

    let robot = robot_entities(scene, &model, &mut rec.warnings);
    w.scene_update(Topic::Robot, 0, Vec::new(), robot)?;

    let mut data = Data::new(&model);
    let mut start: u64 = 0;
    for &g in &chosen {
        let gr = &report.grasps[g];
        let Some(Some(traj)) = gr.trajectory.as_ref() else {
            if gr.trajectory.is_none() {
                return Err(McapError::NoTrajectories);
            }
            // IK failed at sample 0: a window with the label and the object only.
            let window = replay_empty(&mut w, scene, report, gr, start)?;
            start = window.end_ns + secs(GAP);
            rec.windows.push(window);
            continue;
        };
        let n = replayed(gr, traj.q.len().min(traj.t.len()));
        // The approach's rows before the transport and the retreat's after it, one `dt'`
        // apart (`docs/visualization.md`); the approach's last row and the retreat's first
        // are the transport's first and last samples, so they are not repeated.
        let approach = gr
            .approach
            .as_ref()
            .map_or(&[][..], |a| &a.q[..a.q.len().saturating_sub(1)]);
        let retreat = gr
            .retreat
            .as_ref()
            .map_or(&[][..], |a| a.q.get(1..).unwrap_or(&[]));
        let ahead = secs(approach.len() as Real * report.dt);
        let times: Vec<u64> = traj.t[..n]
            .iter()
            .map(|&t| start + ahead + secs(t))
            .collect();
        let first = *times.first().unwrap_or(&(start + ahead));
        for (i, q) in approach.iter().enumerate() {
            let back = secs((approach.len() - i) as Real * report.dt);
            let at = first.saturating_sub(back);
            row_transforms(
                &mut w,
                scene,
                &model,
                &mut data,
                q,
                at,
                &object_pose(report, 0),
            )?;
        }
        let mut end = *times.last().unwrap_or(&start);
        // Per obstacle, the smallest distance to any arm body over the replayed samples.
        let mut clearance = vec![Real::INFINITY; world.num_obstacles()];
        let mut tcp_path = Vec::with_capacity(n);
        for k in 0..n {
            forward_kinematics(&model, &mut data, &traj.q[k])
                .map_err(|e| McapError::Scene(e.to_string()))?;
            update_frame_placements(&model, &mut data);
            let tcp = data.omf[scene.tcp.frame].mul(&scene.tcp.offset);
            tcp_path.push(tcp.trans);
            for (h, c) in clearance.iter_mut().enumerate() {
                for b in 0..world.num_bodies() {
                    if let Ok(d) = world.pair_distance(&model, &data, b, h) {
                        *c = c.min(d.distance);
                    }
                }
            }
            let object = object_pose(report, k);
            w.transforms(times[k], &model, &data, &tcp, &object)?;
            let msg = series::sample_message(gr, k, traj.t[k], times[k]);
            w.json(Topic::Series, times[k], &msg)?;
        }
        let placed = object_pose(report, report.object_trajectory.t.len().saturating_sub(1));
        for q in retreat {
            end += secs(report.dt);
            row_transforms(&mut w, scene, &model, &mut data, q, end, &placed)?;
        }
        let life = end - start + secs(GAP);
        let obstacles = obstacle_entities(&world, &clearance, scene.params.delta, start, life);
        w.scene_update(Topic::Obstacles, start, delete_all(start), obstacles)?;
        let object = object_entity(scene, start, life)?;
        w.scene_update(Topic::Object, start, delete_all(start), vec![object])?;
        let mut entities = vec![path_entity(gr, &tcp_path, start, life)];
        entities.push(label_entity(gr, tcp_path.first(), start, life));
        entities.extend(highlight_entities(scene, &model, gr, start, life));
        w.scene_update(Topic::Grasp, start, delete_all(start), entities)?;
        rec.windows.push(Window {
            grasp: g,
            id: gr.id.clone(),
            start_ns: start,
            end_ns: end,
            samples: n,
        });
        start = end + secs(GAP);
    }
    w.finish(scene, report, options, &rec)?;
    Ok(rec)
}

/// The frames of one approach or retreat row `q` at `ns`, the object (not held) at
/// `object`: transforms only, no series message (a row is not a transport sample).
fn row_transforms<W: Write + Seek>(
    w: &mut Channels<W>,
    scene: &Scene,
    model: &pgsel_core::Model,
    data: &mut Data,
    q: &[Real],
    ns: u64,
    object: &Se3,
) -> Result<(), McapError> {
    forward_kinematics(model, data, q).map_err(|e| McapError::Scene(e.to_string()))?;
    update_frame_placements(model, data);
    let tcp = data.omf[scene.tcp.frame].mul(&scene.tcp.offset);
    w.transforms(ns, model, data, &tcp, object)
}

/// How many of a grasp's `solved` samples are replayed: all of a feasible grasp's; an
/// infeasible one's up to and including the sample its check failed at (an IK failure's
/// trajectory already ends before that sample). A blocked approach or retreat is not a
/// transport sample (its `sample` is a row of the path): what was solved is replayed.
pub fn replayed(g: &GraspReport, solved: usize) -> usize {
    match &g.reason {
        Some(r)
            if !matches!(
                r.code,
                ReasonCode::IkFailed
                    | ReasonCode::JointStep
                    | ReasonCode::ApproachBlocked
                    | ReasonCode::RetreatBlocked
            ) =>
        {
            r.sample.map_or(solved, |k| solved.min(k + 1))
        }
        _ => solved,
    }
}

/// The grasps to replay, as report indices.
fn choose(report: &RankReport, choice: &GraspChoice) -> Result<Vec<usize>, McapError> {
    let order = report.order();
    Ok(match choice {
        GraspChoice::Best(n) => order.into_iter().take(*n).collect(),
        GraspChoice::All => order,
        GraspChoice::Ids(ids) => {
            let mut out = Vec::with_capacity(ids.len());
            for id in ids {
                match report.grasps.iter().position(|g| &g.id == id) {
                    Some(i) => out.push(i),
                    None => {
                        let mut known: Vec<&str> = report
                            .grasps
                            .iter()
                            .take(8)
                            .map(|g| g.id.as_str())
                            .collect();
                        if report.grasps.len() > 8 {
                            known.push("...");
                        }
                        return Err(McapError::UnknownGrasp {
                            id: id.clone(),
                            known: known.join(", "),
                        });
                    }
                }
            }
            out
        }
    })
}

fn object_pose(report: &RankReport, k: usize) -> Se3 {
    let o = &report.object_trajectory;
    let p = o.position.get(k).copied().unwrap_or([0.0; 3]);
    let q = o.quaternion.get(k).copied().unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[3], q[0], q[1], q[2],
    ));
    Se3::new(
        *uq.to_rotation_matrix().matrix(),
        Vec3::new(p[0], p[1], p[2]),
    )
}

/// A window for a grasp with no solved sample: the object at its first pose and the
/// label, for [`GAP`].
fn replay_empty<W: Write + Seek>(
    w: &mut Channels<W>,
    scene: &Scene,
    report: &RankReport,
    g: &GraspReport,
    start: u64,
) -> Result<Window, McapError> {
    let life = secs(GAP);
    let object = object_pose(report, 0);
    w.write_proto(
        Topic::Tf,
        start,
        &FrameTransforms {
            transforms: vec![transform(start, WORLD_FRAME, "object", &object)],
        },
    )?;
    let o = object_entity(scene, start, life)?;
    w.scene_update(Topic::Object, start, delete_all(start), vec![o])?;
    let label = label_entity(g, Some(&object.trans), start, life);
    w.scene_update(Topic::Grasp, start, delete_all(start), vec![label])?;
    w.scene_update(Topic::Obstacles, start, delete_all(start), Vec::new())?;
    Ok(Window {
        grasp: g.index,
        id: g.id.clone(),
        start_ns: start,
        end_ns: start,
        samples: 0,
    })
}
