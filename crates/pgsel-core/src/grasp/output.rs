//! The human and spreadsheet outputs of a ranking: a table and CSV, both made from the
//! typed [`RankReport`] (the JSON document is the report itself, see
//! [`RankReport::to_json`]). Non-finite numbers never appear: they are `-` (table) or
//! empty (CSV).
use super::objective::Objective;
use super::report::RankReport;
use crate::math::Real;

fn fmt_num(x: Option<Real>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.4e}"),
        _ => "-".into(),
    }
}

fn fmt_z(x: Option<Real>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:+.3}"),
        _ => "-".into(),
    }
}

/// A plain-text table: feasible grasps best first, then the infeasible ones with why.
/// `*` marks the best grasp, `P` the Pareto front.
pub fn to_table(report: &RankReport) -> String {
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut header: Vec<String> = ["rank", "", "id", "status"].map(String::from).to_vec();
    header.extend(Objective::ALL.map(|o| format!("J_{}", o.symbol())));
    header.extend(Objective::ALL.map(|o| format!("z_{}", o.symbol())));
    header.push("score".into());
    // Imported grasps: the detector's score and the width, where the files give them.
    let source = |g: &super::report::GraspReport| g.source.clone();
    let has_score = report
        .grasps
        .iter()
        .any(|g| source(g).and_then(|s| s.score).is_some());
    let has_width = report
        .grasps
        .iter()
        .any(|g| source(g).and_then(|s| s.width).is_some());
    if has_score {
        header.push("det_score".into());
    }
    if has_width {
        header.push("width".into());
    }
    // IK branches (docs/method.md#ik-branches): the kept one, feasible / tried.
    let has_branches = report.grasps.iter().any(|g| g.branches.tried > 1);
    if has_branches {
        header.push("branch".into());
    }
    for g in report.order() {
        let res = &report.grasps[g];
        let mark = format!(
            "{}{}",
            if report.best == Some(g) { "*" } else { " " },
            if res.pareto { "P" } else { " " }
        );
        let status = match &res.reason {
            None => "ok".to_string(),
            Some(x) => match x.sample {
                Some(k) => format!("{} @{k}", x.code.as_str()),
                None => x.code.as_str().to_string(),
            },
        };
        let mut row = vec![
            res.rank.map_or("-".into(), |k| k.to_string()),
            mark,
            table_text(&res.id),
            status,
        ];
        for o in Objective::ALL {
            row.push(fmt_num(res.costs.map(|c| c[o])));
        }
        for o in Objective::ALL {
            row.push(fmt_z(res.zscores.map(|z| z[o])));
        }
        row.push(fmt_z(res.score));
        let src = res.source.as_ref();
        if has_score {
            row.push(
                src.and_then(|s| s.score)
                    .map_or("-".into(), |x| format!("{x:.4}")),
            );
        }
        if has_width {
            row.push(
                src.and_then(|s| s.width)
                    .map_or("-".into(), |x| format!("{x:.4}")),
            );
        }
        if has_branches {
            let b = &res.branches;
            row.push(format!(
                "{} {}/{}",
                b.kept.map_or("-".into(), |k| k.to_string()),
                b.feasible,
                b.tried
            ));
        }
        rows.push(row);
    }
    let mut width: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for row in &rows {
        for (i, c) in row.iter().enumerate() {
            width[i] = width[i].max(c.chars().count());
        }
    }
    let line = |cells: Vec<String>| -> String {
        cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                // Padded by hand: `format!`'s width is capped at 65,535.
                let pad = " ".repeat(width[i].saturating_sub(c.chars().count()));
                if i == 2 || i == 3 {
                    format!("{c}{pad}")
                } else {
                    format!("{pad}{c}")
                }
            })
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_string()
    };
    let mut s = line(header);
    s.push('\n');
    for row in rows {
        s.push_str(&line(row));
        s.push('\n');
    }
    let weights: Vec<String> = report
        .weights
        .iter()
        .map(|(o, w)| format!("{}={w}", o.symbol()))
        .collect();
    s.push_str(&format!(
        "\n{} of {} grasps feasible; weights {}; {} samples, dt = {}\n",
        report.feasible_count(),
        report.grasps.len(),
        weights.join(" "),
        report.samples(),
        report.dt
    ));
    if has_branches {
        let tried: usize = report.grasps.iter().map(|g| g.branches.tried).sum();
        let feasible: usize = report.grasps.iter().map(|g| g.branches.feasible).sum();
        s.push_str(&format!(
            "IK branches: {tried} tracked, {feasible} feasible candidates ranked; branch = \
             the kept one, feasible/tried\n"
        ));
    }
    match report.best {
        Some(b) => {
            let from = report.grasps[b]
                .source
                .as_ref()
                .map_or(String::new(), |src| {
                    format!(", {} row {}", src.file, src.row)
                });
            s.push_str(&format!(
                "best: {} (index {b}{from}); * best, P Pareto front\n",
                table_text(&report.grasps[b].id)
            ))
        }
        None => s.push_str("best: none (no feasible grasp)\n"),
    }
    s.push_str(&sensitivity_lines(report));
    s.push_str(&pose_lines(report));
    for res in report.grasps.iter().filter(|g| !g.feasible) {
        if let Some(x) = &res.reason {
            s.push_str(&format!(
                "  {}: {}\n",
                table_text(&res.id),
                escape_controls(&x.message)
            ));
        }
    }
    s
}

