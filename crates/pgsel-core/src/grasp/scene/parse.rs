//! Parsing a scene text (JSON, or YAML 1.2) into [`SceneFile`], and the span index that
//! turns a field path into a line and column and a parser position into a field path.
use std::fmt;
use std::path::Path;

use serde::Deserialize;

use super::error::{SceneError, SceneIssue};
use super::file::SceneFile;

/// A node of the document with its position: used to turn a field path into a line and
/// column, and a parser position into a field path.
#[derive(Debug)]
enum Node {
    Map(Vec<(String, serde_saphyr::Location, Spanned)>),
    Seq(Vec<Spanned>),
    Leaf,
}

type Spanned = serde_saphyr::Spanned<Node>;

struct KeyText(String);

impl<'de> Deserialize<'de> for KeyText {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = KeyText;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scalar key")
            }
            fn visit_str<E>(self, v: &str) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_i64<E>(self, v: i64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_u64<E>(self, v: u64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_f64<E>(self, v: f64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_bool<E>(self, v: bool) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_unit<E>(self) -> Result<KeyText, E> {
                Ok(KeyText("null".into()))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML node")
            }
            fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_i64<E>(self, _: i64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_u64<E>(self, _: u64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_f64<E>(self, _: f64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_str<E>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_unit<E>(self) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_none<E>(self) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Spanned>()? {
                    v.push(x);
                }
                Ok(Node::Seq(v))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = map.next_key::<serde_saphyr::Spanned<KeyText>>()? {
                    let val = map.next_value::<Spanned>()?;
                    v.push((k.value.0, k.referenced, val));
                }
                Ok(Node::Map(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// A position in the text: line, column (1-based), byte span.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pos {
    pub(super) line: usize,
    pub(super) column: usize,
    pub(super) span: Option<(usize, usize)>,
}

/// Field paths of the document in text order, with their positions (the key's for a map
/// entry, the value's for a sequence element).
pub(super) struct PathIndex {
    entries: Vec<(String, Pos)>,
    /// Per entry (same order), where its value starts: (line, column).
    values: Vec<(usize, usize)>,
}

impl PathIndex {
    pub(super) fn build(text: &str) -> Option<Self> {
        let mut options = yaml_options(text.len());
        options.non_finite_float_policy = serde_saphyr::NonFiniteFloatPolicy::PassThrough;
        let root: Spanned = serde_saphyr::from_str_with_options(text, options).ok()?;
        let mut entries = Vec::new();
        let mut values = Vec::new();
        walk(&root, String::new(), text, &mut entries, &mut values);
        Some(Self { entries, values })
    }

    /// The path of the entry whose value starts at `(line, column)` (`""` for the
    /// document itself, which is nobody's value).
    fn path_of_value_at(&self, line: usize, column: usize) -> String {
        self.entries
            .iter()
            .zip(&self.values)
            .find(|(_, v)| **v == (line, column))
            .map_or_else(String::new, |((p, _), _)| p.clone())
    }

    pub(super) fn find(&self, path: &str) -> Option<Pos> {
        self.entries
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, pos)| *pos)
    }

    /// The path of the last entry that starts at or before `(line, column)`.
    fn path_at(&self, line: usize, column: usize) -> Option<&str> {
        self.entries
            .iter()
            .filter(|(_, p)| (p.line, p.column) <= (line, column))
            .max_by_key(|(_, p)| (p.line, p.column))
            .map(|(s, _)| s.as_str())
    }
}

fn pos_of(loc: &serde_saphyr::Location, text: &str) -> Pos {
    let line = loc.line() as usize;
    let column = loc.column() as usize;
    let span = match (loc.span().byte_offset(), loc.span().byte_len()) {
        (Some(o), Some(l)) => Some((o as usize, (l as usize).max(1))),
        _ => byte_offset(text, line, column).map(|o| (o, 1)),
    };
    Pos { line, column, span }
}

fn walk(
    node: &Spanned,
    path: String,
    text: &str,
    out: &mut Vec<(String, Pos)>,
    values: &mut Vec<(usize, usize)>,
) {
    let start = |v: &Spanned| (v.referenced.line() as usize, v.referenced.column() as usize);
    match &node.value {
        Node::Map(entries) => {
            for (k, kloc, v) in entries {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let mut pos = pos_of(kloc, text);
                // Underline the key and its value when the value is a scalar on the line.
                if let (Node::Leaf, Some((ko, _))) = (&v.value, pos.span) {
                    let vp = pos_of(&v.referenced, text);
                    if let Some((vo, vl)) = vp.span {
                        if vo >= ko && vp.line == pos.line {
                            pos.span = Some((ko, vo + vl - ko));
                        }
                    }
                }
                out.push((p.clone(), pos));
                values.push(start(v));
                walk(v, p, text, out, values);
            }
        }
        Node::Seq(items) => {
            for (i, v) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), pos_of(&v.referenced, text)));
                values.push(start(v));
                walk(v, p, text, out, values);
            }
        }
        Node::Leaf => {}
    }
}

/// Byte offset of a 1-based (line, column-in-characters) position.
pub fn byte_offset(text: &str, line: usize, column: usize) -> Option<usize> {
    let mut off = 0usize;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let c = l
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(l.len(), |(b, _)| b);
            return Some(off + c);
        }
        off += l.len();
    }
    None
}

