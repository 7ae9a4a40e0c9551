//! The standard-score charts, rendered to pixels with resvg (on the bundled font) and
//! checked there: the panels, the red winner bar of each at the winner's column, the grey
//! placeholders of infeasible grasps, and at 200 grasps labels that do not overlap.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::sync::OnceLock;

use pgsel_core::grasp::{load_scene, rank, Objective, RankReport, Reason, ReasonCode};
use pgsel_viz::plot::{
    font_bytes, scores_svg, PlotOptions, FONT_FAMILY, FRAME, INFEASIBLE, INFEASIBLE_BAND, OTHER,
    PARETO, SVG_FONT_FAMILY, WINNER,
};
use plotters::style::RGBColor;
use resvg::usvg;

fn ranked(scene: &str) -> RankReport {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(scene);
    let scene = load_scene(&path).unwrap();
    rank(&scene, &Default::default()).unwrap()
}

/// Scene (a), the paper's experiment 1 (25 grasps).
fn scene_a() -> &'static RankReport {
    static R: OnceLock<RankReport> = OnceLock::new();
    R.get_or_init(|| ranked("cylinder_pick_place.yaml"))
}

/// The mug scene: some grasps are infeasible.
fn mug() -> &'static RankReport {
    static R: OnceLock<RankReport> = OnceLock::new();
    R.get_or_init(|| ranked("mug_line_obstacle.yaml"))
}

/// Serves the bundled font for its family name and for `sans-serif`, nothing else.
struct BundledFont;

impl usvg::FontResolver for BundledFont {
    fn select_font(&self, font: &usvg::Font) -> Option<usvg::FontKey> {
        font.families()
            .iter()
            .any(|f| match f {
                usvg::FontFamily::Named(name) => name == FONT_FAMILY,
                usvg::FontFamily::SansSerif => true,
                _ => false,
            })
            .then_some(usvg::FontKey(0))
    }
    fn select_fallback(
        &self,
        _: char,
        _: &usvg::Font,
        _: &[usvg::FontKey],
    ) -> Option<usvg::FontKey> {
        None
    }
    fn load(&self, _: usvg::FontKey) -> Option<usvg::FontData> {
        Some(usvg::FontData::new(font_bytes(), 0))
    }
}

/// A rendered figure: its text boxes and its pixels.
struct Figure {
    w: u32,
    h: u32,
    rgb: Vec<[u8; 3]>,
    /// Every `<text>`: its string and its box (x0, y0, x1, y1) on the canvas.
    texts: Vec<(String, [f32; 4])>,
    png: Vec<u8>,
}

fn collect_texts(g: &usvg::Group, out: &mut Vec<(String, [f32; 4])>) {
    for node in g.children() {
        match node {
            usvg::Node::Group(g) => collect_texts(g, out),
            usvg::Node::Text(t) => {
                let s: String = t.chunks().iter().map(|c| c.text()).collect();
                let b = t.abs_bounding_box();
                out.push((s, [b.left(), b.top(), b.right(), b.bottom()]));
            }
            _ => {}
        }
    }
}

fn render(svg: &str) -> Figure {
    let opt = usvg::Options::default();
    let resolvers = usvg::Resolvers {
        font: &BundledFont,
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &opt, &resolvers).unwrap();
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    let mut texts = Vec::new();
    collect_texts(tree.root(), &mut texts);
    let rgb = pixmap
        .pixels()
        .iter()
        .map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect();
    Figure {
        w: size.width(),
        h: size.height(),
        rgb,
        texts,
        png: pixmap.encode_png().unwrap(),
    }
}

/// Writes a figure for a person to look at when `PGSEL_PLOT_DUMP` names a folder.
fn dump(name: &str, svg: &str, fig: &Figure) {
    if let Some(dir) = std::env::var_os("PGSEL_PLOT_DUMP") {
        let dir = Path::new(&dir);
        std::fs::write(dir.join(format!("{name}.svg")), svg).unwrap();
        std::fs::write(dir.join(format!("{name}.png")), &fig.png).unwrap();
    }
}

