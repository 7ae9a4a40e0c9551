//! `pgsel inspect URDF|builtin:panda [--tcp LINK]`: the chain, joints, limits, masses.
use std::path::Path;

use pgsel_core::io::{ModelOptions, RobotSource};
use pgsel_core::model::JointKind;

use std::fmt::Write as _;

use crate::diagnostics::{emit, from_core, Failure};

/// Print a model summary.
pub fn run(urdf: &str, tcp: Option<&str>) -> Result<(), Failure> {
    let options = ModelOptions {
        tcp: tcp.map(str::to_string),
        ..ModelOptions::default()
    };
    let (model, geometry) = RobotSource::parse(urdf, Path::new(""))
        .and_then(|source| source.load_with_geometry(&options))
        .map_err(from_core)?;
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
    emit(&text)
}
