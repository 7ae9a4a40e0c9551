//! Contact-GraspNet's `.npz` (as its `inference.py` saves it): `pred_grasps_cam`,
//! `scores`, `contact_pts` and maybe `gripper_openings`, each a pickled dict keyed by
//! segment id (`-1` is the whole cloud; with segment filtering the segments are subsets
//! of it). The pickles are read by pgsel's restricted unpickler, which rebuilds numpy
//! arrays and scalars and refuses everything else. Poses are its gripper frame (z
//! approach, x closing, origin `gripper_depth` = 0.1034 m behind the contact line, its
//! `build_6d_grasp`). `docs/grasp-sources.md#contact_graspnet`.
use super::types::{checked_rotation, finite, width, HandGrasp, ImportError};
use crate::io::npy::{read_npz, NdArray, NpzEntry, PyValue};
use crate::math::{Mat3, Vec3};
use crate::spatial::Se3;

pub(super) fn read(bytes: &[u8], segment: i64) -> Result<Vec<HandGrasp>, ImportError> {
    let members = read_npz(bytes).map_err(|e| ImportError::file(e.to_string()))?;
    let member = |name: &str| -> Result<Option<NdArray>, ImportError> {
        let Some((_, entry)) = members.iter().find(|(n, _)| n == name) else {
            return Ok(None);
        };
        let dict = match entry {
            NpzEntry::Object(PyValue::Dict(d)) => d,
            NpzEntry::Object(_) | NpzEntry::Array(_) => {
                return Err(ImportError::file(format!(
                    "member '{name}' is not a dict keyed by segment id"
                )))
            }
        };
        let keys: Vec<String> = dict.iter().map(|(k, _)| key_text(k)).collect();
        let value = dict
            .iter()
            .find(|(k, _)| key_is(k, segment))
            .map(|(_, v)| v)
            .ok_or_else(|| {
                ImportError::file(format!(
                    "member '{name}' has no segment {segment} (it has {})",
                    keys.join(", ")
                ))
            })?;
        match value {
            PyValue::Array(a) => Ok(Some(a.clone())),
            _ => Err(ImportError::file(format!(
                "member '{name}', segment {segment}: not an array"
            ))),
        }
    };
    let poses = member("pred_grasps_cam")?.ok_or_else(|| {
        ImportError::file("no member 'pred_grasps_cam': not a Contact-GraspNet file")
    })?;
    let n = match poses.shape.as_slice() {
        [n, 4, 4] => *n,
        [4, 4] => 1,
        [0] => 0,
        s => {
            return Err(ImportError::file(format!(
                "pred_grasps_cam[{segment}] has shape {s:?}, not N×4×4"
            )))
        }
    };
    let per_row = |name: &str| -> Result<Option<Vec<f64>>, ImportError> {
        let Some(a) = member(name)? else {
            return Ok(None);
        };
        if a.data.len() != n {
            return Err(ImportError::file(format!(
                "{name}[{segment}] has {} values for {n} grasps",
                a.data.len()
            )));
        }
        Ok(Some(a.data))
    };
    let scores = per_row("scores")?;
    let openings = per_row("gripper_openings")?;
    let mut out = Vec::with_capacity(n);
    for row in 0..n {
        let m = &poses.data[row * 16..(row + 1) * 16];
        for v in m {
            finite(row, None, "a pose entry", *v)?;
        }
        if m[12..16] != [0.0, 0.0, 0.0, 1.0] {
            return Err(ImportError::row(
                row,
                None,
                format!("the pose's last row is {:?}, not [0, 0, 0, 1]", &m[12..16]),
            ));
        }
        let r = Mat3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
        let rot = checked_rotation(r).map_err(|e| ImportError::row(row, None, e))?;
        let score = scores
            .as_ref()
            .map(|s| finite(row, None, "the score", s[row]))
            .transpose()?;
        let w = openings
            .as_ref()
            .map(|o| width(row, None, o[row]))
            .transpose()?;
        out.push(HandGrasp {
            row,
            line: None,
            id: None,
            pose: Se3::new(rot, Vec3::new(m[3], m[7], m[11])),
            score,
            width: w,
        });
    }
    if out.is_empty() {
        return Err(ImportError::file(format!(
            "segment {segment} holds no grasps"
        )));
    }
    Ok(out)
}

/// Whether a dict key (a Python int or a numpy scalar) is `segment`.
fn key_is(k: &PyValue, segment: i64) -> bool {
    match k {
        PyValue::Int(i) => *i == segment,
        PyValue::Float(f) => *f == segment as f64,
        _ => false,
    }
}

fn key_text(k: &PyValue) -> String {
    match k {
        PyValue::Int(i) => i.to_string(),
        PyValue::Float(f) => format!("{f}"),
        PyValue::Str(s) => format!("'{s}'"),
        other => format!("{other:?}"),
    }
}