/// A box of pixels, inclusive.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Region {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
    pixels: usize,
}

impl Region {
    fn width(&self) -> u32 {
        self.x1 - self.x0 + 1
    }
    fn height(&self) -> u32 {
        self.y1 - self.y0 + 1
    }
    /// The plot area a frame encloses.
    fn inside(&self) -> Region {
        Region {
            x0: self.x0 + 1,
            y0: self.y0 + 1,
            x1: self.x1 - 1,
            y1: self.y1 - 1,
            pixels: 0,
        }
    }
}

fn rgb(c: RGBColor) -> [u8; 3] {
    [c.0, c.1, c.2]
}

impl Figure {
    fn at(&self, x: u32, y: u32) -> [u8; 3] {
        self.rgb[(y * self.w + x) as usize]
    }

    /// The 4-connected regions of exactly `color` inside `within`.
    fn regions(&self, color: RGBColor, within: Region) -> Vec<Region> {
        let c = rgb(color);
        let (w, h) = (within.width() as usize, within.height() as usize);
        let mut seen = vec![false; w * h];
        let mut out = Vec::new();
        for sy in 0..h {
            for sx in 0..w {
                let at = |x: usize, y: usize| self.at(within.x0 + x as u32, within.y0 + y as u32);
                if seen[sy * w + sx] || at(sx, sy) != c {
                    continue;
                }
                let mut r = Region {
                    x0: u32::MAX,
                    y0: u32::MAX,
                    x1: 0,
                    y1: 0,
                    pixels: 0,
                };
                let mut stack = vec![(sx, sy)];
                seen[sy * w + sx] = true;
                while let Some((x, y)) = stack.pop() {
                    let (gx, gy) = (within.x0 + x as u32, within.y0 + y as u32);
                    r.x0 = r.x0.min(gx);
                    r.y0 = r.y0.min(gy);
                    r.x1 = r.x1.max(gx);
                    r.y1 = r.y1.max(gy);
                    r.pixels += 1;
                    let mut push = |x: usize, y: usize| {
                        if !seen[y * w + x] && at(x, y) == c {
                            seen[y * w + x] = true;
                            stack.push((x, y));
                        }
                    };
                    if x > 0 {
                        push(x - 1, y);
                    }
                    if x + 1 < w {
                        push(x + 1, y);
                    }
                    if y > 0 {
                        push(x, y - 1);
                    }
                    if y + 1 < h {
                        push(x, y + 1);
                    }
                }
                out.push(r);
            }
        }
        out
    }

    fn all(&self) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: self.w - 1,
            y1: self.h - 1,
            pixels: 0,
        }
    }

    /// The plot frames, top to bottom: rings of [`FRAME`] at least 100 × 50 px.
    fn frames(&self) -> Vec<Region> {
        let mut f: Vec<Region> = self
            .regions(FRAME, self.all())
            .into_iter()
            .filter(|r| r.width() >= 100 && r.height() >= 50)
            .collect();
        f.sort_by_key(|r| r.y0);
        f
    }

    /// Grasp `i`'s column of `n` in a plot area, as pixel columns.
    fn column(area: Region, i: usize, n: usize) -> (u32, u32) {
        let w = f64::from(area.width());
        let x = |f: f64| area.x0 + (f * w / n as f64).round() as u32;
        (x(i as f64), x(i as f64 + 1.0) - 1)
    }

    /// The index of the column a pixel column is in.
    fn index_at(area: Region, x: f64, n: usize) -> usize {
        ((x - f64::from(area.x0)) / f64::from(area.width()) * n as f64).floor() as usize
    }

    /// Some pixel of exactly `color` in the columns `x0..=x1` of `area`.
    fn has(&self, color: RGBColor, area: Region, (x0, x1): (u32, u32)) -> bool {
        (area.y0..=area.y1).any(|y| (x0..=x1).any(|x| self.at(x, y) == rgb(color)))
    }
}

/// The bar panels' winners, top to bottom: each objective's, then the best.
fn expected_winners(r: &RankReport) -> Vec<Option<usize>> {
    let mut w: Vec<Option<usize>> = Objective::ALL.iter().map(|o| r.winners[*o]).collect();
    w.push(r.best);
    w
}

