//! pgsel's own grasp files (what `pgsel sample` writes): a JSON or YAML list whose items
//! are 4×4 homogeneous matrices `T_CG` (rows), or maps `{id, position, quaternion}` or
//! `{id, matrix}`, each optionally with `score` and `width`. A map `{grasps: [...]}`
//! is read the same. `docs/grasp-sources.md#pgsel`.
use serde_json::Value;

use super::types::{checked_rotation, finite, width, HandGrasp, ImportError};
use crate::math::{Mat3, Real, UnitQuat, Vec3};
use crate::spatial::Se3;

pub(super) fn read(bytes: &[u8]) -> Result<Vec<HandGrasp>, ImportError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ImportError::file(format!("not UTF-8 text ({e})")))?;
    let start = text.trim_start();
    let v: Value = if start.starts_with('{') || start.starts_with('[') {
        serde_json::from_str(text).map_err(|e| ImportError {
            row: None,
            line: Some(e.line()),
            message: format!("not JSON: {e}"),
        })?
    } else {
        serde_saphyr::from_str(text).map_err(|e| ImportError::file(format!("not YAML: {e}")))?
    };
    let items = match &v {
        Value::Array(a) => a,
        Value::Object(o) => o.get("grasps").and_then(Value::as_array).ok_or_else(|| {
            ImportError::file("expected a list of grasps (or a map with a 'grasps' list)")
        })?,
        _ => return Err(ImportError::file("expected a list of grasps")),
    };
    if items.is_empty() {
        return Err(ImportError::file("the file holds no grasps"));
    }
    items
        .iter()
        .enumerate()
        .map(|(row, item)| grasp(row, item))
        .collect()
}

fn grasp(row: usize, item: &Value) -> Result<HandGrasp, ImportError> {
    let err = |m: String| ImportError::row(row, None, m);
    let (pose, map) = match item {
        Value::Array(_) => (matrix(row, item)?, None),
        Value::Object(o) => {
            for k in o.keys() {
                if !["id", "position", "quaternion", "matrix", "score", "width"]
                    .contains(&k.as_str())
                {
                    return Err(err(format!(
                        "unknown field '{k}' (expected id, position, quaternion, matrix, score, width)"
                    )));
                }
            }
            let pose = match (o.get("matrix"), o.get("position"), o.get("quaternion")) {
                (Some(m), None, None) => matrix(row, m)?,
                (None, p, q) => {
                    let p = match p {
                        Some(p) => numbers::<3>(row, "position", p)?,
                        None => [0.0; 3],
                    };
                    let q = match q {
                        Some(q) => numbers::<4>(row, "quaternion", q)?,
                        None => [0.0, 0.0, 0.0, 1.0],
                    };
                    let quat = nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]);
                    let n = quat.norm();
                    if n.is_nan() || n <= 1e-6 {
                        return Err(err(format!(
                            "quaternion norm {n:e} is below 1e-6 (it must be [x, y, z, w])"
                        )));
                    }
                    Se3::from_quaternion(Vec3::from(p), &UnitQuat::from_quaternion(quat))
                }
                _ => {
                    return Err(err(
                        "give either matrix or position/quaternion, not both".into()
                    ))
                }
            };
            (pose, Some(o))
        }
        _ => {
            return Err(err(
                "a grasp is a 4×4 matrix or a map {id, position, quaternion}".into(),
            ))
        }
    };
    let scalar = |key: &str| -> Result<Option<Real>, ImportError> {
        match map.and_then(|o| o.get(key)) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| err(format!("{key}: not a number"))),
        }
    };
    let id = match map.and_then(|o| o.get("id")) {
        None | Some(Value::Null) => None,
        Some(Value::String(s)) => Some(s.clone()),
        Some(Value::Number(n)) => Some(n.to_string()),
        Some(_) => return Err(err("id: not a string".into())),
    };
    let score = scalar("score")?
        .map(|s| finite(row, None, "the score", s))
        .transpose()?;
    let w = scalar("width")?.map(|w| width(row, None, w)).transpose()?;
    Ok(HandGrasp {
        row,
        line: None,
        id,
        pose,
        score,
        width: w,
    })
}

fn numbers<const N: usize>(row: usize, what: &str, v: &Value) -> Result<[Real; N], ImportError> {
    let a = v.as_array().filter(|a| a.len() == N).ok_or_else(|| {
        ImportError::row(row, None, format!("{what}: expected a list of {N} numbers"))
    })?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(a) {
        let f = x
            .as_f64()
            .ok_or_else(|| ImportError::row(row, None, format!("{what}: '{x}' is not a number")))?;
        *o = finite(row, None, what, f)?;
    }
    Ok(out)
}

fn matrix(row: usize, v: &Value) -> Result<Se3, ImportError> {
    let rows = v
        .as_array()
        .filter(|a| a.len() == 4)
        .ok_or_else(|| ImportError::row(row, None, "matrix: expected 4 rows of 4 numbers"))?;
    let mut m = [[0.0; 4]; 4];
    for (i, r) in rows.iter().enumerate() {
        m[i] = numbers::<4>(row, &format!("matrix row {i}"), r)?;
    }
    if m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(ImportError::row(
            row,
            None,
            format!("matrix: the last row is {:?}, not [0, 0, 0, 1]", m[3]),
        ));
    }
    let r = Mat3::new(
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    );
    let rot =
        checked_rotation(r).map_err(|e| ImportError::row(row, None, format!("matrix: {e}")))?;
    Ok(Se3::new(rot, Vec3::new(m[0][3], m[1][3], m[2][3])))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn matrices_and_poses() {
        let y = "- [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n- {id: a, position: [0, 0, 0.2], quaternion: [0, 0, 1, 0], width: 0.03}\n";
        let g = read(y.as_bytes()).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].pose.trans, Vec3::new(0.1, 0.0, 0.0));
        assert_eq!(g[1].id.as_deref(), Some("a"));
        assert_eq!(g[1].width, Some(0.03));
        assert!((g[1].pose.rot[(0, 0)] + 1.0).abs() < 1e-15);
        let j =
            r#"{"grasps": [{"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "score": 0.5}]}"#;
        assert_eq!(read(j.as_bytes()).unwrap()[0].score, Some(0.5));
    }

    #[test]
    fn errors_name_the_row() {
        let y = "- {position: [0, 0, 0]}\n- {position: [0, 0]}\n";
        let e = read(y.as_bytes()).unwrap_err();
        assert_eq!(e.row, Some(1));
        assert!(e.message.contains("position"), "{e}");
        let y = "- [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]\n";
        assert!(read(y.as_bytes())
            .unwrap_err()
            .message
            .contains("not orthonormal"));
        let y = "- {posiiton: [0, 0, 0]}\n";
        assert!(read(y.as_bytes())
            .unwrap_err()
            .message
            .contains("unknown field 'posiiton'"));
    }
}
