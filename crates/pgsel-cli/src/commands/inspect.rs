//! `pgsel inspect URDF|builtin:panda [--tcp LINK]`: the chain, joints, limits, masses,
//! the default IK seed and a suggested one (`pgsel_core::seeding`).
use std::path::Path;

use pgsel_core::ik::Tcp;
use pgsel_core::io::{ModelOptions, RobotSource};
use pgsel_core::math::Real;
use pgsel_core::model::{GeometryModel, JointKind, Model};
use pgsel_core::seeding::search_seed_for_robot;

use std::fmt::Write as _;

use crate::diagnostics::{emit, from_core, Failure};

/// Print a model summary.
pub fn run(urdf: &str, tcp: Option<&str>) -> Result<(), Failure> {
    let options = ModelOptions {
        tcp: tcp.map(str::to_string),
        ..ModelOptions::default()
    };
    let source = RobotSource::parse(urdf, Path::new("")).map_err(from_core)?;
    let (model, geometry) = source.load_with_geometry(&options).map_err(from_core)?;
    let mut text = String::new();
    macro_rules! o {
        ($($t:tt)*) => {{
            let _ = writeln!(text, $($t)*);
        }};
    }
    o!("robot: {}", model.name);
    o!("TCP link: {}", model.frames[model.tcp_frame].name);
    o!("active joints: {}", model.nq());
    o!(
        "  {:<3} {:<24} {:<10} {:>10} {:>10} {:>9} {:>9} {:>8}",
        "#",
        "joint",
        "kind",
        "lower",
        "upper",
        "velocity",
        "effort",
        "mass"
    );
    for (i, j) in model.joints.iter().enumerate() {
        let kind = match j.kind {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        };
        o!(
            "  {:<3} {:<24} {:<10} {:>10.4} {:>10.4} {:>9.3} {:>9.3} {:>8.3}",
            i,
            j.name,
            kind,
            j.lower,
            j.upper,
            j.velocity_limit,
            j.effort_limit,
            model.inertias[i].mass
        );
    }
    if !model.locked.is_empty() {
        o!("locked joints:");
        for l in &model.locked {
            match &l.mimic_of {
                Some(m) => o!("  {} = {} (mimics {m})", l.name, l.value),
                None => o!("  {} = {}", l.name, l.value),
            }
        }
    }
    o!("links:");
    for (k, link) in model.links.iter().enumerate() {
        let body = link.body.map_or("base".to_string(), |b| {
            format!("body {b} ({})", model.joints[b].name)
        });
        o!(
            "  {:<24} {:<32} mass {:>7.3} kg, {} collision element(s)",
            link.name,
            body,
            link.inertia.mass,
            geometry.link_collisions(k).len()
        );
    }
    o!(
        "total mass: {:.3} kg (fixed base {:.3} kg)",
        model.total_mass(),
        model.root_inertia.mass
    );
    let limits: Vec<(Real, Real)> = model.joints.iter().map(|j| (j.lower, j.upper)).collect();
    let default = seed_list(&source.default_seed(&model), &limits);
    if matches!(source, pgsel_core::io::RobotSource::Builtin(_)) {
        o!("default seed (robot.seed when a scene gives none): {default}");
    } else {
        o!(
            "middle of the joint ranges (a scene with no robot.seed tries the suggested seed below first, free of its obstacles, then this): {default}"
        );
    }
    text.push_str(&suggestion(&model, &geometry, &limits));
    emit(&text)
}

/// The suggested seed as lines to paste under a scene's `robot:`, with the TCP pose it
/// reaches and how it was chosen; or why there is none.
fn suggestion(model: &Model, geometry: &GeometryModel, limits: &[(Real, Real)]) -> String {
    let search = match search_seed_for_robot(model, geometry, &Tcp::of_model(model)) {
        Ok(s) => s,
        Err(e) => {
            return format!("suggested seed: none (the collision geometry cannot be built: {e})\n")
        }
    };
    let Some(s) = search.suggestion else {
        return format!("suggested seed: none ({})\n", search.why);
    };
    let p = s.target.trans;
    let r = s.target.quaternion();
    let (qv, qw) = (r.imag(), r.scalar());
    format!(
        "suggested seed (a typical pose in front of the robot; paste under the scene's robot:):\n  seed: {}\n  reaches: TCP at [{}, {}, {}] m, quaternion [{}, {}, {}, {}] (pointing down)\n  how: {}\n",
        seed_list(&s.q, limits),
        fixed(p.x),
        fixed(p.y),
        fixed(p.z),
        fixed(qv.x),
        fixed(qv.y),
        fixed(qv.z),
        fixed(qw),
        s.description
    )
}

/// `v` with 4 decimals, no negative zero.
fn fixed(v: Real) -> String {
    let r = (v * 1e4).round() / 1e4;
    format!("{:.4}", if r == 0.0 { 0.0 } else { r })
}

/// `[a, b, ...]` with 4 decimals, each rounded toward the inside of its joint's limits
/// when rounding to nearest would leave them (a pasted seed must be within the limits).
fn seed_list(q: &[Real], limits: &[(Real, Real)]) -> String {
    let items: Vec<String> = q
        .iter()
        .zip(limits)
        .map(|(&v, &(lo, hi))| {
            let mut r = (v * 1e4).round() / 1e4;
            if r > hi {
                r = (v * 1e4).floor() / 1e4;
            }
            if r < lo {
                r = (v * 1e4).ceil() / 1e4;
            }
            fixed(r)
        })
        .collect();
    format!("[{}]", items.join(", "))
}
