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
//! failed, its failing link highlighted. Topics:
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | `world` → every link, `object`, `tcp`, per sample |
//! | `/pgsel/robot` | `foxglove.SceneUpdate` | the robot, once, frame-locked to its links |
//! | `/pgsel/obstacles` | `foxglove.SceneUpdate` | obstacles coloured by this grasp's clearance, per window |
//! | `/pgsel/object` | `foxglove.SceneUpdate` | the held object on frame `object`, per window |
//! | `/pgsel/grasp` | `foxglove.SceneUpdate` | TCP path, label, highlighted failing link, per window |
//! | `/pgsel/series` | `pgsel.Sample` (JSON) | per-sample clearance, torque, effort, mass, manipulability |
mod geometry;
mod series;

use std::collections::BTreeMap;
use std::io::{Cursor, Seek, Write};
use std::str::FromStr;

use foxglove::messages::{
    Color, FrameTransform, FrameTransforms, KeyValuePair, LinePrimitive, SceneEntity,
    SceneEntityDeletion, SceneUpdate, TextPrimitive, Timestamp,
};
use foxglove::Encode;
use pgsel_core::algorithm::{forward_kinematics, update_frame_placements};
use pgsel_core::collision::{CollisionWorld, ObjectShape};
use pgsel_core::grasp::{GraspReport, RankReport, Scene};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::model::Data;
use pgsel_core::spatial::Se3;

use geometry::{add_convex, add_urdf_geometry, point, pose, rgba};
pub use series::{sample_schema, SAMPLE_SCHEMA_NAME};

/// Time between two grasps' windows (s): nothing moves in it.
pub const GAP: Real = 0.5;

/// The fixed frame every transform hangs from.
pub const WORLD_FRAME: &str = "world";

/// Which grasps to replay.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GraspChoice {
    /// The first `n` of the ranking's order (feasible best first, then infeasible).
    Best(usize),
    /// Every grasp, in the ranking's order.
    All,
    /// These grasp ids, in this order.
    Ids(Vec<String>),
}

impl Default for GraspChoice {
    fn default() -> Self {
        GraspChoice::Best(5)
    }
}

impl FromStr for GraspChoice {
    type Err = McapError;

    /// `all`, `best:N`, or a comma-separated list of grasp ids.
    fn from_str(s: &str) -> Result<Self, McapError> {
        let s = s.trim();
        if s == "all" {
            return Ok(GraspChoice::All);
        }
        if let Some(n) = s.strip_prefix("best:") {
            return match n.trim().parse::<usize>() {
                Ok(n) if n > 0 => Ok(GraspChoice::Best(n)),
                _ => Err(McapError::Choice(format!(
                    "'{s}': best:N needs a whole number N >= 1"
                ))),
            };
        }
        let ids: Vec<String> = s.split(',').map(|x| x.trim().to_string()).collect();
        if ids.iter().any(String::is_empty) {
            return Err(McapError::Choice(format!(
                "'{s}': expected all, best:N or comma-separated grasp ids (an id is empty)"
            )));
        }
        Ok(GraspChoice::Ids(ids))
    }
}

/// A file to attach to the recording.
#[derive(Clone, Debug)]
pub struct Attachment {
    /// Its name.
    pub name: String,
    /// Its media type.
    pub media_type: String,
    /// Its bytes.
    pub data: Vec<u8>,
}

/// Options of a recording.
#[derive(Clone, Debug, Default)]
pub struct McapOptions {
    /// Which grasps.
    pub grasps: GraspChoice,
    /// Files to attach (the CLI attaches the scene file and the ranking JSON).
    pub attachments: Vec<Attachment>,
}

/// One grasp's time window in the recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// The grasp's index in the report.
    pub grasp: usize,
    /// Its id.
    pub id: String,
    /// First log time (ns).
    pub start_ns: u64,
    /// Last log time (ns).
    pub end_ns: u64,
    /// Samples replayed.
    pub samples: usize,
}

/// What a recording holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// The windows, in order.
    pub windows: Vec<Window>,
    /// Things drawn differently than asked (a visual mesh that did not load, drawn as the
    /// link's collision shapes), one sentence each.
    pub warnings: Vec<String>,
}