/// The table's footer lines on the weights (`docs/method.md#weight-sensitivity`): how far
/// the weights must move before another grasp wins, and the largest shares of wins under
/// random weights (at most three).
fn sensitivity_lines(report: &RankReport) -> String {
    let Some(w) = &report.sensitivity.weights else {
        return String::new();
    };
    let winner = table_text(&report.grasps[w.winner].id);
    let mut s = match &w.nearest {
        Some(r) => format!(
            "stability: {winner} stays best until the weights change by {:.1}% (relative L2); \
             then {} wins\n",
            100.0 * r.change.unwrap_or(0.0),
            table_text(&r.id)
        ),
        None => format!("stability: {winner} is best at every choice of weights\n"),
    };
    let shares = &report.sensitivity.win_shares;
    let mut top: Vec<(usize, Real)> = shares
        .shares
        .iter()
        .enumerate()
        .filter_map(|(g, x)| x.filter(|&x| x > 0.0).map(|x| (g, x)))
        .collect();
    top.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let listed: Vec<String> = top
        .iter()
        .take(3)
        .map(|&(g, x)| format!("{} {:.1}%", table_text(&report.grasps[g].id), 100.0 * x))
        .collect();
    s.push_str(&format!(
        "wins under {} random weightings: {}{}\n",
        shares.samples,
        listed.join(", "),
        if top.len() > 3 {
            format!(" ({} more)", top.len() - 3)
        } else {
            String::new()
        }
    ));
    s
}

/// The table's lines on the pose sensitivity (`docs/method.md#pose-sensitivity`), when it
/// ran: per grasp, the share of perturbed copies that stay feasible and that win, and
/// the spread of their scores.
fn pose_lines(report: &RankReport) -> String {
    let Some(p) = &report.pose_sensitivity else {
        return String::new();
    };
    let mut s = format!(
        "pose sensitivity ({} copies within ±{} mm and ±{}° in the grasp frame, seed {:#x}):\n",
        p.copies,
        1000.0 * p.position,
        p.angle,
        p.seed
    );
    for g in &p.grasps {
        let verb = if g.rank == 1 {
            "still win"
        } else {
            "would win"
        };
        s.push_str(&format!(
            "  {} (rank {}, score {:.3}): {:.0}% stay feasible, {:.0}% {verb}",
            table_text(&g.id),
            g.rank,
            g.score,
            100.0 * g.feasible_share,
            100.0 * g.win_share,
        ));
        if let Some(x) = &g.spread {
            s.push_str(&format!(
                "; scores {:.3} to {:.3}, median {:.3}",
                x.min, x.max, x.median
            ));
        }
        if !g.reasons.is_empty() {
            let r: Vec<String> = g.reasons.iter().map(|(k, n)| format!("{n} {k}")).collect();
            s.push_str(&format!("; infeasible: {}", r.join(", ")));
        }
        s.push('\n');
    }
    s
}

