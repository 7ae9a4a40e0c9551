//! `pgsel sample SPEC | --scene SCENE [--write-scene] [--out FILE]`: expand a grasp
//! sampler spec (`docs/sampler.md`) into a pgsel grasps file, or write a scene with its
//! `grasps_sample` expanded inline.
//!
//! Until `grasps_sample` is a field of the scene format, the scene's `grasps_sample`
//! and `object.shape` are read here from the scene text (other fields are left alone).
use std::path::Path;

use pgsel_core::collision::ShapeSpec;
use pgsel_core::grasp::sample::{SampleError, SampleSpecs, SampledGrasp};
use pgsel_core::grasp::scene::{Format, GraspSpec};
use pgsel_core::grasp::{SceneError, SceneIssue};
use pgsel_core::io::{read_text, FileKind, ReadTextError};
use serde::Deserialize;

use super::rank::write_atomically;
use crate::args::SampleArgs;
use crate::diagnostics::{bad_input, emit, from_core, Failure};

/// What `--scene` reads of a scene: unknown fields are ignored (the scene loader checks
/// them).
#[derive(Deserialize)]
struct SceneView {
    #[serde(default)]
    object: Option<ObjectView>,
    #[serde(default)]
    grasps_sample: Option<SampleSpecs>,
    #[serde(default)]
    grasps: Vec<GraspSpec>,
}

#[derive(Deserialize)]
struct ObjectView {
    #[serde(default)]
    shape: Option<ShapeSpec>,
}

/// A grasp as written: `{id, position, quaternion}`.
struct Written {
    id: String,
    position: [f64; 3],
    quaternion: [f64; 4],
}

impl From<&SampledGrasp> for Written {
    fn from(g: &SampledGrasp) -> Self {
        Written {
            id: g.id.clone(),
            position: g.position,
            quaternion: g.quaternion,
        }
    }
}

/// Run `pgsel sample`.
pub fn run(a: &SampleArgs) -> Result<(), Failure> {
    if a.write_scene {
        let Some(scene) = &a.scene else {
            return Err(bad_input("--write-scene needs --scene SCENE"));
        };
        let format = Format::from_path(scene);
        if let Some(out) = a.out.as_deref().filter(|o| Format::from_path(o) != format) {
            return Err(bad_input(format!(
                "--write-scene writes the scene's own syntax ({}): --out {} has the other extension",
                if format == Format::Json { "JSON" } else { "YAML" },
                out.display()
            )));
        }
    }
    let text = match (&a.spec, &a.scene) {
        (Some(spec), _) => from_spec(spec, a.out.as_deref())?,
        (None, Some(scene)) => from_scene(scene, a.write_scene, a.out.as_deref())?,
        (None, None) => return Err(bad_input("give a sampler SPEC file or --scene SCENE")),
    };
    match &a.out {
        Some(path) => write_atomically(path, &text),
        None => emit(&text),
    }
}

/// `pgsel sample SPEC`: the grasps file of a spec file (field paths from its root).
fn from_spec(spec: &Path, out: Option<&Path>) -> Result<String, Failure> {
    let src = read(spec)?;
    let specs: SampleSpecs = parse(&src, Format::from_path(spec), spec)?;
    let grasps = specs
        .sample(None, "")
        .map_err(|e| sample_failure(spec, &src, e))?;
    let written: Vec<Written> = grasps.iter().map(Written::from).collect();
    Ok(grasps_text(&written, out_format(out)))
}

/// `pgsel sample --scene SCENE [--write-scene]`: the grasps file of the scene's
/// `grasps_sample`, or the scene with them inline.
fn from_scene(scene: &Path, write_scene: bool, out: Option<&Path>) -> Result<String, Failure> {
    let src = read(scene)?;
    let format = Format::from_path(scene);
    let view: SceneView = parse(&src, format, scene)?;
    let fail = |message: String| {
        sample_failure(
            scene,
            &src,
            SampleError {
                field: "grasps_sample".into(),
                message,
            },
        )
    };
    let Some(specs) = &view.grasps_sample else {
        return Err(fail("the scene has no grasps_sample to expand".into()));
    };
    let shape = view.object.as_ref().and_then(|o| o.shape.as_ref());
    let grasps = specs
        .sample(shape, "grasps_sample")
        .map_err(|e| sample_failure(scene, &src, e))?;
    let sampled: Vec<Written> = grasps.iter().map(Written::from).collect();
    if !write_scene {
        return Ok(grasps_text(&sampled, out_format(out)));
    }
    let existing = existing_grasps(&view.grasps);
    for g in &sampled {
        if let Some(i) = existing.iter().position(|e| e.id == g.id) {
            return Err(fail(format!(
                "the sampled id '{}' is also the id of grasps[{i}]: give grasps_sample an id_prefix",
                g.id
            )));
        }
    }
    let all: Vec<Written> = existing.into_iter().chain(sampled).collect();
    match format {
        Format::Json => scene_json(&src, &all, scene),
        Format::Yaml => scene_yaml(&src, &all, scene),
    }
}