/// Why a recording could not be made.
#[derive(Debug, thiserror::Error)]
pub enum McapError {
    /// `--mcap-grasps` does not parse.
    #[error("--mcap-grasps {0}")]
    Choice(String),
    /// A chosen grasp id is not in the scene.
    #[error("--mcap-grasps: no grasp '{id}' in the scene (its grasps: {known})")]
    UnknownGrasp {
        /// The id.
        id: String,
        /// Some of the scene's ids.
        known: String,
    },
    /// The report was ranked without trajectories.
    #[error("the ranking holds no joint trajectories: rank with trajectories to record it")]
    NoTrajectories,
    /// The scene's geometry cannot be built.
    #[error("{0}")]
    Scene(String),
    /// Writing failed.
    #[error("writing the recording: {0}")]
    Write(String),
}

fn write_err(e: impl std::fmt::Display) -> McapError {
    McapError::Write(e.to_string())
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
        let n = traj.q.len().min(traj.t.len());
        let times: Vec<u64> = traj.t[..n].iter().map(|&t| start + secs(t)).collect();
        let end = *times.last().unwrap_or(&start);
        let life = end - start + secs(GAP);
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
                        let mut known: Vec<&str> =
                            report.grasps.iter().take(8).map(|g| g.id.as_str()).collect();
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

/// Seconds to nanoseconds (negative times clamp to 0).
fn secs(t: Real) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn duration(ns: u64) -> foxglove::messages::Duration {
    foxglove::messages::Duration::new((ns / 1_000_000_000) as i32, (ns % 1_000_000_000) as u32)
}

fn delete_all(ns: u64) -> Vec<SceneEntityDeletion> {
    vec![SceneEntityDeletion {
        timestamp: Some(stamp(ns)),
        r#type: foxglove::messages::scene_entity_deletion::Type::All as i32,
        id: String::new(),
    }]
}

fn object_pose(report: &RankReport, k: usize) -> Se3 {
    let o = &report.object_trajectory;
    let p = o.position.get(k).copied().unwrap_or([0.0; 3]);
    let q = o.quaternion.get(k).copied().unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[3], q[0], q[1], q[2],
    ));
    Se3::new(*uq.to_rotation_matrix().matrix(), Vec3::new(p[0], p[1], p[2]))
}

/// A link's frame name: its own, unless it is the fixed frame's name.
fn link_frame(name: &str) -> String {
    if name == WORLD_FRAME {
        format!("robot/{name}")
    } else {
        name.to_string()
    }
}

fn entity(frame: &str, id: &str, ns: u64, life: u64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(ns)),
        frame_id: frame.to_string(),
        id: id.to_string(),
        lifetime: Some(duration(life)),
        frame_locked: true,
        metadata: Vec::new(),
        arrows: Vec::new(),
        cubes: Vec::new(),
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: Vec::new(),
        triangles: Vec::new(),
        texts: Vec::new(),
        models: Vec::new(),
    }
}

fn kv(key: &str, value: String) -> KeyValuePair {
    KeyValuePair {
        key: key.to_string(),
        value,
    }
}

const ROBOT: Color = Color {
    r: 0.85,
    g: 0.86,
    b: 0.88,
    a: 1.0,
};

/// The robot: each link's visual elements (meshes embedded), else its collision shapes
/// (meshes as their hulls), frame-locked to the link, never expiring.
fn robot_entities(
    scene: &Scene,
    model: &pgsel_core::Model,
    warnings: &mut Vec<String>,
) -> Vec<SceneEntity> {
    let geo = &scene.geometry;
    let mut out = Vec::new();
    for (i, link) in model.links.iter().enumerate() {
        let frame = link_frame(&link.name);
        let mut e = entity(&frame, &format!("link/{}", link.name), 0, 0);
        let visuals = geo.visuals.get(i).map_or(&[][..], Vec::as_slice);
        let mut drawn = !visuals.is_empty();
        for v in visuals {
            if let Err(msg) = add_urdf_geometry(&mut e, v, geo, true, &ROBOT) {
                warnings.push(format!(
                    "link '{}': visual {msg}; drawn with its collision shapes",
                    link.name
                ));
                e = entity(&frame, &format!("link/{}", link.name), 0, 0);
                        drawn = false;
                break;
            }
        }
        if !drawn {
            for c in geo.link_collisions(i) {
                if let Err(msg) = add_urdf_geometry(&mut e, c, geo, false, &ROBOT) {
                    warnings.push(format!("link '{}': collision {msg}; not drawn", link.name));
                }
            }
        }
        out.push(e);
    }
    out
}

