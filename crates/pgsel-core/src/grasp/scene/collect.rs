//! The collector of a scene's issues, and the checked conversions every section uses.
use super::error::SceneIssue;
use super::parse::PathIndex;
use crate::math::{Real, UnitQuat, Vec3};
use crate::spatial::Se3;

/// The issues found so far, and the text's path index to place them: built on the
/// first issue (a second parse of the text, a fifth of loading a valid scene, which
/// never needs it).
pub(super) struct Collector<'t> {
    pub(super) issues: Vec<SceneIssue>,
    text: &'t str,
    index: std::cell::OnceCell<Option<PathIndex>>,
}

impl<'t> Collector<'t> {
    /// A collector for the scene text `text` (empty for a scene that has none).
    pub(super) fn new(text: &'t str) -> Self {
        Self {
            issues: Vec::new(),
            text,
            index: std::cell::OnceCell::new(),
        }
    }

    pub(super) fn push(&mut self, path: &str, message: impl Into<String>) {
        let text = self.text;
        let index = self.index.get_or_init(|| {
            if text.is_empty() {
                None
            } else {
                PathIndex::build(text)
            }
        });
        let pos = index.as_ref().and_then(|ix| {
            // The nearest enclosing path that the text has (defaults are not written).
            let mut p = path.to_string();
            loop {
                if let Some(pos) = ix.find(&p) {
                    return Some(pos);
                }
                let cut = p.rfind(['.', '['])?;
                p.truncate(cut);
            }
        });
        self.issues.push(SceneIssue {
            path: path.to_string(),
            message: message.into(),
            line: pos.map(|p| p.line),
            column: pos.map(|p| p.column),
            span: pos.and_then(|p| p.span),
            limit: None,
        });
    }

    pub(super) fn has_issue_under(&self, prefix: &str) -> bool {
        self.issues.iter().any(|i| i.path.starts_with(prefix))
    }
}

pub(super) fn quaternion(c: &mut Collector, path: &str, q: &[Real; 4]) -> UnitQuat {
    let v = nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]);
    if !q.iter().all(|x| x.is_finite()) {
        c.push(path, "quaternion has a non-finite entry");
        return UnitQuat::identity();
    }
    let n = v.norm();
    if n < 1e-6 {
        c.push(
            path,
            format!("quaternion norm {n:e} is below 1e-6 (it must be [x, y, z, w])"),
        );
        return UnitQuat::identity();
    }
    UnitQuat::from_quaternion(v)
}

/// The largest magnitude of a coordinate, a length or a vector entry a scene may give
/// (`docs/scene-format.md#bounds`): 1e6 (m, or m/s² for gravity). Beyond it the products
/// of the dynamics and the collision field overflow to inf or NaN.
pub(super) const MAX_COORDINATE: Real = 1e6;

/// The largest object mass (kg) and inertia entry (kg m²).
pub(super) const MAX_MASS: Real = 1e6;

/// The largest magnitude of a keyframe time (s).
pub(super) const MAX_TIME: Real = 1e9;

pub(super) fn vec3(c: &mut Collector, path: &str, p: &[Real; 3]) -> Vec3 {
    if !p.iter().all(|x| x.is_finite()) {
        c.push(path, "has a non-finite entry");
        return Vec3::zeros();
    }
    if let Some(x) = p.iter().find(|x| x.abs() > MAX_COORDINATE) {
        c.push(
            path,
            format!(
                "entry {} is beyond the bound of ±{MAX_COORDINATE:e} (docs/scene-format.md#bounds)",
                crate::math::Shown(*x)
            ),
        );
        return Vec3::zeros();
    }
    Vec3::from(*p)
}

/// Check `value` against the limit called `name` (`crate::limits`); an issue at `path`
/// with the limit's message (how to raise it) when it exceeds it. True when within.
pub(super) fn within_limit(c: &mut Collector, path: &str, name: &'static str, value: u64) -> bool {
    match crate::limits::check(name, path, value) {
        Ok(()) => true,
        Err(crate::Error::Limit {
            name,
            value,
            max,
            unit,
            ..
        }) => {
            c.push(path, crate::limits::message(name, value, max, unit));
            if let Some(issue) = c.issues.last_mut() {
                issue.limit = Some(name);
            }
            false
        }
        Err(e) => {
            c.push(path, e.to_string());
            false
        }
    }
}

pub(super) fn pose(c: &mut Collector, path: &str, p: &[Real; 3], q: &[Real; 4]) -> Se3 {
    let t = vec3(c, &format!("{path}.position"), p);
    let r = quaternion(c, &format!("{path}.quaternion"), q);
    Se3::from_quaternion(t, &r)
}

pub(super) fn positive(c: &mut Collector, path: &str, x: Real) {
    if !(x.is_finite() && x > 0.0) {
        c.push(
            path,
            format!("must be a finite number > 0, got {}", crate::math::Shown(x)),
        );
    }
}