fn out_format(out: Option<&Path>) -> Format {
    out.map_or(Format::Yaml, Format::from_path)
}

fn read(path: &Path) -> Result<String, Failure> {
    match read_text(path, FileKind::Scene) {
        Ok(f) => Ok(f.text),
        Err(ReadTextError::Io(e)) => Err(from_core(e)),
        Err(ReadTextError::NotUtf8) => Err(bad_input(format!(
            "{}: the file is not UTF-8 text",
            path.display()
        ))),
    }
}

/// A scene-style error (file, field, line and column where known), reported as the
/// scene loader's are.
fn failure(file: &Path, text: &str, issue: SceneIssue) -> Failure {
    from_core(
        SceneError {
            file: file.to_path_buf(),
            text: text.to_string(),
            issues: vec![issue],
        }
        .into(),
    )
}

fn sample_failure(file: &Path, text: &str, e: SampleError) -> Failure {
    failure(
        file,
        text,
        SceneIssue {
            path: e.field,
            message: e.message,
            line: None,
            column: None,
            span: None,
            limit: None,
        },
    )
}

/// Parse JSON or YAML into `T`, a syntax or type error naming the line and column.
fn parse<T: for<'de> Deserialize<'de>>(
    text: &str,
    format: Format,
    file: &Path,
) -> Result<T, Failure> {
    let issue = match format {
        Format::Json => match serde_json::from_str(text) {
            Ok(v) => return Ok(v),
            Err(e) => {
                let msg = e.to_string();
                let msg = msg.rfind(" at line ").map_or(msg.as_str(), |i| &msg[..i]);
                let (line, column) = (e.line(), e.column());
                SceneIssue {
                    path: String::new(),
                    message: msg.to_string(),
                    line: Some(line),
                    column: Some(column),
                    span: pgsel_core::grasp::scene::parse::byte_offset(text, line, column)
                        .map(|o| (o.saturating_sub(1), 1)),
                    limit: None,
                }
            }
        },
        Format::Yaml => match serde_saphyr::from_str(text) {
            Ok(v) => return Ok(v),
            Err(e) => {
                let full = e.without_snippet().to_string();
                let first = full.lines().next().unwrap_or("invalid YAML").trim();
                let first = first.rfind(" at line ").map_or(first, |i| &first[..i]);
                let loc = e.location();
                let line = loc.as_ref().map(|l| l.line() as usize);
                let column = loc.as_ref().map(|l| l.column() as usize);
                let span = match (line, column) {
                    (Some(l), Some(c)) => {
                        pgsel_core::grasp::scene::parse::byte_offset(text, l, c).map(|o| (o, 1))
                    }
                    _ => None,
                };
                SceneIssue {
                    path: String::new(),
                    message: first.trim_start_matches("error: ").to_string(),
                    line,
                    column,
                    span,
                    limit: None,
                }
            }
        },
    };
    Err(failure(file, text, issue))
}

/// The scene's inline grasps with their ids and defaults made explicit.
fn existing_grasps(grasps: &[GraspSpec]) -> Vec<Written> {
    grasps
        .iter()
        .enumerate()
        .map(|(i, g)| Written {
            id: g.id.clone().unwrap_or_else(|| format!("g{i}")),
            position: g.position,
            quaternion: g.quaternion,
        })
        .collect()
}

/// Full precision: the shortest text that reads back as the same double.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// An id as a YAML plain scalar when it is safely one, else JSON-quoted (valid YAML).
fn yaml_id(id: &str) -> String {
    let plain = id.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_.+-".contains(c))
        && !["true", "false", "null"].contains(&id.to_ascii_lowercase().as_str());
    if plain {
        id.to_string()
    } else {
        serde_json::to_string(id).unwrap_or_default()
    }
}

/// One YAML flow map per grasp, each on its own line after `indent`.
fn yaml_lines(grasps: &[Written], indent: &str) -> String {
    grasps
        .iter()
        .map(|g| {
            format!(
                "{indent}- {{id: {}, position: {}, quaternion: {}}}\n",
                yaml_id(&g.id),
                list(&g.position),
                list(&g.quaternion)
            )
        })
        .collect()
}

