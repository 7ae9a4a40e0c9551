//! One self-contained HTML page of a ranking (`pgsel rank SCENE --report FILE.html`), for
//! readers without Foxglove: [`report_html`] renders a [`ReportPage`].
//!
//! The page needs nothing from the network: its script and style sheet are inline, the
//! charts are inline SVG, it names no font, image or script by URL, and a
//! `Content-Security-Policy` meta tag forbids the browser to fetch anything.
//!
//! # Sections
//!
//! - a header: the scene file, the pgsel version, the best grasp and its score, how many
//!   grasps are feasible;
//! - the scene: robot (URDF, TCP), object (mass, shape), trajectory (duration, samples,
//!   `dt′`), weights and checks in force, obstacles, and the input files with their
//!   SHA-256 (shortened; the full digest is the tooltip);
//! - the ranked table, one row per grasp: feasible grasps by rank, then the infeasible
//!   ones in input order ([`RankReport::order`]);
//! - the infeasible grasps with their reasons;
//! - the charts.
//!
//! # The table
//!
//! The report's JSON ([`RankReport::to_json`], without trajectories) is embedded in
//! `<script type="application/json" id="pgsel-data">`, with `<`, `>` and `&` written as
//! `\u003c`, `\u003e` and `\u0026` so that no user string can end the script element.
//! An inline script (no libraries) builds the table's header and rows from it, so the
//! rows are there only when the script ran; every user string is set as text, never as
//! markup. Numbers are formatted as in `pgsel rank --format table`: raw costs with 4
//! decimals in exponent form, z-scores and the score signed with 3 decimals; the
//! clearance is in millimetres, and each number's full value is its tooltip. In the row
//! of an infeasible grasp the reason's message fills the cells of the score, costs and
//! z-scores it does not have, and the last column (`status`) gives its code and sample.
//!
//! Clicking a column header sorts by that column, clicking it again reverses the order.
//! Numbers sort numerically, text by code point, empty cells (`–`, a `null` of the JSON)
//! are last in either direction, and ties keep the ranked order. The first click sorts
//! ascending, except for `pareto` and `source_score` (a detector's score, higher is
//! better), which start descending.
//!
//! The URL's fragment sets an initial sort, and clicking updates it: `#sort=KEY` sorts
//! ascending, `#sort=-KEY` descending, where `KEY` is one of `rank`, `id`, `score`,
//! `collision`, `torque`, `safety`, `manipulability` (the raw costs), `z_collision`,
//! `z_torque`, `z_safety`, `z_manipulability`, `min_clearance`, `closest`, `pareto`,
//! `reason`, and, when some grasp was imported from a file, `source_file`,
//! `source_score` and `source_width` (the names of the CSV's columns). An unknown key
//! leaves the ranked order. `#sort=-score` thus lists the worst feasible grasp first.
//!
//! Each rendered row (`<tbody id="pgsel-rows">`) carries `data-index` (the grasp's
//! `index`), `data-rank` (empty when infeasible) and `data-reason` (the reason's code,
//! empty when feasible), for tests and for readers of the DOM.
use std::fmt::Write;
use std::path::Path;

use pgsel_core::grasp::{Objective, RankReport, Scene};

mod escape;
mod summary;

use escape::text as esc;

const SCRIPT: &str = include_str!("html/report.js");
const STYLE: &str = include_str!("html/report.css");

/// What [`report_html`] puts on the page.
#[derive(Clone, Debug)]
pub struct ReportPage<'a> {
    /// The ranking.
    pub report: &'a RankReport,
    /// The scene it ranked (robot, object, trajectory and obstacles for the summary).
    pub scene: &'a Scene,
    /// The scene file as the user named it; [`Scene::file`] when `None`.
    pub scene_path: Option<&'a Path>,
    /// Charts, each a complete SVG document (an XML declaration or doctype is dropped);
    /// each is inlined in its own `<figure>`, in this order.
    pub charts: Vec<String>,
}

/// The page: one HTML document, UTF-8, with everything inline (see the [module
/// documentation](self)).
pub fn report_html(page: &ReportPage) -> String {
    let report = page.report;
    let path = page.scene_path.unwrap_or_else(|| page.scene.file());
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut s = String::with_capacity(64 * 1024);
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n",
    );
    s.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    s.push_str("<meta name=\"generator\" content=\"pgsel ");
    s.push_str(&esc(&report.version));
    s.push_str("\">\n");
    let _ = writeln!(s, "<title>pgsel ranking – {}</title>", esc(&name));
    let _ = writeln!(s, "<style>\n{STYLE}</style>\n</head>\n<body>");
    header(&mut s, report, &name, path);
    s.push_str("<main>\n");
    s.push_str(&summary::section(report, page.scene));
    table(&mut s, report);
    reasons(&mut s, report);
    charts(&mut s, &page.charts);
    s.push_str("</main>\n");
    let _ = writeln!(
        s,
        "<footer>Written by pgsel {}. This page is self-contained: it loads nothing from \
         the network. The full ranking is embedded as JSON (<code>#pgsel-data</code>; \
         <a id=\"pgsel-download\" href=\"#\">download</a>).</footer>",
        esc(&report.version)
    );
    let json = serde_json::to_string(&report.to_json(false)).unwrap_or_else(|_| "{}".into());
    let _ = writeln!(
        s,
        "<script type=\"application/json\" id=\"pgsel-data\">{}</script>",
        escape::json_for_script(&json)
    );
    let _ = writeln!(s, "<script>\n{SCRIPT}</script>\n</body>\n</html>");
    s
}