// ---------------------------------------------------------------------------------------
// Parsing.
// ---------------------------------------------------------------------------------------

/// Which syntax a text is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// JSON.
    Json,
    /// YAML 1.2.
    Yaml,
}

impl Format {
    /// `.json` is JSON, everything else YAML.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            _ => Format::Yaml,
        }
    }
}

/// Parse a scene text into [`SceneFile`] (no semantic checks).
///
/// # Errors
/// A [`SceneError`] with the line, column and, when the document is well-formed, the
/// field path of the problem.
pub fn parse_scene_text(text: &str, format: Format, file: &Path) -> Result<SceneFile, SceneError> {
    let fail = |issue: SceneIssue| SceneError {
        file: file.to_path_buf(),
        text: text.to_string(),
        issues: vec![issue],
    };
    match format {
        Format::Json => serde_json::from_str::<SceneFile>(text).map_err(|e| {
            let (line, column) = (e.line(), e.column());
            let msg = strip_position(&e.to_string());
            let missing = msg.starts_with("missing field");
            // serde_json says "trailing characters" when a fixed-length array holds more
            // entries than its field takes: in a well-formed document that is the problem.
            let too_long = msg == "trailing characters"
                && serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok();
            let msg = if too_long {
                "the array has more entries than this field takes".to_string()
            } else {
                msg
            };
            let mut path = if (e.is_syntax() || e.is_eof()) && !too_long {
                String::new()
            } else if missing {
                // Reported at the mapping's closing brace: the path is the mapping's.
                let open = byte_offset(text, line, column).and_then(|o| json_open_brace(text, o));
                match (PathIndex::build(text), open) {
                    (Some(ix), Some(o)) => {
                        let (l, c) = line_column(text, o);
                        ix.path_of_value_at(l, c)
                    }
                    _ => String::new(),
                }
            } else {
                PathIndex::build(text)
                    .and_then(|ix| ix.path_at(line, column).map(str::to_string))
                    .unwrap_or_default()
            };
            // serde_json reports a wrong-length array at its end, past its last element.
            if (msg.starts_with("invalid length") || too_long) && path.ends_with(']') {
                if let Some(i) = path.rfind('[') {
                    path.truncate(i);
                }
            }
            fail(SceneIssue {
                path,
                message: quote_field(msg),
                line: Some(line),
                column: Some(column),
                span: byte_offset(text, line, column).map(|o| (o.saturating_sub(1), 1)),
                limit: None,
            })
        }),
        Format::Yaml => {
            serde_saphyr::from_str_with_options::<SceneFile>(text, yaml_options(text.len()))
                .map_err(|e| {
                    let loc = e.location();
                    let pos = loc.as_ref().map(|l| pos_of(l, text));
                    let msg = yaml_message(&e);
                    let missing = msg.starts_with("missing field");
                    let path = match pos {
                        // Reported where the mapping starts: the path is the mapping's.
                        Some(p) if missing => PathIndex::build(text)
                            .map(|ix| ix.path_of_value_at(p.line, p.column))
                            .unwrap_or_default(),
                        Some(p) => PathIndex::build(text)
                            .and_then(|ix| ix.path_at(p.line, p.column).map(str::to_string))
                            .unwrap_or_default(),
                        None => String::new(),
                    };
                    fail(SceneIssue {
                        path,
                        message: quote_field(msg),
                        line: pos.map(|p| p.line),
                        column: pos.map(|p| p.column),
                        span: pos.and_then(|p| p.span),
                        limit: None,
                    })
                })
        }
    }
}