fn json_value(g: &Written) -> serde_json::Value {
    serde_json::json!({"id": g.id, "position": g.position, "quaternion": g.quaternion})
}

/// A pgsel grasps file: a list of `{id, position, quaternion}`.
fn grasps_text(grasps: &[Written], format: Format) -> String {
    match format {
        Format::Yaml if grasps.is_empty() => "[]\n".to_string(),
        Format::Yaml => yaml_lines(grasps, ""),
        Format::Json => {
            let rows: Vec<String> = grasps
                .iter()
                .map(|g| format!("  {}", json_value(g)))
                .collect();
            format!("[\n{}\n]\n", rows.join(",\n"))
        }
    }
}

/// The JSON scene with `grasps` replaced by `all` and `grasps_sample` removed (keys
/// come out in alphabetical order).
fn scene_json(src: &str, all: &[Written], file: &Path) -> Result<String, Failure> {
    let mut v: serde_json::Value = parse(src, Format::Json, file)?;
    let Some(map) = v.as_object_mut() else {
        return Err(bad_input(format!(
            "{}: the scene is not a JSON object",
            file.display()
        )));
    };
    map.remove("grasps_sample");
    map.insert(
        "grasps".into(),
        serde_json::Value::Array(all.iter().map(json_value).collect()),
    );
    serde_json::to_string_pretty(&v)
        .map(|s| s + "\n")
        .map_err(|e| Failure::Internal(e.to_string()))
}

/// A top-level key of a block-style YAML document and its lines `[start, end)` (trailing
/// blank and comment lines belong to what follows).
struct Block {
    key: String,
    start: usize,
    end: usize,
}

fn top_level_blocks(lines: &[&str]) -> Vec<Block> {
    let starts: Vec<(usize, String)> = lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let c = l.chars().next()?;
            if c.is_whitespace() || "#-{[%.'\"".contains(c) {
                return None;
            }
            let key = l.split(':').next()?.trim();
            (l.contains(':')).then(|| (i, key.to_string()))
        })
        .collect();
    let mut blocks = Vec::new();
    for (k, (start, key)) in starts.iter().enumerate() {
        let mut end = starts.get(k + 1).map_or(lines.len(), |s| s.0);
        while end > start + 1 && {
            let t = lines[end - 1].trim();
            t.is_empty() || t.starts_with('#') || t == "---" || t == "..."
        } {
            end -= 1;
        }
        blocks.push(Block {
            key: key.clone(),
            start: *start,
            end,
        });
    }
    blocks
}

/// The YAML scene text with its `grasps` block replaced by `all` (or, without one,
/// `grasps_sample`'s block replaced by it) and `grasps_sample` removed; everything else,
/// comments included, is kept byte for byte. The result is parsed back and checked.
fn scene_yaml(src: &str, all: &[Written], file: &Path) -> Result<String, Failure> {
    let lines: Vec<&str> = src.split_inclusive('\n').collect();
    let blocks = top_level_blocks(&lines);
    let find = |k: &str| blocks.iter().find(|b| b.key == k);
    let Some(sample) = find("grasps_sample") else {
        return Err(bad_input(format!(
            "{}: --write-scene needs a block-style YAML scene (a line starting `grasps_sample:`)",
            file.display()
        )));
    };
    let new_block = format!("grasps:\n{}", yaml_lines(all, "  "));
    let target = find("grasps").unwrap_or(sample);
    let mut out = String::with_capacity(src.len() + new_block.len());
    let mut i = 0;
    while i < lines.len() {
        if i == target.start {
            out.push_str(&new_block);
            i = target.end;
        } else if i == sample.start {
            i = sample.end;
        } else {
            out.push_str(lines[i]);
            if i + 1 == lines.len() && !lines[i].ends_with('\n') {
                out.push('\n');
            }
            i += 1;
        }
    }
    let back: SceneView = parse(&out, Format::Yaml, file).map_err(|_| {
        Failure::Internal(format!(
            "--write-scene: the rewritten {} does not parse",
            file.display()
        ))
    })?;
    let same = back.grasps_sample.is_none()
        && back.grasps.len() == all.len()
        && back.grasps.iter().zip(all).all(|(b, a)| {
            b.id.as_deref() == Some(a.id.as_str())
                && b.position == a.position
                && b.quaternion == a.quaternion
        });
    if !same {
        return Err(bad_input(format!(
            "{}: --write-scene could not rewrite this scene's layout (grasps_sample and grasps as top-level blocks are needed)",
            file.display()
        )));
    }
    Ok(out)
}
