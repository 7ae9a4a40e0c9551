//! The scene entities and transforms of a recording, and its time stamps.
use foxglove::messages::{
    Color, FrameTransform, KeyValuePair, LinePrimitive, SceneEntity, SceneEntityDeletion,
    TextPrimitive, Timestamp,
};
use pgsel_core::collision::{CollisionWorld, ObjectShape};
use pgsel_core::grasp::{GraspReport, Scene};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::spatial::Se3;

use super::geometry::{add_convex, add_urdf_geometry, point, pose, rgba};
use super::types::{McapError, WORLD_FRAME};

/// Seconds to nanoseconds (negative times clamp to 0).
pub(super) fn secs(t: Real) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

pub(super) fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

pub(super) fn duration(ns: u64) -> foxglove::messages::Duration {
    foxglove::messages::Duration::new((ns / 1_000_000_000) as i32, (ns % 1_000_000_000) as u32)
}

pub(super) fn delete_all(ns: u64) -> Vec<SceneEntityDeletion> {
    vec![SceneEntityDeletion {
        timestamp: Some(stamp(ns)),
        r#type: foxglove::messages::scene_entity_deletion::Type::All as i32,
        id: String::new(),
    }]
}

/// A link's frame name: its own, unless it is the fixed frame's name.
pub(super) fn link_frame(name: &str) -> String {
    if name == WORLD_FRAME {
        format!("robot/{name}")
    } else {
        name.to_string()
    }
}

pub(super) fn entity(frame: &str, id: &str, ns: u64, life: u64) -> SceneEntity {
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

pub(super) fn kv(key: &str, value: String) -> KeyValuePair {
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
pub(super) fn robot_entities(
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

pub(super) fn obstacle_entities(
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

pub(super) fn object_entity(scene: &Scene, ns: u64, life: u64) -> Result<SceneEntity, McapError> {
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

pub(super) fn path_color(g: &GraspReport) -> Color {
    match g.rank {
        Some(1) => WINNER,
        Some(_) => rgba(0.12, 0.47, 0.71, 1.0),
        None => rgba(0.5, 0.5, 0.5, 1.0),
    }
}

pub(super) fn path_entity(g: &GraspReport, path: &[Vec3], ns: u64, life: u64) -> SceneEntity {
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

pub(super) fn label_entity(g: &GraspReport, at: Option<&Vec3>, ns: u64, life: u64) -> SceneEntity {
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
pub(super) fn highlight_entities(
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
    if matches!(
        reason.code,
        pgsel_core::grasp::ReasonCode::SelfCollision
            | pgsel_core::grasp::ReasonCode::SelfCollisionBetween
    ) {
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

pub(super) fn transform(ns: u64, parent: &str, child: &str, x: &Se3) -> FrameTransform {
    let p = pose(x);
    FrameTransform {
        timestamp: Some(stamp(ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: p.position,
        rotation: p.orientation,
    }
}
