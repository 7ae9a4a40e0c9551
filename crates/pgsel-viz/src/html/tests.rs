//! The page as text: escaping of user data, the embedded JSON, the charts, no network.
use std::path::PathBuf;
use std::sync::OnceLock;

use pgsel_core::grasp::{load_scene, rank, RankReport, Scene};

use super::{report_html, ReportPage};

const EVIL_ID: &str = r#"<b>&"'x"#;
const SCRIPT_ID: &str = "</script><script>document.title='pwned'</script><!--";
const SVG: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
    <svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"40\" id=\"unit-svg\">\
    <rect width=\"120\" height=\"40\" fill=\"#abc\"/></svg>\n";

/// Scene (b) ranked once: it has feasible and infeasible grasps.
fn ranked() -> &'static (Scene, RankReport) {
    static R: OnceLock<(Scene, RankReport)> = OnceLock::new();
    R.get_or_init(|| {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/scenes/mug_line_obstacle.yaml");
        let scene = load_scene(&path).expect("scene (b) loads");
        let report = rank(&scene, &Default::default()).expect("scene (b) ranks");
        (scene, report)
    })
}

/// The report with hostile ids: the best grasp's is `EVIL_ID`, an infeasible one's
/// `SCRIPT_ID`, and that one's message carries markup too.
fn hostile() -> (RankReport, usize, usize) {
    let mut report = ranked().1.clone();
    let best = report.best.expect("scene (b) has a feasible grasp");
    let bad = report
        .grasps
        .iter()
        .position(|g| !g.feasible)
        .expect("scene (b) has an infeasible grasp");
    report.grasps[best].id = EVIL_ID.into();
    report.grasps[bad].id = SCRIPT_ID.into();
    if let Some(r) = report.grasps[bad].reason.as_mut() {
        r.message = "<img src=x onerror=alert(1)> & more".into();
    }
    (report, best, bad)
}

fn page(report: &RankReport, charts: Vec<String>) -> String {
    report_html(&ReportPage {
        report,
        scene: &ranked().0,
        scene_path: Some("assets/scenes/mug_line_obstacle.yaml".as_ref()),
        charts,
    })
}

/// The text between `<script type="application/json" id="pgsel-data">` and the next
/// `</script>`.
fn data_block(html: &str) -> &str {
    let open = "<script type=\"application/json\" id=\"pgsel-data\">";
    let start = html.find(open).expect("data block") + open.len();
    let len = html[start..].find("</script>").expect("data block ends");
    &html[start..start + len]
}

#[test]
fn user_strings_are_escaped_everywhere() {
    let (report, best, _) = hostile();
    let html = page(&report, vec![]);
    // Two script elements (data and code), each closed once: no id closed one early.
    assert_eq!(html.matches("<script").count(), 2, "script elements");
    assert_eq!(html.matches("</script>").count(), 2, "script ends");
    assert!(!html.contains("<!--"), "a comment opener got through");
    // The page itself uses no <b>, so any is the id.
    assert!(!html.contains("<b>"), "the id's markup got through");
    assert!(!html.contains("<img"), "the message's markup got through");
    // The header shows the id as text.
    let header =
        &html[html.find("<header>").expect("header")..html.find("</header>").expect("/header")];
    assert!(header.contains("&lt;b&gt;&amp;&quot;&#39;x"), "{header}");
    assert!(report.grasps[best].rank == Some(1));
    // The reasons list, too.
    assert!(html.contains("&lt;/script&gt;&lt;script&gt;"));
    assert!(html.contains("&lt;img src=x onerror=alert(1)&gt; &amp; more"));
}

#[test]
fn data_block_is_the_report_json() {
    let (report, _, _) = hostile();
    let html = page(&report, vec![]);
    let block = data_block(&html);
    assert!(!block.contains('<') && !block.contains('>') && !block.contains('&'));
    let back: serde_json::Value = serde_json::from_str(block).expect("the block is JSON");
    assert_eq!(back, report.to_json(false));
    assert!(back
        .get("grasps")
        .and_then(|g| g.as_array())
        .is_some_and(|g| g.iter().any(|g| g["id"] == SCRIPT_ID)));
}

#[test]
fn table_order_and_sections() {
    let report = &ranked().1;
    let html = page(report, vec![]);
    let order: Vec<String> = report.order().iter().map(|i| i.to_string()).collect();
    assert!(html.contains(&format!("data-order=\"{}\"", order.join(" "))));
    assert_eq!(order.len(), report.grasps.len());
    // One list entry per infeasible grasp, with its code.
    let bad: Vec<_> = report.grasps.iter().filter(|g| !g.feasible).collect();
    assert!(!bad.is_empty());
    assert_eq!(html.matches("<li data-index=").count(), bad.len());
    for g in bad {
        let code = g.reason.as_ref().expect("reason").code.as_str();
        assert!(html.contains(&format!("<li data-index=\"{}\">", g.index)));
        assert!(html.contains(&format!("<span class=\"code\">{code}</span>")));
    }
    // The header names the file, the version and the feasible count.
    assert!(html.contains("<span class=\"scene\" title=\"assets/scenes/mug_line_obstacle.yaml\">mug_line_obstacle.yaml</span>"));
    assert!(html.contains(&format!("pgsel {}", report.version)));
    assert!(html.contains(&format!(
        "{} / {}",
        report.feasible_count(),
        report.grasps.len()
    )));
    // The summary names the obstacles and the GPD input.
    assert!(html.contains("<code>wall_left</code>") && html.contains("<code>table</code>"));
    assert!(html.contains("mug_line_obstacle_gpd.txt"));
}

#[test]
fn charts_are_inlined_without_prologue() {
    let report = &ranked().1;
    let html = page(
        report,
        vec![SVG.into(), SVG.replace("unit-svg", "unit-svg-2")],
    );
    assert!(!html.contains("<?xml"));
    assert_eq!(html.matches("<figure class=\"chart\"").count(), 2);
    assert!(html.contains("<figure class=\"chart\" id=\"chart-1\">\n<svg xmlns"));
    assert!(html.contains("id=\"unit-svg-2\""));
    // No charts, no section.
    assert!(!page(report, vec![]).contains("id=\"charts\""));
}

#[test]
fn nothing_is_fetched_from_the_network() {
    let html = page(&ranked().1, vec![SVG.into()]);
    let lower = html.to_ascii_lowercase();
    for attr in ["src=", "href=", "url(", "@import", "srcset=", "action="] {
        for (i, _) in lower.match_indices(attr) {
            let rest = lower[i + attr.len()..].trim_start_matches(['"', '\'', ' ']);
            assert!(
                !rest.starts_with("http:")
                    && !rest.starts_with("https:")
                    && !rest.starts_with("//"),
                "a network reference: {}",
                &html[i..(i + 80).min(html.len())]
            );
        }
    }
    assert!(html.contains("default-src 'none'"), "the CSP meta tag");
}