/// In each bar panel, one red bar, in the winner's column; one neutral bar per other
/// feasible grasp.
fn check_bars(fig: &Figure, r: &RankReport, frames: &[Region]) {
    let n = r.grasps.len();
    for (k, winner) in expected_winners(r).into_iter().enumerate() {
        let area = frames[k].inside();
        let red = fig.regions(WINNER, area);
        let winner = winner.unwrap();
        assert_eq!(red.len(), 1, "panel {k}: red regions {red:?}");
        let bar = red[0];
        assert!(
            bar.pixels as u32 == bar.width() * bar.height(),
            "panel {k}: not a bar"
        );
        let centre = 0.5 * f64::from(bar.x0 + bar.x1 + 1);
        assert_eq!(Figure::index_at(area, centre, n), winner, "panel {k}");
        let (c0, c1) = Figure::column(area, winner, n);
        assert!(
            bar.x0 >= c0 && bar.x1 <= c1,
            "panel {k}: {bar:?} outside {c0}..{c1}"
        );
        let neutral = fig.regions(OTHER, area);
        assert_eq!(neutral.len(), r.feasible_count() - 1, "panel {k}");
        for b in &neutral {
            let i = Figure::index_at(area, 0.5 * f64::from(b.x0 + b.x1 + 1), n);
            assert!(r.grasps[i].feasible && i != winner, "panel {k}: bar at {i}");
        }
    }
}

/// No two text boxes overlap, and all are on the canvas.
fn check_texts_apart(fig: &Figure) {
    for (s, b) in &fig.texts {
        assert!(b[2] > b[0] && b[3] > b[1], "'{s}' was not laid out: {b:?}");
        assert!(
            b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= fig.w as f32 && b[3] <= fig.h as f32,
            "'{s}' {b:?} leaves the {}x{} canvas",
            fig.w,
            fig.h
        );
    }
    for (i, (s, a)) in fig.texts.iter().enumerate() {
        for (t, b) in &fig.texts[i + 1..] {
            let ox = a[2].min(b[2]) - a[0].max(b[0]);
            let oy = a[3].min(b[3]) - a[1].max(b[1]);
            assert!(ox <= 0.01 || oy <= 0.01, "'{s}' {a:?} overlaps '{t}' {b:?}");
        }
    }
}

fn titles(fig: &Figure) -> Vec<String> {
    let mut t: Vec<&(String, [f32; 4])> = fig
        .texts
        .iter()
        .filter(|(s, _)| {
            s.starts_with("J_") && s.contains("z-score")
                || s.starts_with("S: ")
                || s.starts_with("Pareto: ")
        })
        .collect();
    t.sort_by(|a, b| a.1[1].total_cmp(&b.1[1]));
    t.into_iter().map(|(s, _)| s.clone()).collect()
}

