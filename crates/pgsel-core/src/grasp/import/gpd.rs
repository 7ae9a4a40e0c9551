//! GPD's grasps: the text file its `writeHandsToFile` writes, and its ROS message
//! `gpd_ros/GraspConfigList` as JSON or YAML. The hand frame's columns are
//! `[approach, binormal, axis]` (GPD's `Hand::getFrame()`), its origin the position
//! GPD writes: the centre of the hand's base, between the finger roots
//! (`Hand::calculateGraspPositions`). `docs/grasp-sources.md#gpd`.
use serde_json::Value;

use super::types::{finite, rotation_from_columns, width, HandGrasp, ImportError};
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Read a GPD file: a message (JSON, or YAML with a `grasps` key) or the text format.
pub(super) fn read(bytes: &[u8]) -> Result<Vec<HandGrasp>, ImportError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| ImportError::file(format!("not UTF-8 text ({e})")))?;
    let start = text.trim_start();
    if start.starts_with('{') || start.starts_with('[') {
        let v: Value = serde_json::from_str(text).map_err(|e| ImportError {
            row: None,
            line: Some(e.line()),
            message: format!("not a JSON GraspConfigList: {e}"),
        })?;
        return read_message(&v);
    }
    if is_yaml_message(text) {
        let docs: Vec<Value> = serde_saphyr::from_multiple(text)
            .map_err(|e| ImportError::file(format!("not a YAML GraspConfigList: {e}")))?;
        let docs: Vec<Value> = docs.into_iter().filter(|d| !d.is_null()).collect();
        return match docs.as_slice() {
            [one] => read_message(one),
            [] => Err(ImportError::file("the YAML file holds no message")),
            many => Err(ImportError::file(format!(
                "the YAML file holds {} messages (separated by ---); keep the one to rank",
                many.len()
            ))),
        };
    }
    read_text(text)
}

/// A YAML message has a `grasps:` (or `header:`) key at the start of a line.
fn is_yaml_message(text: &str) -> bool {
    text.lines().any(|l| {
        let l = l.trim_end();
        l.starts_with("grasps:") || l.starts_with("header:")
    })
}

/// The text format: per line 13 numbers (GPD 2.x: position, axis, approach, binormal,
/// width) or 16 (GPD 1.x: bottom, surface, axis, approach, binormal, width), separated
/// by commas (each followed by none, as `vectorToString` writes them) or spaces.
fn read_text(text: &str) -> Result<Vec<HandGrasp>, ImportError> {
    let mut out = Vec::new();
    for (li, raw) in text.lines().enumerate() {
        let line = li + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let row = out.len();
        let mut nums = Vec::with_capacity(16);
        for tok in raw.split([',', ' ', '\t', '\r']).filter(|t| !t.is_empty()) {
            let v: Real = tok.parse().map_err(|_| {
                ImportError::row(row, Some(line), format!("'{tok}' is not a number"))
            })?;
            nums.push(finite(row, Some(line), &format!("the value '{tok}'"), v)?);
        }
        let (pos, rest) = match nums.len() {
            13 => (v3(&nums[0..3]), &nums[3..]),
            // 1.x: the base centre (bottom), then the surface point, which the hand
            // frame does not need.
            16 => (v3(&nums[0..3]), &nums[6..]),
            n => {
                return Err(ImportError::row(
                    row,
                    Some(line),
                    format!(
                        "has {n} numbers; a GPD hand line has 13 (position, axis, approach, \
                         binormal, width) or 16 (GPD 1.x: bottom, surface, axis, approach, \
                         binormal, width)"
                    ),
                ))
            }
        };
        let (axis, approach, binormal) = (v3(&rest[0..3]), v3(&rest[3..6]), v3(&rest[6..9]));
        out.push(hand(
            row,
            Some(line),
            pos,
            approach,
            binormal,
            axis,
            None,
            Some(rest[9]),
        )?);
    }
    if out.is_empty() {
        return Err(ImportError::file("the file holds no grasps"));
    }
    Ok(out)
}

fn v3(s: &[Real]) -> Vec3 {
    Vec3::new(s[0], s[1], s[2])
}

fn hand(
    row: usize,
    line: Option<usize>,
    position: Vec3,
    approach: Vec3,
    binormal: Vec3,
    axis: Vec3,
    score: Option<Real>,
    w: Option<Real>,
) -> Result<HandGrasp, ImportError> {
    let rot = rotation_from_columns(approach, binormal, axis)
        .map_err(|e| ImportError::row(row, line, format!("[approach, binormal, axis]: {e}")))?;
    let width = w.map(|w| width(row, line, w)).transpose()?;
    let score = score
        .map(|s| finite(row, line, "the score", s))
        .transpose()?;
    Ok(HandGrasp {
        row,
        line,
        id: None,
        pose: Se3::new(rot, position),
        score,
        width,
    })
}

