//! The limits that bound what pgsel reads and how much work one ranking may take
//! (`docs/limits.md`). Each is checked before the work it bounds starts, with an
//! [`Error::Limit`](crate::Error::Limit) naming the input, the value, the limit and how to
//! raise it: the environment variable `PGSEL_LIMIT_<NAME>` (upper case), the CLI's
//! `--limit NAME=VALUE`, or [`set`] (Python: `pgsel.set_limits(name=value)`). A limit is
//! never a field of the file it limits.
//!
//! The values are process-wide: [`current`] returns what [`set`] last stored, or the
//! defaults overridden by the environment. They are read before the work starts, never in
//! a hot loop.
use std::sync::RwLock;

/// One limit of the table: its name, default and what it bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitInfo {
    /// The name, as in `--limit NAME=VALUE` and `PGSEL_LIMIT_<NAME>`.
    pub name: &'static str,
    /// The default value.
    pub default: u64,
    /// The unit the value counts (for messages and docs).
    pub unit: &'static str,
    /// What it bounds.
    pub bounds: &'static str,
}

macro_rules! limits {
    ($( $(#[$doc:meta])* $field:ident = $default:expr, $unit:literal, $bounds:literal; )*) => {
        /// Every limit (`docs/limits.md`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct Limits {
            $( $(#[$doc])* pub $field: u64, )*
        }

        impl Default for Limits {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        /// The table of limits, in the order of [`Limits`]'s fields.
        pub const TABLE: &[LimitInfo] = &[
            $( LimitInfo {
                name: stringify!($field),
                default: $default,
                unit: $unit,
                bounds: $bounds,
            }, )*
        ];

        impl Limits {
            /// The value of the limit called `name`.
            pub fn get(&self, name: &str) -> Option<u64> {
                match name {
                    $( stringify!($field) => Some(self.$field), )*
                    _ => None,
                }
            }

            /// Set the limit called `name`; `false` for an unknown name.
            pub fn set_named(&mut self, name: &str, value: u64) -> bool {
                match name {
                    $( stringify!($field) => { self.$field = value; true } )*
                    _ => false,
                }
            }
        }
    };
}

const MIB: u64 = 1 << 20;

limits! {
    /// Bytes of a scene file.
    scene_bytes = 64 * MIB, "bytes", "a scene file (JSON or YAML)";
    /// Bytes of a URDF file.
    urdf_bytes = 64 * MIB, "bytes", "a URDF file";
    /// Bytes of a mesh file.
    mesh_bytes = 256 * MIB, "bytes", "a mesh file (STL, OBJ, DAE)";
    /// Bytes of a grasp file.
    grasp_file_bytes = 1024 * MIB, "bytes", "a grasp file (detector output)";
    /// Nesting depth of XML elements in a URDF.
    xml_depth = 64, "levels", "XML element nesting in a URDF (checked before it is parsed)";
    /// Links of a URDF.
    links = 10_000, "links", "links in a URDF";
    /// Joints of a URDF.
    joints = 10_000, "joints", "joints in a URDF";
    /// Triangles of one mesh.
    mesh_triangles = 5_000_000, "triangles", "triangles in one mesh file";
    /// Vertices of one convex hull.
    hull_vertices = 100_000, "vertices",
        "distinct points hulled into one convex hull (a mesh's vertices, a convex obstacle's points), counted before the hull is built";
    /// Grasps of one scene.
    grasps = 200_000, "grasps", "candidate grasps in one scene (listed, imported or sampled)";
    /// Samples of one trajectory.
    samples = 1_000_000, "samples", "samples of the resampled trajectory (duration / dt + 1)";
    /// Obstacles of one scene.
    obstacles = 10_000, "obstacles", "obstacles in one scene";
    /// IK restarts.
    ik_restarts = 10_000, "restarts", "`params.ik.restarts`";
    /// IK iterations per solve.
    ik_iterations = 100_000, "iterations", "`params.ik.max_iterations`";
    /// Perturbed copies per grasp of the pose sensitivity.
    pose_copies = 10_000, "copies", "`params.pose_sensitivity.copies`";
    /// Grasps × samples.
    work = 100_000_000, "grasp-samples", "grasps × samples: the work of one ranking";
}

static CURRENT: RwLock<Option<Limits>> = RwLock::new(None);

/// The limits in force: what [`set`] stored, else [`from_env`] (the defaults where the
/// environment is unset or invalid; the CLI and the Python module report an invalid
/// variable when they start).
pub fn current() -> Limits {
    let stored = *CURRENT.read().unwrap_or_else(|e| e.into_inner());
    stored.unwrap_or_else(|| from_env().unwrap_or_default())
}

/// Store the limits in force for this process.
pub fn set(limits: Limits) {
    *CURRENT.write().unwrap_or_else(|e| e.into_inner()) = Some(limits);
}

/// The environment variable of the limit called `name`: `PGSEL_LIMIT_<NAME>`.
pub fn env_var(name: &str) -> String {
    format!("PGSEL_LIMIT_{}", name.to_ascii_uppercase())
}

/// The defaults, overridden by every `PGSEL_LIMIT_<NAME>` variable that is set.
///
/// # Errors
/// [`crate::Error::InvalidArgument`] naming the variable when one is not a non-negative
/// integer.
pub fn from_env() -> crate::Result<Limits> {
    let mut limits = Limits::default();
    for info in TABLE {
        let var = env_var(info.name);
        let Some(text) = std::env::var_os(&var) else {
            continue;
        };
        let value =
            text.to_str()
                .and_then(parse_value)
                .ok_or_else(|| crate::Error::InvalidArgument {
                    what: var.clone(),
                    message: format!(
                        "'{}' is not a limit (a non-negative integer, e.g. 1000000 or 64Mi)",
                        text.to_string_lossy()
                    ),
                })?;
        limits.set_named(info.name, value);
    }
    Ok(limits)
}

/// Parse `NAME=VALUE` (as `--limit` takes it) into `limits`.
///
/// # Errors
/// [`crate::Error::InvalidArgument`] for an unknown name or a value that is not a
/// non-negative integer.
pub fn apply_assignment(limits: &mut Limits, text: &str) -> crate::Result<()> {
    let invalid = |message: String| crate::Error::InvalidArgument {
        what: "--limit".into(),
        message,
    };
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| invalid(format!("'{text}' is not NAME=VALUE")))?;
    let name = name.trim();
    let value = parse_value(value.trim()).ok_or_else(|| {
        invalid(format!(
            "'{value}' is not a limit (a non-negative integer, e.g. 1000000 or 64Mi)"
        ))
    })?;
    if limits.set_named(name, value) {
        Ok(())
    } else {
        let names: Vec<&str> = TABLE.iter().map(|i| i.name).collect();
        Err(invalid(format!(
            "unknown limit '{name}' (the limits are {})",
            names.join(", ")
        )))
    }
}

/// A limit's value: digits with optional `_` separators and an optional binary suffix
/// `Ki`, `Mi` or `Gi`.
fn parse_value(text: &str) -> Option<u64> {
    let (digits, scale) = [("Ki", 1u64 << 10), ("Mi", 1 << 20), ("Gi", 1 << 30)]
        .iter()
        .find_map(|(s, k)| text.strip_suffix(s).map(|d| (d, *k)))
        .unwrap_or((text, 1));
    let digits: String = digits.chars().filter(|&c| c != '_').collect();
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse::<u64>().ok()?.checked_mul(scale)
}

/// Check `value` against the limit called `name` (a name of [`TABLE`]).
///
/// # Errors
/// [`crate::Error::Limit`] when `value` exceeds it.
pub fn check(name: &'static str, what: impl Into<String>, value: u64) -> crate::Result<()> {
    let max = current().get(name).unwrap_or(u64::MAX);
    if value > max {
        return Err(exceeded(name, what, value, max));
    }
    Ok(())
}

/// The error for `value` exceeding the limit called `name` (whose value is `max`).
pub fn exceeded(name: &'static str, what: impl Into<String>, value: u64, max: u64) -> crate::Error {
    let unit = TABLE.iter().find(|i| i.name == name).map_or("", |i| i.unit);
    crate::Error::Limit {
        what: what.into(),
        name,
        value,
        max,
        unit,
    }
}

/// The message part of [`crate::Error::Limit`]: the value, the limit and how to raise it.
pub fn message(name: &str, value: u64, max: u64, unit: &str) -> String {
    format!(
        "{value} {unit} exceeds the limit of {max} (raise it with --limit {name}=N or {}; docs/limits.md)",
        env_var(name)
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn values_and_assignments() {
        assert_eq!(parse_value("64Mi"), Some(64 << 20));
        assert_eq!(parse_value("1_000"), Some(1000));
        assert_eq!(parse_value("-1"), None);
        assert_eq!(parse_value(""), None);
        assert_eq!(parse_value("99999999999999999999"), None);
        let mut l = Limits::default();
        apply_assignment(&mut l, "samples=10").unwrap();
        assert_eq!(l.samples, 10);
        let e = apply_assignment(&mut l, "sample=10")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown limit 'sample'"), "{e}");
        assert!(apply_assignment(&mut l, "samples").is_err());
        assert_eq!(TABLE.len(), 16);
        for info in TABLE {
            assert_eq!(Limits::default().get(info.name), Some(info.default));
        }
    }

    #[test]
    fn message_names_the_way_out() {
        let e = exceeded("samples", "trajectory", 11, 10).to_string();
        assert!(
            e.contains("trajectory: 11 samples exceeds the limit of 10"),
            "{e}"
        );
        assert!(
            e.contains("--limit samples=N or PGSEL_LIMIT_SAMPLES"),
            "{e}"
        );
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod doc_tests {
    use super::*;

    /// `docs/limits.md` lists every limit with its default, unit and what it bounds.
    #[test]
    fn the_docs_table_is_the_table() {
        let doc =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/limits.md"))
                .unwrap();
        let rows: Vec<&str> = doc.lines().filter(|l| l.starts_with("| `")).collect();
        assert_eq!(rows.len(), TABLE.len(), "one row per limit");
        for (row, info) in rows.iter().zip(TABLE) {
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            assert_eq!(cells[1], format!("`{}`", info.name));
            // "64 Mi (67,108,864) bytes" or "64 levels": the exact number is the one in
            // parentheses when there is one.
            let number = match cells[2].split_once('(') {
                Some((_, rest)) => rest.split(')').next().unwrap(),
                None => cells[2].split(' ').next().unwrap(),
            };
            let number: u64 = number.replace(',', "").parse().unwrap();
            assert_eq!(number, info.default, "{row}");
            assert!(cells[2].ends_with(info.unit), "{row}: unit {}", info.unit);
            assert_eq!(cells[3], info.bounds, "{row}");
        }
    }
}