/// serde's "missing field `dt`" as "missing field 'dt'".
fn quote_field(msg: String) -> String {
    match msg.strip_prefix("missing field `") {
        Some(rest) => format!("missing field '{}'", rest.trim_end_matches('`')),
        None => msg,
    }
}

/// The byte offset of the `{` that the `}` at byte `close` of a JSON text closes.
fn json_open_brace(text: &str, close: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    if bytes.get(close) != Some(&b'}') {
        return None;
    }
    let (mut stack, mut in_string, mut escaped) = (Vec::new(), false, false);
    for (i, &b) in bytes[..close].iter().enumerate() {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_string = true,
            b'{' | b'[' => stack.push(i),
            b'}' | b']' => {
                stack.pop();
            }
            _ => {}
        }
    }
    stack.pop().filter(|&o| bytes[o] == b'{')
}

/// The 1-based line and column (characters) of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// Nodes a YAML text may hold beyond one per byte of its text.
const YAML_SPARE_NODES: usize = 10_000;

/// The YAML parser's options for a text of `len` bytes: its node budget is one node per
/// byte (no plain text has more: a node takes at least a character and a separator) plus
/// [`YAML_SPARE_NODES`], so a scene is bounded by its size (`--limit scene_bytes`), not by
/// the parser's default of 250,000 nodes (about 17,800 inline grasps), while aliases that
/// expand to more nodes than the text holds (an alias bomb) are refused as soon as they do.
fn yaml_options(len: usize) -> serde_saphyr::Options {
    let mut budget = serde_saphyr::budget::Budget::default();
    budget.max_nodes = budget.max_nodes.max(len.saturating_add(YAML_SPARE_NODES));
    budget.max_events = budget
        .max_events
        .max(budget.max_nodes.saturating_mul(2).saturating_add(100));
    let mut options = serde_saphyr::Options::default();
    options.budget = Some(budget);
    options
}

/// A budget breach of the YAML parser, said plainly.
fn budget_message(breach: &serde_saphyr::budget::BudgetBreach) -> String {
    use serde_saphyr::budget::BudgetBreach as B;
    let alias = "(alias expansion? each *alias repeats its &anchor's nodes)";
    match breach {
        B::Nodes { nodes } | B::Events { events: nodes } => format!(
            "the YAML document has more than {} nodes, more than one per byte of its text: \
             {alias}",
            nodes - 1
        ),
        B::Aliases { aliases } => {
            format!("the YAML document has more than {} aliases", aliases - 1)
        }
        B::Anchors { anchors } => {
            format!("the YAML document has more than {} anchors", anchors - 1)
        }
        B::AliasAnchorRatio { aliases, anchors } => {
            format!("the YAML document has {aliases} aliases for {anchors} anchors: {alias}")
        }
        B::RecordedAnchorEvents { .. } | B::RecordedAnchorBytes { .. } => {
            format!("the YAML document's anchors are too large to repeat: {alias}")
        }
        B::Depth { depth } => {
            format!("the YAML document nests collections {depth} deep, deeper than a scene needs")
        }
        _ => "the YAML document is larger or more complex than the parser allows".to_string(),
    }
}

fn yaml_message(e: &serde_saphyr::Error) -> String {
    let mut inner = e;
    while let serde_saphyr::Error::AliasError { error, .. }
    | serde_saphyr::Error::WithSnippet { error, .. } = inner
    {
        inner = error;
    }
    if let serde_saphyr::Error::Budget { breach, .. } = inner {
        return budget_message(breach);
    }
    // The plain text of the error, without the snippet the crate renders.
    let full = e.without_snippet().to_string();
    let first = full.lines().next().unwrap_or("invalid YAML").trim();
    let first = match first.rfind(" at line ") {
        Some(i) => &first[..i],
        None => first,
    };
    let first = first.trim_start_matches("error: ");
    // The library's advice to its programmer ("set DuplicateKeyPolicy in Options") means
    // nothing to a scene's author: say what is wrong in the file instead.
    if let Some(rest) = first.strip_prefix("duplicate mapping key: ") {
        let key = rest.split(", set ").next().unwrap_or(rest).trim();
        return format!("the key '{key}' appears twice in this mapping; each key may appear once");
    }
    first.to_string()
}
