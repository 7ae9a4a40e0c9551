//! The HTML report in a real browser: the bundled scenes ranked, the page written to a
//! temporary directory and loaded in headless Chromium (`chromium --headless
//! --dump-dom`), then the DOM after the page's script ran is checked: one row per grasp
//! in the ranked order, reason codes on the infeasible rows, the charts, hostile ids
//! shown as text, and the initial sort from the URL fragment (`#sort=KEY`,
//! `#sort=-KEY`).
//!
//! Without `chromium` on `PATH` the tests print a note and pass, unless
//! `PGSEL_REQUIRE_REFERENCES=1`, when they fail.
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use pgsel_core::grasp::{load_scene, rank, RankReport, Scene};
use pgsel_viz::html::{report_html, ReportPage};

const SVG_A: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
    <svg xmlns=\"http://www.w3.org/2000/svg\" width=\"300\" height=\"80\" id=\"test-chart-a\">\
    <rect x=\"10\" y=\"10\" width=\"120\" height=\"60\" fill=\"#4c78a8\"/>\
    <text x=\"150\" y=\"45\">chart a</text></svg>\n";
const SVG_B: &str = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"300\" height=\"80\" \
    id=\"test-chart-b\"><circle cx=\"40\" cy=\"40\" r=\"30\" fill=\"#f58518\"/></svg>";
const EVIL_ID: &str = r#"<b>&"'x"#;
const SCRIPT_ID: &str = "</script><script>document.title='pwned'</script><!--";

/// The Chromium binary, or `None` (after a note) when the test should be skipped.
fn chromium() -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("chromium"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        if std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() == Ok("1") {
            panic!(
                "chromium is not on PATH and PGSEL_REQUIRE_REFERENCES=1: install it \
                 (Debian: apt-get install -y chromium) to check the HTML report"
            );
        }
        eprintln!("skipped: chromium is not on PATH (set PGSEL_REQUIRE_REFERENCES=1 to fail)");
    }
    found
}

fn ranked(file: &str) -> (Scene, RankReport) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(file);
    let scene = load_scene(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    let report = rank(&scene, &Default::default()).unwrap_or_else(|e| panic!("{file}: {e}"));
    (scene, report)
}

/// A fresh temporary directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgsel-html-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary directory");
    dir
}

fn write_page(dir: &Path, scene: &Scene, report: &RankReport, file: &str) -> (PathBuf, String) {
    let html = report_html(&ReportPage {
        report,
        scene,
        scene_path: Some(Path::new(file)),
        charts: vec![SVG_A.into(), SVG_B.into()],
    });
    let path = dir.join("report.html");
    std::fs::write(&path, &html).expect("write the page");
    (path, html)
}

/// The DOM Chromium has after loading `page` with the fragment `hash` ("" for none).
fn dump_dom(chrome: &Path, dir: &Path, page: &Path, hash: &str) -> String {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let n = RUNS.fetch_add(1, Ordering::Relaxed);
    let profile = dir.join(format!("profile-{n}"));
    let out_path = dir.join(format!("dom-{n}.html"));
    let out = std::fs::File::create(&out_path).expect("dom file");
    let url = format!(
        "file://{}{hash}",
        page.canonicalize().expect("page path").display()
    );
    let mut child = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-extensions",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait for chromium") {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium took more than 120 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "chromium failed on {url}: {status}");
    let dom = std::fs::read_to_string(&out_path).expect("read the DOM");
    assert!(
        dom.contains("</html>"),
        "no DOM from chromium for {url}: {dom:.300}"
    );
    dom
}

/// One rendered table row.
#[derive(Debug)]
struct Row {
    index: usize,
    rank: Option<usize>,
    reason: String,
    /// Each cell's text, entities decoded.
    cells: Vec<String>,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    let len = tag[i..].find('"')?;
    Some(decode(&tag[i..i + len]))
}

fn decode(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&nbsp;", "\u{a0}")
        .replace("&amp;", "&")
}