/// The longest id the table shows whole; longer ones keep their last
/// `TABLE_ID_CHARS - 1` characters after a `…` (the JSON and CSV have them whole).
pub const TABLE_ID_CHARS: usize = 64;

/// Control characters (newlines, escape sequences) as `\n`, `\u{1b}`: a table for a
/// terminal never carries them raw.
fn escape_controls(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// An id as the table shows it: control characters escaped, shortened at the start to
/// [`TABLE_ID_CHARS`].
fn table_text(id: &str) -> String {
    let e = escape_controls(id);
    let n = e.chars().count();
    if n <= TABLE_ID_CHARS {
        e
    } else {
        let tail: String = e.chars().skip(n - (TABLE_ID_CHARS - 1)).collect();
        format!("…{tail}")
    }
}

/// A CSV field (RFC 4180): quoted when it holds a comma, a quote, a line break or any
/// other control character, quotes doubled; the content itself is kept.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"']) || s.chars().any(char::is_control) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// CSV, one row per grasp in input order; empty cells where a value is null.
pub fn to_csv(report: &RankReport) -> String {
    let mut header: Vec<String> = ["index", "id", "feasible", "reason", "sample"]
        .map(String::from)
        .to_vec();
    header.extend(Objective::ALL.map(|o| o.name().to_string()));
    header.extend(Objective::ALL.map(|o| format!("z_{}", o.name())));
    header.extend(["score", "rank", "pareto", "best", "min_clearance"].map(String::from));
    header.extend(["source_file", "source_row", "source_score", "source_width"].map(String::from));
    header.extend(["branch", "branches_feasible", "branches_tried", "cause"].map(String::from));
    let mut s = header.join(",");
    s.push('\n');
    let f = |x: Option<Real>| {
        x.filter(|v| v.is_finite())
            .map_or(String::new(), |v| format!("{v:e}"))
    };
    for g in &report.grasps {
        let i = g.index;
        let mut row = vec![
            i.to_string(),
            csv_field(&g.id),
            g.feasible.to_string(),
            g.reason
                .as_ref()
                .map_or(String::new(), |x| x.code.as_str().to_string()),
            g.reason
                .as_ref()
                .and_then(|x| x.sample)
                .map_or(String::new(), |k| k.to_string()),
        ];
        for o in Objective::ALL {
            row.push(f(g.costs.map(|c| c[o])));
        }
        for o in Objective::ALL {
            row.push(f(g.zscores.map(|z| z[o])));
        }
        row.push(f(g.score));
        row.push(g.rank.map_or(String::new(), |k| k.to_string()));
        row.push(g.pareto.to_string());
        row.push((report.best == Some(i)).to_string());
        row.push(f(g.min_clearance));
        match &g.source {
            Some(src) => {
                row.push(csv_field(&src.file));
                row.push(src.row.to_string());
                row.push(f(src.score));
                row.push(f(src.width));
            }
            None => row.extend(std::iter::repeat_n(String::new(), 4)),
        }
        row.push(g.branches.kept.map_or(String::new(), |k| k.to_string()));
        row.push(g.branches.feasible.to_string());
        row.push(g.branches.tried.to_string());
        row.push(
            g.reason
                .as_ref()
                .and_then(|x| x.cause)
                .map_or(String::new(), |c| c.as_str().to_string()),
        );
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}
