//! The grasp sections of a scene: inline `grasps`, imported `grasps_file`s
//! (`docs/grasp-sources.md`), and the `gripper`.
use std::collections::BTreeSet;
use std::path::Path;

use super::collect::{pose, Collector};
use super::file::{GraspFrame, GraspsFileSpec, PoseSpec, SceneFile};
use super::valid::{Grasp, Gripper, InputFile};
use crate::grasp::import::{default_hand_to_tcp, read_bytes, read_grasps, GraspSource, Selection};
use crate::io::sha256_hex;
use crate::io::{Builtin, RobotSource};
use crate::model::Model;
use crate::spatial::Se3;

/// The grasps of a scene, and the grasp files read for them.
pub(super) struct Grasps {
    pub grasps: Vec<Grasp>,
    pub inputs: Vec<InputFile>,
}

/// `grasps` then each `grasps_file` in order: ids unique (inline default `g<index>`,
/// imported `<file stem>-<row>` unless the file names them), `T_CG` each. `first_pose`
/// is `T_WC(t_0)` (for files in the world or camera frame), `None` when the trajectory
/// is invalid.
pub(super) fn grasps(
    c: &mut Collector,
    spec: &SceneFile,
    dir: &Path,
    first_pose: Option<Se3>,
) -> Grasps {
    let mut grasps = Vec::with_capacity(spec.grasps.len());
    let mut inputs = Vec::new();
    for (i, g) in spec.grasps.iter().enumerate() {
        let path = format!("grasps[{i}]");
        if let Some(w) = g.width {
            if !(w.is_finite() && w >= 0.0) {
                c.push(
                    &format!("{path}.width"),
                    format!("must be a finite number >= 0, got {w}"),
                );
            }
        }
        grasps.push(Grasp {
            id: g.id.clone().unwrap_or_else(|| format!("g{i}")),
            t_cg: pose(c, &path, &g.position, &g.quaternion),
            width: g.width,
            source: None,
        });
    }
    let many = spec.grasps_file.len() > 1;
    for (i, f) in spec.grasps_file.iter().enumerate() {
        let path = if many {
            format!("grasps_file[{i}]")
        } else {
            "grasps_file".to_string()
        };
        if let Some(input) = grasps_file(c, &path, f, dir, first_pose, &mut grasps) {
            inputs.push(input);
        }
    }
    if let Some(specs) = &spec.grasps_sample {
        match specs.sample(spec.object.shape.as_ref(), "grasps_sample") {
            Ok(sampled) => grasps.extend(sampled.into_iter().map(|g| Grasp {
                id: g.id,
                t_cg: g.t_cg,
                width: None,
                source: None,
            })),
            Err(e) => c.push(&e.field, e.message),
        }
    }
    if grasps.is_empty() && !c.has_issue_under("grasps") {
        c.push("grasps", "the scene has no grasps");
    }
    let mut seen = BTreeSet::new();
    for (i, g) in grasps.iter().enumerate() {
        if !seen.insert(g.id.clone()) {
            let at = match &g.source {
                None if i < spec.grasps.len() => format!("grasps[{i}].id"),
                None => "grasps_sample".to_string(),
                Some(_) => "grasps_file".to_string(),
            };
            c.push(&at, format!("duplicate grasp id '{}'", g.id));
        }
    }
    Grasps { grasps, inputs }
}