/// A `GraspConfigList`: the message itself, a rosbridge `{op: publish, msg}` wrapper, or
/// a one-message list (a bag export).
fn read_message(v: &Value) -> Result<Vec<HandGrasp>, ImportError> {
    let msg = match v {
        Value::Array(items) => match items.as_slice() {
            [one] => one,
            _ => {
                return Err(ImportError::file(format!(
                    "holds a list of {} messages; keep the one to rank",
                    items.len()
                )))
            }
        },
        _ => v,
    };
    let msg = msg.get("msg").unwrap_or(msg);
    let grasps = msg
        .get("grasps")
        .and_then(Value::as_array)
        .ok_or_else(|| ImportError::file("no 'grasps' list: not a gpd_ros/GraspConfigList"))?;
    if grasps.is_empty() {
        return Err(ImportError::file("the message holds no grasps"));
    }
    let mut out = Vec::with_capacity(grasps.len());
    for (row, g) in grasps.iter().enumerate() {
        let vec = |key: &str| -> Result<Vec3, ImportError> {
            let o = g
                .get(key)
                .ok_or_else(|| ImportError::row(row, None, format!("grasps[{row}]: no '{key}'")))?;
            let c = |k: &str| -> Result<Real, ImportError> {
                o.get(k).and_then(Value::as_f64).ok_or_else(|| {
                    ImportError::row(row, None, format!("grasps[{row}].{key}.{k}: not a number"))
                })
            };
            Ok(Vec3::new(c("x")?, c("y")?, c("z")?))
        };
        let scalar = |key: &str| -> Result<Option<Real>, ImportError> {
            let Some(o) = g.get(key) else { return Ok(None) };
            let v = o.get("data").unwrap_or(o);
            v.as_f64().map(Some).ok_or_else(|| {
                ImportError::row(
                    row,
                    None,
                    format!("grasps[{row}].{key}: not a number or {{data: number}}"),
                )
            })
        };
        let (p, a, b, x) = (
            vec("position")?,
            vec("approach")?,
            vec("binormal")?,
            vec("axis")?,
        );
        let (w, s) = (scalar("width")?, scalar("score")?);
        out.push(hand(row, None, p, a, b, x, s, w)?);
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const LINE: &str = "0.100000,0.200000,0.300000,0.000000,0.000000,1.000000,1.000000,0.000000,0.000000,0.000000,1.000000,0.000000,0.050000\n";

    #[test]
    fn text_2x_and_1x() {
        let g = read(LINE.as_bytes()).unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].pose.trans, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(g[0].pose.rot.column(0).into_owned(), Vec3::x());
        assert_eq!(g[0].width, Some(0.05));
        assert_eq!(g[0].score, None);
        let l16 = "0.1,0.2,0.3,0.15,0.2,0.3,0,0,1,1,0,0,0,1,0,0.05\n\n";
        let g = read(l16.as_bytes()).unwrap();
        assert_eq!(g[0].pose.trans, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(g[0].line, Some(1));
    }

    #[test]
    fn text_errors_name_row_and_line() {
        let bad = format!("{LINE}\n0.1,0.2,0.3\n");
        let e = read(bad.as_bytes()).unwrap_err();
        assert_eq!((e.row, e.line), (Some(1), Some(3)));
        assert!(e.message.contains("has 3 numbers"), "{e}");
        let e = read(LINE.replace("0.200000", "nan").as_bytes()).unwrap_err();
        assert!(e.message.contains("not a finite"), "{e}");
        // approach and binormal swapped: left-handed.
        let swapped = "0,0,0,0,0,1,0,1,0,1,0,0,0.05";
        let e = read(swapped.as_bytes()).unwrap_err();
        assert!(e.message.contains("left-handed"), "{e}");
        assert!(read(b"\n\n").unwrap_err().message.contains("no grasps"));
    }

    #[test]
    fn messages() {
        let grasp = r#"{"position":{"x":0.1,"y":0.2,"z":0.3},"approach":{"x":1,"y":0,"z":0},
            "binormal":{"x":0,"y":1,"z":0},"axis":{"x":0,"y":0,"z":1},
            "width":{"data":0.04},"score":{"data":-3.5},"sample":{"x":0,"y":0,"z":0}}"#;
        let json = format!(r#"{{"header":{{"frame_id":"camera"}},"grasps":[{grasp}]}}"#);
        let g = read(json.as_bytes()).unwrap();
        assert_eq!((g[0].width, g[0].score), (Some(0.04), Some(-3.5)));
        let wrapped =
            format!(r#"{{"op":"publish","topic":"/detect_grasps/clustered_grasps","msg":{json}}}"#);
        assert_eq!(read(wrapped.as_bytes()).unwrap(), g);
        let yaml = "header:\n  frame_id: camera\ngrasps:\n- position: {x: 0.1, y: 0.2, z: 0.3}\n  approach: {x: 1.0, y: 0.0, z: 0.0}\n  binormal: {x: 0.0, y: 1.0, z: 0.0}\n  axis: {x: 0.0, y: 0.0, z: 1.0}\n  width: 0.04\n  score: -3.5\n---\n";
        assert_eq!(read(yaml.as_bytes()).unwrap(), g);
        let e = read(yaml.replace("width: 0.04", "width: wide").as_bytes()).unwrap_err();
        assert!(e.message.contains("grasps[0].width"), "{e}");
    }
}