/// Red at contact, through yellow at `delta` (the field's influence distance), to green
/// at `2·delta` and beyond; grey when no arm body was measured.
pub fn clearance_color(d: Real, delta: Real) -> Color {
    if !d.is_finite() {
        return rgba(0.6, 0.6, 0.6, 0.6);
    }
    let s = if delta > 0.0 {
        (d / (2.0 * delta)).clamp(0.0, 1.0)
    } else if d > 0.0 {
        1.0
    } else {
        0.0
    };
    if d <= 0.0 {
        rgba(0.9, 0.1, 0.1, 0.8)
    } else if s < 0.5 {
        rgba(0.95, 0.3 + 1.2 * s, 0.1, 0.7)
    } else {
        rgba(1.9 * (1.0 - s), 0.75, 0.2, 0.6)
    }
}

fn obstacle_entities(
    world: &CollisionWorld,
    clearance: &[Real],
    delta: Real,
    ns: u64,
    life: u64,
) -> Vec<SceneEntity> {
    (0..world.num_obstacles())
        .map(|h| {
            let id = world.obstacle_id(h);
            let mut e = entity(WORLD_FRAME, &format!("obstacle/{id}"), ns, life);
            let c = clearance[h];
            add_convex(
                &mut e,
                world.obstacle_shape(h),
                world.obstacle_pose(h),
                &clearance_color(c, delta),
            );
            e.metadata.push(kv("obstacle", id.to_string()));
            if c.is_finite() {
                e.metadata.push(kv("clearance_m", format!("{c:.6}")));
            }
            e
        })
        .collect()
}

fn object_entity(scene: &Scene, ns: u64, life: u64) -> Result<SceneEntity, McapError> {
    let mut e = entity("object", "object", ns, life);
    let color = rgba(0.2, 0.45, 0.9, 0.85);
    match &scene.object.shape {
        Some(spec) => {
            let shape = ObjectShape::new(spec).map_err(|e| McapError::Scene(e.to_string()))?;
            add_convex(&mut e, shape.shape(), &Se3::identity(), &color);
        }
        None => add_convex(
            &mut e,
            &pgsel_core::collision::ConvexShape::sphere(0.02)
                .map_err(|e| McapError::Scene(e.to_string()))?,
            &Se3::identity(),
            &color,
        ),
    }
    e.metadata
        .push(kv("mass_kg", format!("{}", scene.object.mass)));
    Ok(e)
}

const WINNER: Color = Color {
    r: 0.84,
    g: 0.15,
    b: 0.16,
    a: 1.0,
};

fn path_color(g: &GraspReport) -> Color {
    match g.rank {
        Some(1) => WINNER,
        Some(_) => rgba(0.12, 0.47, 0.71, 1.0),
        None => rgba(0.5, 0.5, 0.5, 1.0),
    }
}

fn path_entity(g: &GraspReport, path: &[Vec3], ns: u64, life: u64) -> SceneEntity {
    let mut e = entity(WORLD_FRAME, "tcp_path", ns, life);
    e.frame_locked = false;
    e.lines.push(LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(pose(&Se3::identity())),
        thickness: 4.0,
        scale_invariant: true,
        points: path.iter().map(point).collect(),
        color: Some(path_color(g)),
        colors: Vec::new(),
        indices: Vec::new(),
    });
    e
}

/// "#1 id · score -1.234" or "id · infeasible: code at sample k".
pub fn label_text(g: &GraspReport) -> String {
    match (g.rank, g.score, &g.reason) {
        (Some(r), Some(s), _) => format!("#{r} {} · score {s:.3}", g.id),
        (_, _, Some(reason)) => {
            let code = serde_json::to_value(reason.code)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            match reason.sample {
                Some(k) => format!("{} · infeasible: {code} at sample {k}", g.id),
                None => format!("{} · infeasible: {code}", g.id),
            }
        }
        _ => g.id.clone(),
    }
}