#[test]
fn scene_a_has_six_panels_with_the_winners_in_red() {
    let r = scene_a();
    assert_eq!(r.grasps.len(), 25);
    let svg = scores_svg(
        r,
        &PlotOptions {
            pareto: Some((Objective::Collision, Objective::Torque)),
        },
    )
    .unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let n_text = svg.matches("<text").count();
    let family = format!("font-family=\"{SVG_FONT_FAMILY}\"");
    assert_eq!(
        svg.matches(&family).count(),
        n_text,
        "every text in the bundled font"
    );
    let fig = render(&svg);
    dump("plot-scene-a", &svg, &fig);
    assert_eq!(fig.texts.len(), n_text, "every text rendered");

    let frames = fig.frames();
    assert_eq!(frames.len(), 6, "{frames:?}");
    let t = titles(&fig);
    assert_eq!(t.len(), 6, "{t:?}");
    for (k, o) in Objective::ALL.iter().enumerate() {
        assert!(
            t[k].starts_with(&format!("J_{} {}", o.symbol(), o.name())),
            "{t:?}"
        );
        assert!(t[k].contains(&format!("w_{} = 1", o.symbol())), "{}", t[k]);
    }
    assert!(
        t[4].contains("w_C = 1, w_T = 1, w_S = 1, w_M = 1"),
        "{}",
        t[4]
    );
    assert!(
        t[5].contains("J_C collision") && t[5].contains("J_T torque"),
        "{}",
        t[5]
    );
    check_bars(&fig, r, &frames);

    // All 25 labels in each of the five bar panels; none overlaps any other text.
    for g in &r.grasps {
        let count = fig.texts.iter().filter(|(s, _)| *s == g.id).count();
        assert_eq!(count, 5, "label {}", g.id);
    }
    check_texts_apart(&fig);

    // The scatter: the best point in red, the front in blue, the best labelled.
    let area = frames[5].inside();
    assert_eq!(fig.regions(WINNER, area).len(), 1);
    if r.grasps.iter().any(|g| g.pareto && Some(g.index) != r.best) {
        assert!(!fig.regions(PARETO, area).is_empty());
    }
    let best = &r.grasps[r.best.unwrap()].id;
    assert!(fig.texts.iter().any(|(s, _)| *s == format!("best: {best}")));
    // Without the option, no scatter.
    let fig = render(&scores_svg(r, &PlotOptions::default()).unwrap());
    assert_eq!(fig.frames().len(), 5);
}

#[test]
fn infeasible_grasps_are_grey_placeholders_with_their_code() {
    let r = mug();
    let infeasible: Vec<usize> = r
        .grasps
        .iter()
        .filter(|g| !g.feasible)
        .map(|g| g.index)
        .collect();
    assert!(!infeasible.is_empty() && infeasible.len() < r.grasps.len());
    let svg = scores_svg(r, &PlotOptions::default()).unwrap();
    let fig = render(&svg);
    dump("plot-mug", &svg, &fig);
    let frames = fig.frames();
    assert_eq!(frames.len(), 5);
    let n = r.grasps.len();
    for (k, f) in frames.iter().enumerate() {
        let area = f.inside();
        for g in &r.grasps {
            let col = Figure::column(area, g.index, n);
            let grey = fig.has(INFEASIBLE, area, col);
            let band = fig.has(INFEASIBLE_BAND, area, col);
            assert_eq!(grey, !g.feasible, "panel {k}, grasp {}", g.index);
            assert_eq!(band, !g.feasible, "panel {k}, grasp {}", g.index);
        }
    }
    check_bars(&fig, r, &frames);
    // Each infeasible grasp's reason code is written in its column (five panels), and
    // its tooltip names the code.
    for &i in &infeasible {
        let code = r.grasps[i].reason.as_ref().unwrap().code.as_str();
        let area = frames[0].inside();
        let (c0, c1) = Figure::column(area, i, n);
        let written = fig.texts.iter().any(|(s, b)| {
            s == code
                && b[0] >= c0 as f32 - 1.0
                && b[2] <= c1 as f32 + 2.0
                && b[1] >= area.y0 as f32
        });
        assert!(written, "no '{code}' in column {i}");
        assert!(svg.contains(&format!(
            "{} (index {i}): infeasible, {code}",
            r.grasps[i].id
        )));
    }
    check_texts_apart(&fig);
}

/// `r` with every grasp infeasible (IK failed).
fn none_feasible(r: &RankReport) -> RankReport {
    let mut r = r.clone();
    for g in &mut r.grasps {
        g.feasible = false;
        g.reason = Some(Reason::new(ReasonCode::IkFailed, "no IK", Some(0)));
        (g.costs, g.zscores, g.score, g.rank, g.pareto) = (None, None, None, None, false);
    }
    r.best = None;
    r.winners = Default::default();
    r
}