fn header(s: &mut String, report: &RankReport, name: &str, path: &Path) {
    let feasible = report.feasible_count();
    let total = report.grasps.len();
    let _ = write!(
        s,
        "<header>\n<h1>pgsel ranking <span class=\"scene\" title=\"{}\">{}</span></h1>\n\
         <p class=\"meta\">pgsel {} · output schema {} · scene sha256 \
         <code title=\"{}\">{}…</code></p>\n<div class=\"cards\">",
        esc(&path.display().to_string()),
        esc(name),
        esc(&report.version),
        report.schema_version,
        esc(&report.scene_sha256),
        esc(&report.scene_sha256.chars().take(12).collect::<String>()),
    );
    match report.best.and_then(|b| report.grasps.get(b)) {
        Some(g) => {
            let score = g.score.map_or("–".into(), |x| format!("{x:+.3}"));
            let from = g.source.as_ref().map_or(String::new(), |src| {
                format!(" · {} row {}", esc(&src.file), src.row)
            });
            let _ = write!(
                s,
                "<div class=\"card best\"><div class=\"label\">best grasp</div>\
                 <div class=\"value\" id=\"pgsel-best\">{}</div><div class=\"sub\">score \
                 {score} · index {}{from}</div></div>",
                esc(&g.id),
                g.index
            );
        }
        None => s.push_str(
            "<div class=\"card best none\"><div class=\"label\">best grasp</div>\
             <div class=\"value\" id=\"pgsel-best\">none</div>\
             <div class=\"sub\">no grasp is feasible</div></div>",
        ),
    }
    let _ = write!(
        s,
        "<div class=\"card\"><div class=\"label\">feasible</div><div class=\"value\">\
         {feasible} / {total}</div><div class=\"sub\">{} infeasible</div></div>",
        total - feasible
    );
    let winners: Vec<String> = Objective::ALL
        .iter()
        .map(|&o| {
            let id = report.winners[o]
                .and_then(|i| report.grasps.get(i))
                .map_or("–".into(), |g| esc(&g.id));
            format!("J<sub>{}</sub> {id}", o.symbol())
        })
        .collect();
    let _ = write!(
        s,
        "<div class=\"card\"><div class=\"label\">best per objective</div>\
         <div class=\"sub winners\">{}</div></div>",
        winners.join("<br>")
    );
    s.push_str("</div>\n</header>\n");
}

fn table(s: &mut String, report: &RankReport) {
    let order: Vec<String> = report.order().iter().map(|i| i.to_string()).collect();
    let _ = write!(
        s,
        "<section id=\"ranking\"><h2>Ranking</h2>\n<p class=\"hint\">Lower is better \
         for every cost and for the score (<i>S</i> = Σ w<sub>i</sub> z<sub>i</sub>). \
         Click a column header to sort, again to reverse. <span class=\"legend\">\
         <span class=\"swatch best\"></span>best <span class=\"swatch win\"></span>\
         smallest cost of its column <span class=\"pmark\">P</span> Pareto front \
         <span class=\"swatch infeasible\"></span>infeasible</span></p>\n\
         <noscript><p class=\"warn\">The table is built by the page's script: enable \
         JavaScript to see it. The JSON is in the page source.</p></noscript>\n\
         <div class=\"scroll\"><table id=\"pgsel-table\" data-order=\"{}\">\
         <thead></thead><tbody id=\"pgsel-rows\"></tbody></table></div>\n</section>\n",
        order.join(" ")
    );
}

fn reasons(s: &mut String, report: &RankReport) {
    let bad: Vec<_> = report.grasps.iter().filter(|g| !g.feasible).collect();
    s.push_str("<section id=\"infeasible\"><h2>Infeasible grasps</h2>\n");
    if bad.is_empty() {
        s.push_str("<p>Every grasp is feasible.</p>\n</section>\n");
        return;
    }
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for g in &bad {
        let code = g.reason.as_ref().map_or("unknown", |r| r.code.as_str());
        match counts.iter_mut().find(|(c, _)| *c == code) {
            Some((_, n)) => *n += 1,
            None => counts.push((code, 1)),
        }
    }
    let counts: Vec<String> = counts
        .iter()
        .map(|(c, n)| format!("<span class=\"code\">{c}</span> × {n}"))
        .collect();
    let _ = writeln!(
        s,
        "<p class=\"counts\">{}</p>\n<ul class=\"reasons\">",
        counts.join(" ")
    );
    for g in bad {
        let _ = write!(
            s,
            "<li data-index=\"{}\"><code class=\"gid\">{}</code> ",
            g.index,
            esc(&g.id)
        );
        match &g.reason {
            Some(r) => {
                let _ = write!(s, "<span class=\"code\">{}</span>", r.code.as_str());
                if let Some(k) = r.sample {
                    let _ = write!(s, " <span class=\"at\">at sample {k}</span>");
                }
                let _ = write!(s, " <span class=\"msg\">{}</span>", esc(&r.message));
            }
            None => s.push_str("<span class=\"code\">unknown</span>"),
        }
        s.push_str("</li>\n");
    }
    s.push_str("</ul>\n</section>\n");
}

fn charts(s: &mut String, charts: &[String]) {
    if charts.is_empty() {
        return;
    }
    s.push_str("<section id=\"charts\"><h2>Charts</h2>\n");
    for (i, svg) in charts.iter().enumerate() {
        let _ = writeln!(
            s,
            "<figure class=\"chart\" id=\"chart-{}\">\n{}\n</figure>",
            i + 1,
            escape::svg_inline(svg)
        );
    }
    s.push_str("</section>\n");
}

#[cfg(test)]
mod tests;
