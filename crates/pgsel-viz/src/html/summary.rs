//! The scene's summary section (rendered here, no script needed): robot, object,
//! trajectory, obstacles, weights and checks, inputs.
use std::fmt::Write;

use pgsel_core::collision::ShapeSpec;
use pgsel_core::grasp::{Objective, RankReport, Scene};
use pgsel_core::math::Real;
use pgsel_core::spatial::Se3;

use super::escape::text as esc;

/// A number for people: up to 4 decimals without trailing zeros, exponent form for
/// very small or large magnitudes, `–` when not finite.
pub(crate) fn num(x: Real) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    } else {
        format!("{x:.3e}")
    }
}

fn vec3(v: [Real; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn is_identity(p: &Se3) -> bool {
    (p.rot - pgsel_core::math::Mat3::identity()).abs().max() < 1e-12 && p.trans.norm() < 1e-12
}

fn pose(p: &Se3) -> String {
    let t = vec3([p.trans.x, p.trans.y, p.trans.z]);
    let r = (p.rot - pgsel_core::math::Mat3::identity()).abs().max() < 1e-12;
    if r {
        t
    } else {
        format!("{t}, rotated")
    }
}

/// The kind of a shape and its dimensions: `cylinder`, `r 0.035 m, h 0.12 m`.
pub(crate) fn shape(s: &ShapeSpec) -> (&'static str, String) {
    match s {
        ShapeSpec::Box { size } => ("box", format!("{} m", vec3(*size))),
        ShapeSpec::Sphere { radius } => ("sphere", format!("r {} m", num(*radius))),
        ShapeSpec::Cylinder { radius, height } => (
            "cylinder",
            format!("r {} m, h {} m", num(*radius), num(*height)),
        ),
        ShapeSpec::Capsule { radius, length } => (
            "capsule",
            format!("r {} m, length {} m", num(*radius), num(*length)),
        ),
        ShapeSpec::Convex { points } => ("convex", format!("hull of {} points", points.len())),
        ShapeSpec::Halfspaces { a, .. } => ("halfspaces", format!("{} half-spaces", a.len())),
    }
}

fn row(out: &mut String, key: &str, value_html: &str) {
    let _ = write!(out, "<tr><th>{}</th><td>{value_html}</td></tr>", esc(key));
}

fn on_off(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "<span class=\"off\">off</span>"
    }
}

/// The summary `<section>`.
pub(crate) fn section(report: &RankReport, scene: &Scene) -> String {
    let mut s = String::new();
    s.push_str("<section id=\"scene\"><h2>Scene</h2><div class=\"cards\">");

    // Robot.
    s.push_str("<div class=\"box\"><h3>Robot</h3><table class=\"kv\">");
    row(
        &mut s,
        "URDF",
        &format!("<code>{}</code>", esc(&scene.spec.robot.urdf)),
    );
    if !scene.model.name.is_empty() {
        row(&mut s, "name", &esc(&scene.model.name));
    }
    let tcp = scene
        .model
        .frames
        .get(scene.tcp.frame)
        .map_or("?", |f| f.name.as_str());
    let mut tcp_html = format!("<code>{}</code>", esc(tcp));
    if !is_identity(&scene.tcp.offset) {
        let _ = write!(tcp_html, ", offset {} m", esc(&pose(&scene.tcp.offset)));
    }
    row(&mut s, "TCP", &tcp_html);
    if !is_identity(&scene.base) {
        row(&mut s, "base", &format!("{} m", esc(&pose(&scene.base))));
    }
    row(
        &mut s,
        "active joints",
        &format!("{}", report.joint_names.len()),
    );
    if let Some(w) = scene.gripper.max_width {
        row(&mut s, "gripper opening", &format!("≤ {} m", num(w)));
    }
    s.push_str("</table></div>");

    // Object and trajectory.
    s.push_str("<div class=\"box\"><h3>Object and trajectory</h3><table class=\"kv\">");
    row(&mut s, "mass", &format!("{} kg", num(scene.object.mass)));
    let shape_html = match &scene.object.shape {
        Some(sh) => {
            let (kind, dims) = shape(sh);
            format!("{kind}, {}", esc(&dims))
        }
        None => "<span class=\"off\">none (no object_collision check)</span>".into(),
    };
    row(&mut s, "shape", &shape_html);
    let kf = scene.trajectory.keyframes();
    let duration = match (kf.first(), kf.last()) {
        (Some(a), Some(b)) => b.t - a.t,
        _ => 0.0,
    };
    let profile = match scene.trajectory.profile() {
        pgsel_core::grasp::Profile::Linear => "linear",
        pgsel_core::grasp::Profile::MinJerk => "min_jerk",
    };
    row(
        &mut s,
        "duration",
        &format!("{} s, {} keyframes, {profile}", num(duration), kf.len()),
    );
    let mut samples = format!("{} samples, dt′ = {} s", report.samples(), num(report.dt));
    if (scene.trajectory.dt() - report.dt).abs() > 1e-12 {
        let _ = write!(samples, " (scene dt {} s)", num(scene.trajectory.dt()));
    }
    row(&mut s, "sampling", &samples);
    s.push_str("</table></div>");

    // Weights and checks.
    s.push_str("<div class=\"box\"><h3>Weights and checks</h3><table class=\"kv\">");
    let weights: Vec<String> = Objective::ALL
        .iter()
        .map(|&o| {
            format!(
                "<span class=\"nw\">w<sub>{}</sub> = {}</span>",
                o.symbol(),
                num(report.weights[o])
            )
        })
        .collect();
    row(&mut s, "weights", &weights.join(", "));
    let c = &report.settings.checks;
    row(
        &mut s,
        "checks",
        &format!(
            "<span class=\"nw\">velocity {}</span>, <span class=\"nw\">effort {}</span>, \
             <span class=\"nw\">object collision {}</span>, \
             <span class=\"nw\">self collision {}</span>",
            on_off(c.velocity_limit),
            on_off(c.effort_limit),
            on_off(c.object_collision),
            on_off(c.self_collision)
        ),
    );
    row(
        &mut s,
        "collision",
        &format!(
            "δ = {} m{}",
            num(report.settings.delta),
            if report.settings.allow_collision {
                ", contacts allowed (<code>allow_collision</code>)"
            } else {
                ""
            }
        ),
    );
    let jac = serde_json::to_value(report.settings.manipulability_jacobian)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    row(&mut s, "manipulability Jacobian", &esc(&jac));
    s.push_str("</table></div>");
    s.push_str("</div>");

    // Obstacles.
    s.push_str("<div class=\"box wide\"><h3>Obstacles</h3>");
    if scene.obstacles.is_empty() {
        s.push_str("<p class=\"off\">none</p>");
    } else {
        s.push_str(
            "<table class=\"list\"><thead><tr><th>id</th><th>kind</th><th>size</th>\
             <th>position (m)</th></tr></thead><tbody>",
        );
        for o in &scene.obstacles {
            let (kind, dims) = shape(&o.shape);
            let _ = write!(
                s,
                "<tr><td><code>{}</code></td><td>{kind}</td><td>{}</td><td>{}</td></tr>",
                esc(&o.id),
                esc(&dims),
                esc(&pose(&o.pose))
            );
        }
        s.push_str("</tbody></table>");
    }
    s.push_str("</div>");

    // Inputs.
    s.push_str(
        "<div class=\"box wide\"><h3>Inputs</h3><table class=\"list\"><thead><tr>\
         <th>role</th><th>path</th><th>sha256</th></tr></thead><tbody>",
    );
    for f in &report.inputs {
        let short: String = f.sha256.chars().take(12).collect();
        let _ = write!(
            s,
            "<tr><td>{}</td><td><code>{}</code></td>\
             <td><code title=\"{}\">{}…</code></td></tr>",
            esc(&f.role),
            esc(&f.path),
            esc(&f.sha256),
            esc(&short)
        );
    }
    s.push_str("</tbody></table></div>");
    s.push_str("</section>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::num;
    use pgsel_core::math::Real;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(0.35), "0.35");
        assert_eq!(num(0.30000000000000004), "0.3");
        assert_eq!(num(3.0), "3");
        assert_eq!(num(-9.81), "-9.81");
        assert_eq!(num(1e-6), "1.000e-6");
        assert_eq!(num(Real::NAN), "–");
    }
}