#[test]
fn a_ranking_without_feasible_grasps_still_gives_a_figure() {
    let r = none_feasible(scene_a());
    let opts = PlotOptions {
        pareto: Some((Objective::Safety, Objective::Manipulability)),
    };
    let svg = scores_svg(&r, &opts).unwrap();
    let fig = render(&svg);
    let frames = fig.frames();
    assert_eq!(frames.len(), 6);
    for f in &frames[..5] {
        let area = f.inside();
        assert!(fig.regions(WINNER, area).is_empty());
        assert!(fig.regions(OTHER, area).is_empty());
        for i in 0..r.grasps.len() {
            assert!(fig.has(INFEASIBLE, area, Figure::column(area, i, r.grasps.len())));
        }
    }
    let says = fig
        .texts
        .iter()
        .filter(|(s, _)| s.contains("no feasible grasp"))
        .count();
    assert!(says >= 6, "{says}");
    check_texts_apart(&fig);
    // And no grasps at all: still a figure.
    let mut empty = r.clone();
    empty.grasps.clear();
    let fig = render(&scores_svg(&empty, &opts).unwrap());
    assert_eq!(fig.frames().len(), 6);
    check_texts_apart(&fig);
}

/// 200 grasps made from scene (a)'s 25: ids `<id>-<k>`, the z-scores shifted a little,
/// every 7th infeasible, chosen winners.
fn two_hundred() -> RankReport {
    let base = scene_a();
    let mut r = base.clone();
    r.grasps.clear();
    for i in 0..200 {
        let mut g = base.grasps[i % base.grasps.len()].clone();
        g.index = i;
        g.id = format!("{}-{}", g.id, i / base.grasps.len());
        if i % 7 == 0 {
            g.feasible = false;
            g.reason = Some(Reason::new(
                ReasonCode::Collision,
                "touches the wall",
                Some(3),
            ));
            (g.costs, g.zscores, g.score, g.rank, g.pareto) = (None, None, None, None, false);
        } else if let (Some(z), Some(s)) = (&mut g.zscores, &mut g.score) {
            let d = 0.01 * (i as f64 / 10.0).sin();
            *z = z.map(|v| v + d);
            *s += d;
        }
        r.grasps.push(g);
    }
    // The winners as the ranking would find them among these grasps.
    let argmin = |f: &dyn Fn(&pgsel_core::grasp::GraspReport) -> Option<f64>| {
        r.grasps
            .iter()
            .filter_map(|g| f(g).map(|v| (g.index, v)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    };
    for o in Objective::ALL {
        r.winners[o] = argmin(&|g| g.zscores.map(|z| z[o]));
    }
    r.best = argmin(&|g| g.score);
    r
}

#[test]
fn two_hundred_grasps_thin_their_labels_so_that_none_overlap() {
    let r = two_hundred();
    let opts = PlotOptions {
        pareto: Some((Objective::Torque, Objective::Safety)),
    };
    let svg = scores_svg(&r, &opts).unwrap();
    let fig = render(&svg);
    dump("plot-200", &svg, &fig);
    let frames = fig.frames();
    assert_eq!(frames.len(), 6);
    assert!(fig.w <= 2400, "width {}", fig.w);
    let small = render(&scores_svg(scene_a(), &opts).unwrap());
    assert!(fig.w > small.w, "the figure widens with the grasps");
    check_bars(&fig, &r, &frames);
    check_texts_apart(&fig);
    // Labels thinned to every k-th, the same in each panel, in index order.
    let labelled: Vec<usize> = r
        .grasps
        .iter()
        .filter(|g| fig.texts.iter().any(|(s, _)| *s == g.id))
        .map(|g| g.index)
        .collect();
    assert!(
        labelled.len() > 40 && labelled.len() < 200,
        "{}",
        labelled.len()
    );
    let k = labelled[1] - labelled[0];
    assert!(
        labelled.iter().enumerate().all(|(j, i)| *i == j * k),
        "{labelled:?}"
    );
    for i in &labelled {
        let boxes: Vec<&[f32; 4]> = fig
            .texts
            .iter()
            .filter(|(s, _)| *s == r.grasps[*i].id)
            .map(|(_, b)| b)
            .collect();
        assert_eq!(boxes.len(), 5);
        // Under its own column.
        let area = frames[0].inside();
        let centre = 0.5 * f64::from(boxes[0][0] + boxes[0][2]);
        assert_eq!(Figure::index_at(area, centre, r.grasps.len()), *i);
    }
}