/// One grasp file: its grasps appended to `out`, the file returned for the inputs.
fn grasps_file(
    c: &mut Collector,
    path: &str,
    f: &GraspsFileSpec,
    dir: &Path,
    first_pose: Option<Se3>,
    out: &mut Vec<Grasp>,
) -> Option<InputFile> {
    let issues = c.issues.len();
    let frame = match (f.frame, f.format.is_detector()) {
        (Some(frame), _) => frame,
        (None, false) => GraspFrame::Object,
        (None, true) => {
            c.push(
                &format!("{path}.frame"),
                format!(
                    "is required for format {}: say whether the file's poses are in the \
                     object, world or camera frame",
                    f.format.as_str()
                ),
            );
            GraspFrame::Object
        }
    };
    let camera = match (frame, &f.camera_pose) {
        (GraspFrame::Camera, Some(p)) => Some(pose_of(c, &format!("{path}.camera_pose"), p)),
        (GraspFrame::Camera, None) => {
            c.push(
                &format!("{path}.camera_pose"),
                "is required for frame: camera (T_W,cam)",
            );
            None
        }
        (_, Some(_)) => {
            c.push(
                &format!("{path}.camera_pose"),
                "applies to frame: camera only",
            );
            None
        }
        (_, None) => None,
    };
    let hand_to_tcp = match &f.hand_to_tcp {
        Some(p) => pose_of(c, &format!("{path}.hand_to_tcp"), p),
        None => default_hand_to_tcp(f.format),
    };
    if let Some(top) = f.select.top {
        if top == 0 {
            c.push(&format!("{path}.select.top"), "must be at least 1");
        }
    }
    if let Some(m) = f.select.min_score {
        if !m.is_finite() {
            c.push(&format!("{path}.select.min_score"), "must be finite");
        }
    }
    let file = dir.join(&f.path);
    let bytes = match read_bytes(&file) {
        Ok(b) => b,
        Err(e) => {
            // The error names the file (and, for a file too large, the limit).
            c.push(&format!("{path}.path"), format!("cannot read: {e}"));
            return None;
        }
    };
    if c.issues.len() > issues {
        return None;
    }
    let select = Selection {
        object_id: f.select.object_id,
        segment: f.select.segment,
        min_score: f.select.min_score,
        top: f.select.top,
    };
    let imported = match read_grasps(f.format, &bytes, &select) {
        Ok(g) => g,
        Err(e) => {
            c.push(path, format!("{}: {e}", file.display()));
            return None;
        }
    };
    // T_CF: the file's frame in the object frame.
    let t_cf = match frame {
        GraspFrame::Object => Some(Se3::identity()),
        GraspFrame::World => first_pose.map(|t| t.inverse()),
        GraspFrame::Camera => first_pose.zip(camera).map(|(t, cam)| t.inverse() * cam),
    };
    let t_cf = t_cf?;
    for g in imported {
        out.push(Grasp {
            id: g.id_in(&file),
            t_cg: t_cf * g.pose * hand_to_tcp,
            width: g.width,
            source: Some(GraspSource {
                file: f.path.clone(),
                format: f.format,
                row: g.row,
                score: g.score,
                width: g.width,
            }),
        });
    }
    Some(InputFile {
        role: "grasps".into(),
        path: file.display().to_string(),
        sha256: sha256_hex(&bytes),
    })
}

fn pose_of(c: &mut Collector, path: &str, p: &PoseSpec) -> Se3 {
    pose(c, path, &p.position, &p.quaternion)
}

/// `gripper`, or the builtin robot's default.
pub(super) fn gripper(
    c: &mut Collector,
    spec: &SceneFile,
    robot: Option<(&RobotSource, &Model)>,
) -> Gripper {
    let Some(g) = &spec.gripper else {
        return match robot {
            Some((RobotSource::Builtin(Builtin::Panda), _)) => Gripper {
                max_width: Some(0.08),
                finger_joints: vec![("panda_finger_joint1".into(), 0.5)],
            },
            _ => Gripper::default(),
        };
    };
    if let Some(w) = g.max_width {
        if !(w.is_finite() && w > 0.0) {
            c.push(
                "gripper.max_width",
                format!("must be a finite number > 0, got {w}"),
            );
        }
    }
    for (j, k) in &g.finger_joints {
        let path = format!("gripper.finger_joints.{j}");
        if !k.is_finite() {
            c.push(&path, "must be finite");
        }
        if let Some((_, model)) = robot {
            if !model
                .locked
                .iter()
                .any(|l| &l.name == j && l.mimic_of.is_none())
            {
                let names: Vec<&str> = model
                    .locked
                    .iter()
                    .filter(|l| l.mimic_of.is_none())
                    .map(|l| l.name.as_str())
                    .collect();
                c.push(
                    &path,
                    format!(
                        "is not a joint off the chain (a finger) of the robot; those are: {}",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            names.join(", ")
                        }
                    ),
                );
            }
        }
    }
    Gripper {
        max_width: g.max_width,
        finger_joints: g
            .finger_joints
            .iter()
            .map(|(j, k)| (j.clone(), *k))
            .collect(),
    }
}