/// The text of an HTML fragment: tags dropped, entities decoded.
fn text_of(html: &str) -> String {
    let mut out = String::new();
    let mut in_tag = false;
    for c in html.chars() {
        match c {
            '<' => in_tag = true,
            '>' if in_tag => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    decode(&out)
}

fn rows(dom: &str) -> Vec<Row> {
    let open = "<tbody id=\"pgsel-rows\">";
    let start = dom.find(open).expect("the table body") + open.len();
    let end = start + dom[start..].find("</tbody>").expect("the table body ends");
    dom[start..end]
        .split("<tr ")
        .skip(1)
        .map(|tr| {
            let tag = &tr[..tr.find('>').expect("row tag")];
            let tag = format!(" {tag}");
            let cells = tr
                .split("<td")
                .skip(1)
                .map(|td| {
                    let body = &td[td.find('>').expect("cell tag") + 1..];
                    text_of(&body[..body.find("</td>").expect("cell end")])
                })
                .collect();
            Row {
                index: attr(&tag, "data-index")
                    .and_then(|s| s.parse().ok())
                    .expect("data-index"),
                rank: attr(&tag, "data-rank").and_then(|s| s.parse().ok()),
                reason: attr(&tag, "data-reason").unwrap_or_default(),
                cells,
            }
        })
        .collect()
}

fn indices(rows: &[Row]) -> Vec<usize> {
    rows.iter().map(|r| r.index).collect()
}

/// No `src=`, `href=`, `url(` or `@import` names an `http:`, `https:` or `//` address.
fn assert_self_contained(html: &str) {
    let lower = html.to_ascii_lowercase();
    for attr in [
        "src=",
        "href=",
        "url(",
        "@import",
        "srcset=",
        "action=",
        "xlink:href=",
    ] {
        for (i, _) in lower.match_indices(attr) {
            let rest = lower[i + attr.len()..].trim_start_matches(['"', '\'', ' ']);
            assert!(
                !(rest.starts_with("http:")
                    || rest.starts_with("https:")
                    || rest.starts_with("//")),
                "a network reference: {}",
                &html[i..(i + 80).min(html.len())]
            );
        }
    }
}

/// The checks common to every page: rows, order, reasons, charts.
fn check_default(report: &RankReport, dom: &str) {
    let rows = rows(dom);
    assert_eq!(rows.len(), report.grasps.len(), "one row per grasp");
    assert_eq!(indices(&rows), report.order(), "the ranked order");
    assert_eq!(Some(rows[0].index), report.best, "the best grasp first");
    assert_eq!(rows[0].rank, Some(1));
    for r in &rows {
        let g = &report.grasps[r.index];
        assert_eq!(r.cells[1], g.id, "the id cell shows the id as text");
        assert_eq!(r.rank, g.rank);
        match &g.reason {
            Some(x) => {
                assert_eq!(r.reason, x.code.as_str(), "grasp {}", g.id);
                let status = r.cells.last().expect("status cell");
                let want = match x.sample {
                    Some(k) => format!("{} @{k}", x.code.as_str()),
                    None => x.code.as_str().to_string(),
                };
                assert_eq!(status, &want, "grasp {}", g.id);
                // The message fills the cells of the missing score, costs and z-scores.
                assert_eq!(r.cells[2], x.message, "grasp {}", g.id);
            }
            None => {
                assert_eq!(r.reason, "");
                assert_eq!(r.cells.last().map(String::as_str), Some("ok"));
            }
        }
    }
    assert_eq!(
        dom.matches("<figure class=\"chart\"").count(),
        2,
        "two chart figures"
    );
    assert!(dom.contains("id=\"test-chart-a\"") && dom.contains("id=\"test-chart-b\""));
    assert!(!dom.contains("<?xml"));
}

/// Feasible grasps sorted by `key` (descending when `desc`), then the infeasible ones
/// in input order (null scores sort last either way), ties in ranked order.
fn expected(report: &RankReport, key: impl Fn(usize) -> f64, desc: bool) -> Vec<usize> {
    let order = report.order();
    let mut feasible: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&i| report.grasps[i].feasible)
        .collect();
    feasible.sort_by(|&a, &b| {
        let c = key(a).total_cmp(&key(b));
        if desc {
            c.reverse()
        } else {
            c
        }
    });
    feasible.extend(
        order
            .iter()
            .copied()
            .filter(|&i| !report.grasps[i].feasible),
    );
    feasible
}

#[test]
fn scene_a_renders_and_sorts() {
    let Some(chrome) = chromium() else { return };
    let file = "cylinder_pick_place.yaml";
    let (scene, report) = ranked(file);
    assert!(report.best.is_some() && report.feasible_count() >= 3);
    let dir = temp_dir("a");
    let (page, html) = write_page(&dir, &scene, &report, file);
    assert_self_contained(&html);

    let dom = dump_dom(&chrome, &dir, &page, "");
    check_default(&report, &dom);

    let score = |i: usize| report.grasps[i].score.expect("feasible score");
    let dom = dump_dom(&chrome, &dir, &page, "#sort=-score");
    let got = indices(&rows(&dom));
    assert_eq!(got, expected(&report, score, true), "#sort=-score");
    let worst = report
        .grasps
        .iter()
        .filter(|g| g.feasible)
        .max_by(|a, b| a.score.unwrap_or(0.0).total_cmp(&b.score.unwrap_or(0.0)))
        .expect("a feasible grasp");
    assert_eq!(got[0], worst.index, "the worst feasible grasp first");
    assert!(dom.contains("aria-sort=\"descending\""));

    let torque = |i: usize| report.grasps[i].costs.expect("costs").torque;
    let got = indices(&rows(&dump_dom(&chrome, &dir, &page, "#sort=torque")));
    assert_eq!(got, expected(&report, torque, false), "#sort=torque");
    assert_ne!(
        got,
        report.order(),
        "sorting by torque changes the order here"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scene_b_infeasible_reasons_and_hostile_ids() {
    let Some(chrome) = chromium() else { return };
    let file = "mug_line_obstacle.yaml";
    let (scene, mut report) = ranked(file);
    let bad: Vec<usize> = (0..report.grasps.len())
        .filter(|&i| !report.grasps[i].feasible)
        .collect();
    assert!(!bad.is_empty(), "scene (b) has infeasible grasps");
    let best = report.best.expect("scene (b) has a feasible grasp");
    report.grasps[best].id = EVIL_ID.into();
    report.grasps[bad[0]].id = SCRIPT_ID.into();
    let dir = temp_dir("b");
    let (page, html) = write_page(&dir, &scene, &report, file);
    assert_self_contained(&html);

    let dom = dump_dom(&chrome, &dir, &page, "");
    check_default(&report, &dom);
    // The hostile ids are text: no element made of them, the title untouched, and every
    // row rendered (the script was not cut short).
    assert!(!dom.contains("<b>"), "an id became markup");
    assert!(dom.contains("<title>pgsel ranking – mug_line_obstacle.yaml</title>"));
    let best_card = &dom[dom.find("id=\"pgsel-best\"").expect("best card")..];
    let best_text = text_of(
        &best_card[best_card.find('>').expect("tag") + 1..best_card.find("</div>").expect("end")],
    );
    assert_eq!(best_text, EVIL_ID);
    // Every infeasible grasp is listed with its code in the reasons section.
    let list = &dom[dom.find("<ul class=\"reasons\">").expect("reasons list")..];
    let list = &list[..list.find("</ul>").expect("list end")];
    assert_eq!(list.matches("<li ").count(), bad.len());
    for &i in &bad {
        let code = report.grasps[i]
            .reason
            .as_ref()
            .expect("reason")
            .code
            .as_str();
        assert!(
            list.contains(&format!("<span class=\"code\">{code}</span>")),
            "{code}"
        );
    }
    // Every grasp of scene (b) comes from its GPD file: the source column is there.
    assert!(report.grasps.iter().all(|g| g.source.is_some()));
    assert!(dom.contains("data-key=\"source_file\""));

    // #sort=reason: the infeasible grasps first, by code, ties in input order.
    let rows_r = rows(&dump_dom(&chrome, &dir, &page, "#sort=reason"));
    let mut want: Vec<(String, usize)> = bad
        .iter()
        .map(|&i| {
            let code = report.grasps[i]
                .reason
                .as_ref()
                .expect("reason")
                .code
                .as_str();
            (code.to_string(), i)
        })
        .collect();
    want.sort_by(|a, b| a.0.cmp(&b.0));
    let got: Vec<(String, usize)> = rows_r
        .iter()
        .take(bad.len())
        .map(|r| (r.reason.clone(), r.index))
        .collect();
    assert_eq!(got, want, "#sort=reason");
    assert!(rows_r[bad.len()..].iter().all(|r| r.reason.is_empty()));

    // #sort=-min_clearance: the largest clearance first, grasps without one last.
    let rows_c = rows(&dump_dom(&chrome, &dir, &page, "#sort=-min_clearance"));
    let clear: Vec<Option<f64>> = rows_c
        .iter()
        .map(|r| report.grasps[r.index].min_clearance)
        .collect();
    let known = clear.iter().take_while(|c| c.is_some()).count();
    assert!(known > 1 && clear[known..].iter().all(Option::is_none));
    assert!(clear[..known].windows(2).all(|w| w[0] >= w[1]), "{clear:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
