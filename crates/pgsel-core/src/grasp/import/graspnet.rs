//! GraspNet-1Billion's `GraspGroup` arrays (`.npy`, N×17, float32 or float64): per row
//! `score, width, height, depth, rotation (3×3 row-major), translation, object id`, the
//! rotation's x the approach and y the closing direction (graspnetAPI's
//! `plot_gripper_pro_max`). Its fingers reach `depth` past the translation along x, so
//! the hand frame read here is graspnetAPI's frame moved there: the fingertip midpoint.
//! `docs/grasp-sources.md#graspnet`.
use super::types::{checked_rotation, finite, width, HandGrasp, ImportError};
use crate::io::npy::read_npy;
use crate::math::{Mat3, Vec3};
use crate::spatial::Se3;

/// Columns of a GraspGroup row.
const COLUMNS: usize = 17;

pub(super) fn read(bytes: &[u8], object_id: Option<i64>) -> Result<Vec<HandGrasp>, ImportError> {
    let a = read_npy(bytes).map_err(|e| ImportError::file(e.to_string()))?;
    let rows = match a.shape.as_slice() {
        [n, COLUMNS] => *n,
        [COLUMNS] => 1,
        s => {
            return Err(ImportError::file(format!(
                "the array has shape {s:?}; a GraspGroup array is N×{COLUMNS} (score, width, \
                 height, depth, rotation 3×3, translation, object id)"
            )))
        }
    };
    let mut out = Vec::with_capacity(rows);
    let mut ids = Vec::new();
    for row in 0..rows {
        let r = &a.data[row * COLUMNS..(row + 1) * COLUMNS];
        for (k, v) in r.iter().enumerate() {
            finite(row, None, &format!("column {k} ({})", column_name(k)), *v)?;
        }
        let id = r[16];
        if id.fract() != 0.0 {
            return Err(ImportError::row(
                row,
                None,
                format!("the object id {id} is not an integer"),
            ));
        }
        if let Some(want) = object_id {
            ids.push(id as i64);
            if id as i64 != want {
                continue;
            }
        }
        let m = Mat3::new(r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11], r[12]);
        let rot = checked_rotation(m)
            .map_err(|e| ImportError::row(row, None, format!("columns 4..13 (rotation): {e}")))?;
        let depth = r[3];
        let t = Vec3::new(r[13], r[14], r[15]) + rot.column(0) * depth;
        out.push(HandGrasp {
            row,
            line: None,
            id: None,
            pose: Se3::new(rot, t),
            score: Some(r[0]),
            width: Some(width(row, None, r[1])?),
        });
    }
    if out.is_empty() {
        return Err(ImportError::file(match object_id {
            Some(k) => {
                ids.sort_unstable();
                ids.dedup();
                format!("no row has object id {k} (the file has {ids:?})")
            }
            None => "the array has no rows".into(),
        }));
    }
    Ok(out)
}

fn column_name(k: usize) -> &'static str {
    match k {
        0 => "score",
        1 => "width",
        2 => "height",
        3 => "depth",
        4..=12 => "rotation",
        13..=15 => "translation",
        _ => "object id",
    }
}