fn label_entity(g: &GraspReport, at: Option<&Vec3>, ns: u64, life: u64) -> SceneEntity {
    let mut e = entity(WORLD_FRAME, "label", ns, life);
    e.frame_locked = false;
    let p = at.copied().unwrap_or_else(Vec3::zeros) + Vec3::new(0.0, 0.0, 0.15);
    e.texts.push(TextPrimitive {
        pose: Some(pose(&Se3::from_translation(p))),
        billboard: true,
        font_size: 16.0,
        scale_invariant: true,
        color: Some(path_color(g)),
        text: label_text(g),
    });
    e.metadata.push(kv("grasp", g.id.clone()));
    e
}

/// The failing link (and, for a self-collision, the other link) in red over the robot.
fn highlight_entities(
    scene: &Scene,
    model: &pgsel_core::Model,
    g: &GraspReport,
    ns: u64,
    life: u64,
) -> Vec<SceneEntity> {
    let Some(reason) = &g.reason else {
        return Vec::new();
    };
    let mut names = Vec::new();
    names.extend(reason.link.clone());
    if reason.code == pgsel_core::grasp::ReasonCode::SelfCollision {
        names.extend(reason.obstacle.clone());
    }
    let red = rgba(1.0, 0.05, 0.05, 0.75);
    let mut out = Vec::new();
    for name in names {
        let Some(i) = model.links.iter().position(|l| l.name == name) else {
            continue;
        };
        let mut e = entity(&link_frame(&name), &format!("highlight/{name}"), ns, life);
        for c in scene.geometry.link_collisions(i) {
            // Drawn as for the robot without visuals; a mesh that fails is left out.
            let _ = add_urdf_geometry(&mut e, c, &scene.geometry, false, &red);
        }
        e.metadata.push(kv("reason", reason.message.clone()));
        out.push(e);
    }
    out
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

fn transform(ns: u64, parent: &str, child: &str, x: &Se3) -> FrameTransform {
    let p = pose(x);
    FrameTransform {
        timestamp: Some(stamp(ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: p.position,
        rotation: p.orientation,
    }
}

#[derive(Clone, Copy)]
enum Topic {
    Tf,
    Robot,
    Obstacles,
    Object,
    Grasp,
    Series,
}

/// The writer with its channels.
struct Channels<W: Write + Seek> {
    w: mcap::Writer<W>,
    ids: [u16; 6],
    seq: [u32; 6],
}

impl<W: Write + Seek> Channels<W> {
    fn new(out: W) -> Result<Self, McapError> {
        let mut w = mcap::WriteOptions::new()
            .library(format!("pgsel {}", env!("CARGO_PKG_VERSION")))
            .profile("")
            .compression(Some(mcap::Compression::Zstd))
            .create(out)
            .map_err(write_err)?;
        let proto = |w: &mut mcap::Writer<W>, schema: Option<foxglove::Schema>| {
            let s = schema.ok_or_else(|| write_err("a Foxglove schema has no descriptor"))?;
            w.add_schema(&s.name, &s.encoding, &s.data).map_err(write_err)
        };
        let tf = proto(&mut w, FrameTransforms::get_schema())?;
        let su = proto(&mut w, SceneUpdate::get_schema())?;
        let sample = serde_json::to_vec(&sample_schema()).map_err(write_err)?;
        let js = w
            .add_schema(SAMPLE_SCHEMA_NAME, "jsonschema", &sample)
            .map_err(write_err)?;
        let none = BTreeMap::new();
        let ch = |w: &mut mcap::Writer<W>, schema: u16, topic: &str, enc: &str| {
            w.add_channel(schema, topic, enc, &none).map_err(write_err)
        };
        let ids = [
            ch(&mut w, tf, "/tf", "protobuf")?,
            ch(&mut w, su, "/pgsel/robot", "protobuf")?,
            ch(&mut w, su, "/pgsel/obstacles", "protobuf")?,
            ch(&mut w, su, "/pgsel/object", "protobuf")?,
            ch(&mut w, su, "/pgsel/grasp", "protobuf")?,
            ch(&mut w, js, "/pgsel/series", "json")?,
        ];
        Ok(Self {
            w,
            ids,
            seq: [0; 6],
        })
    }

    fn raw(&mut self, topic: Topic, ns: u64, data: &[u8]) -> Result<(), McapError> {
        let i = topic as usize;
        self.seq[i] += 1;
        self.w
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: self.ids[i],
                    sequence: self.seq[i],
                    log_time: ns,
                    publish_time: ns,
                },
                data,
            )
            .map_err(write_err)
    }

    fn write_proto<M: Encode>(&mut self, topic: Topic, ns: u64, m: &M) -> Result<(), McapError> {
        let mut buf = Vec::with_capacity(m.encoded_len().unwrap_or(256));
        m.encode(&mut buf).map_err(write_err)?;
        self.raw(topic, ns, &buf)
    }

    fn json(&mut self, topic: Topic, ns: u64, v: &serde_json::Value) -> Result<(), McapError> {
        let data = serde_json::to_vec(v).map_err(write_err)?;
        self.raw(topic, ns, &data)
    }

    fn scene_update(
        &mut self,
        topic: Topic,
        ns: u64,
        deletions: Vec<SceneEntityDeletion>,
        entities: Vec<SceneEntity>,
    ) -> Result<(), McapError> {
        self.write_proto(
            topic,
            ns,
            &SceneUpdate {
                deletions,
                entities,
            },
        )
    }

    fn transforms(
        &mut self,
        ns: u64,
        model: &pgsel_core::Model,
        data: &Data,
        tcp: &Se3,
        object: &Se3,
    ) -> Result<(), McapError> {
        let mut transforms: Vec<FrameTransform> = model
            .links
            .iter()
            .map(|l| transform(ns, WORLD_FRAME, &link_frame(&l.name), &data.omf[l.frame]))
            .collect();
        transforms.push(transform(ns, WORLD_FRAME, "tcp", tcp));
        transforms.push(transform(ns, WORLD_FRAME, "object", object));
        self.write_proto(Topic::Tf, ns, &FrameTransforms { transforms })
    }

    /// Metadata (the run and each window), attachments, the summary.
    fn finish(
        mut self,
        scene: &Scene,
        report: &RankReport,
        options: &McapOptions,
        rec: &Recording,
    ) -> Result<(), McapError> {
        let mut run = BTreeMap::new();
        run.insert("pgsel_version".into(), report.version.clone());
        run.insert("scene".into(), scene.source.file.display().to_string());
        run.insert("scene_sha256".into(), report.scene_sha256.clone());
        run.insert(
            "best".into(),
            report
                .best
                .map_or_else(String::new, |b| report.grasps[b].id.clone()),
        );
        run.insert("fixed_frame".into(), WORLD_FRAME.into());
        run.insert(
            "grasps".into(),
            rec.windows
                .iter()
                .map(|w| w.id.as_str())
                .collect::<Vec<_>>()
                .join(","),
        );
        self.w
            .write_metadata(&mcap::records::Metadata {
                name: "pgsel".into(),
                metadata: run,
            })
            .map_err(write_err)?;
        for win in &rec.windows {
            let g = &report.grasps[win.grasp];
            let mut m = BTreeMap::new();
            m.insert("id".into(), g.id.clone());
            m.insert("index".into(), g.index.to_string());
            m.insert(
                "rank".into(),
                g.rank.map_or_else(String::new, |r| r.to_string()),
            );
            m.insert(
                "score".into(),
                g.score.map_or_else(String::new, |s| format!("{s}")),
            );
            m.insert("feasible".into(), g.feasible.to_string());
            m.insert(
                "reason".into(),
                g.reason
                    .as_ref()
                    .map_or_else(String::new, |r| r.message.clone()),
            );
            m.insert("start_ns".into(), win.start_ns.to_string());
            m.insert("end_ns".into(), win.end_ns.to_string());
            m.insert("samples".into(), win.samples.to_string());
            self.w
                .write_metadata(&mcap::records::Metadata {
                    name: "pgsel.window".into(),
                    metadata: m,
                })
                .map_err(write_err)?;
        }
        for a in &options.attachments {
            self.w
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: a.name.clone(),
                    media_type: a.media_type.clone(),
                    data: std::borrow::Cow::Borrowed(&a.data),
                })
                .map_err(write_err)?;
        }
        self.w.finish().map_err(write_err)?;
        Ok(())
    }
}
