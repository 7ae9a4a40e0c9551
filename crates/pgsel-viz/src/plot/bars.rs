//! The header (title, legend) and the bar panels: one per objective, then the score.
use pgsel_core::grasp::{GraspReport, Objective, RankReport};
use plotters::style::RGBColor;

use super::axes::{fmt_tick, Scale};
use super::canvas::{Anchor, Canvas};
use super::style::{
    fmt_weight, objective_label, PlotError, GRID, INFEASIBLE, INFEASIBLE_BAND, OTHER, TEXT, WINNER,
    ZERO_LINE,
};
use super::text::Metrics;

/// Font sizes (CSS px).
pub(crate) const FONT_TITLE: f64 = 14.0;
pub(crate) const FONT_BODY: f64 = 12.0;
pub(crate) const FONT_TICK: f64 = 11.0;
const FONT_LABEL: f64 = 11.0;
const FONT_CODE: f64 = 10.0;

/// Left margin: the y axis' description and tick labels.
pub(crate) const MARGIN_L: i32 = 84;
/// Right margin.
pub(crate) const MARGIN_R: i32 = 24;
/// Where the centre of a rotated y-axis description stands.
pub(crate) const Y_DESC_X: i32 = 16;
/// The room for a panel's title above its plot.
pub(crate) const TITLE_H: i32 = 28;
/// The gap below a panel.
pub(crate) const PANEL_GAP: i32 = 18;
const HEADER_H: i32 = 66;
const PLOT_H: i32 = 170;
/// The plot width per grasp that shows every label; the plot widens with the grasp count
/// between `MIN_PLOT_W` and `MAX_PLOT_W`, then the labels thin out.
const PITCH: f64 = 18.0;
const MIN_PLOT_W: i32 = 760;
const MAX_PLOT_W: i32 = 2200;
/// Labels longer than this are shortened with `…` at their start.
const LABEL_MAX_W: f64 = 150.0;
/// The least free space between two labels.
const LABEL_GAP: f64 = 3.0;
/// The share of a column a bar fills.
const BAR_FILL: f64 = 0.8;

/// The grasp labels under the bars.
#[derive(Debug)]
struct Labels {
    /// The text of each grasp's label (its id, shortened to [`LABEL_MAX_W`]).
    texts: Vec<String>,
    /// Reading bottom to top, hanging from the axis.
    rotated: bool,
    /// Every `every`-th grasp is labelled (indices 0, k, 2k, ...).
    every: usize,
    /// The height of the label area below a plot.
    area: i32,
}

/// The horizontal layout shared by all bar panels.
#[derive(Debug)]
pub(crate) struct Layout {
    /// The figure's width.
    pub(crate) width: u32,
    /// The plot areas' left edge.
    pub(crate) plot_x0: i32,
    plot_w: i32,
    /// The width of a grasp's column.
    pitch: f64,
    labels: Labels,
    /// Reason codes fit in an infeasible grasp's column.
    show_codes: bool,
}

impl Layout {
    /// The layout for `report`'s grasps.
    pub(crate) fn new(report: &RankReport, m: &Metrics) -> Self {
        let n = report.grasps.len();
        let plot_w = ((n as f64 * PITCH).ceil() as i32).clamp(MIN_PLOT_W, MAX_PLOT_W);
        let pitch = f64::from(plot_w) / n.max(1) as f64;
        let texts: Vec<String> = report
            .grasps
            .iter()
            .map(|g| m.fit_tail(&g.id, FONT_LABEL, LABEL_MAX_W))
            .collect();
        let widest = texts
            .iter()
            .map(|t| m.width(t, FONT_LABEL))
            .fold(0.0, f64::max);
        let line = m.line_height(FONT_LABEL);
        let labels = if widest + 2.0 * LABEL_GAP <= pitch {
            Labels {
                texts,
                rotated: false,
                every: 1,
                area: (line + 12.0).ceil() as i32,
            }
        } else {
            Labels {
                texts,
                rotated: true,
                every: (((line + LABEL_GAP) / pitch).ceil() as usize).max(1),
                area: (widest + 14.0).ceil() as i32,
            }
        };
        Self {
            width: (MARGIN_L + plot_w + MARGIN_R) as u32,
            plot_x0: MARGIN_L,
            plot_w,
            pitch,
            labels,
            show_codes: m.line_height(FONT_CODE) + 2.0 <= pitch,
        }
    }

    /// The height of the header and the bar panels.
    pub(crate) fn height(&self) -> u32 {
        let panel = TITLE_H + PLOT_H + self.labels.area + PANEL_GAP;
        (HEADER_H + panel * Panel::all().len() as i32) as u32
    }

    /// The pixel columns `x0..x1` of grasp `i`'s column and of its bar, and its centre.
    fn column(&self, i: usize) -> ((i32, i32), (i32, i32), f64) {
        let x = |f: f64| f64::from(self.plot_x0) + f * self.pitch;
        let i = i as f64;
        let centre = x(i + 0.5);
        let half = 0.5 * BAR_FILL * self.pitch;
        let (b0, mut b1) = (
            (centre - half).round() as i32,
            (centre + half).round() as i32,
        );
        if b1 <= b0 {
            b1 = b0 + 1;
        }
        let col = (x(i).round() as i32, x(i + 1.0).round() as i32);
        (col, (b0, b1), centre)
    }
}

/// One bar panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Panel {
    /// The z-scores of one objective.
    Objective(Objective),
    /// The weighted score.
    Score,
}

impl Panel {
    /// The bar panels, top to bottom.
    pub(crate) fn all() -> Vec<Panel> {
        let mut v: Vec<Panel> = Objective::ALL.map(Panel::Objective).to_vec();
        v.push(Panel::Score);
        v
    }

    /// The value drawn for a grasp (`None` when infeasible or not finite).
    fn value(self, g: &GraspReport) -> Option<f64> {
        let v = match self {
            Panel::Objective(o) => g.zscores.map(|z| z[o]),
            Panel::Score => g.score,
        };
        v.filter(|v| v.is_finite())
    }

    /// The grasp drawn in [`WINNER`].
    fn winner(self, r: &RankReport) -> Option<usize> {
        match self {
            Panel::Objective(o) => r.winners[o],
            Panel::Score => r.best,
        }
    }
}

fn weights_text(r: &RankReport) -> String {
    r.weights
        .iter()
        .map(|(o, w)| format!("w_{} = {}", o.symbol(), fmt_weight(*w)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The title and legend; returns where the first panel starts.
pub(crate) fn header(c: &mut Canvas, r: &RankReport, l: &Layout) -> Result<i32, PlotError> {
    let best = match r.best {
        Some(b) => format!("best: {} (index {b})", r.grasps[b].id),
        None if r.grasps.is_empty() => "no grasps".to_string(),
        None => "no feasible grasp".to_string(),
    };
    let title = format!(
        "Standard scores per grasp, lower is better: {} grasps, {} feasible; {best}",
        r.grasps.len(),
        r.feasible_count()
    );
    let max_w = f64::from(l.width as i32 - l.plot_x0 - MARGIN_R);
    let title = c.m.fit(&title, FONT_TITLE, max_w);
    c.text(
        &title,
        (l.plot_x0, 20),
        FONT_TITLE,
        TEXT,
        Anchor::Left,
        false,
    )?;
    legend(
        c,
        (l.plot_x0, 46),
        l.width as i32 - MARGIN_R,
        &[
            (Swatch::Bar(WINNER), "winner: lowest cost, best score"),
            (Swatch::Bar(OTHER), "other feasible grasp"),
            (Swatch::Bar(INFEASIBLE), "infeasible, with its reason code"),
        ],
    )?;
    Ok(HEADER_H)
}

/// The mark of a legend entry.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Swatch {
    /// A filled square, as a bar.
    Bar(RGBColor),
    /// A filled dot of that radius.
    Dot(RGBColor, i32),
    /// A ring.
    Ring(RGBColor),
}

/// A row of swatches with their text from `(x, y)` (vertical centre) to at most `x_max`:
/// the gaps narrow, then the texts shorten, when the row does not fit.
pub(crate) fn legend(
    c: &mut Canvas,
    (x, y): (i32, i32),
    x_max: i32,
    entries: &[(Swatch, &str)],
) -> Result<(), PlotError> {
    const MARK: i32 = 18;
    let widths: Vec<f64> = entries
        .iter()
        .map(|(_, t)| c.m.width(t, FONT_BODY))
        .collect();
    let avail = f64::from(x_max - x);
    let n = entries.len() as f64;
    let total = |gap: f64| widths.iter().sum::<f64>() + n * f64::from(MARK) + (n - 1.0) * gap;
    let gap = if total(28.0) <= avail { 28.0 } else { 12.0 };
    let share = (avail - (n - 1.0) * gap) / n - f64::from(MARK);
    let fits = total(gap) <= avail;
    let mut x = x;
    for ((swatch, what), w) in entries.iter().zip(widths) {
        match *swatch {
            Swatch::Bar(color) => c.rect((x, y - 6), (x + 12, y + 6), color)?,
            Swatch::Dot(color, r) => c.circle((x + 6, y), r, color, true)?,
            Swatch::Ring(color) => c.circle((x + 6, y), 4, color, false)?,
        }
        let text = if fits {
            what.to_string()
        } else {
            c.m.fit(what, FONT_BODY, share)
        };
        c.text(&text, (x + MARK, y), FONT_BODY, TEXT, Anchor::Left, false)?;
        let w = if fits { w } else { c.m.width(&text, FONT_BODY) };
        x += MARK + w.ceil() as i32 + gap as i32;
    }
    Ok(())
}

/// The title of a panel.
fn title(r: &RankReport, panel: Panel) -> String {
    let winner = |w: Option<usize>| match w {
        Some(i) => format!("; winner {}", r.grasps[i].id),
        None if r.grasps.is_empty() => "; no grasps".to_string(),
        None => "; no feasible grasp".to_string(),
    };
    match panel {
        Panel::Objective(o) => format!(
            "{}: z-score (weight w_{} = {}){}",
            objective_label(o),
            o.symbol(),
            fmt_weight(r.weights[o]),
            winner(r.winners[o])
        ),
        Panel::Score => format!(
            "S: weighted score Σ w·z ({}){}",
            weights_text(r),
            match r.best {
                Some(b) => format!("; best {}", r.grasps[b].id),
                None => winner(None),
            }
        ),
    }
}

/// The tooltip of grasp `g` in `panel`.
fn tooltip(g: &GraspReport, panel: Panel) -> String {
    let head = format!("{} (index {})", g.id, g.index);
    if let Some(reason) = &g.reason {
        return format!(
            "{head}: infeasible, {}: {}",
            reason.code.as_str(),
            reason.message
        );
    }
    match (panel, panel.value(g)) {
        (Panel::Objective(o), Some(z)) => {
            let cost = g.costs.map_or(String::new(), |c| {
                format!(", J_{} = {:.4e}", o.symbol(), c[o])
            });
            format!("{head}: z_{} = {z:+.3}{cost}", o.symbol())
        }
        (Panel::Score, Some(s)) => {
            let rank = g.rank.map_or(String::new(), |k| format!(", rank {k}"));
            format!("{head}: S = {s:+.3}{rank}")
        }
        (_, None) => format!("{head}: no value"),
    }
}

/// Draws `panel` from `top`; returns where the next panel starts.
pub(crate) fn panel(
    c: &mut Canvas,
    r: &RankReport,
    l: &Layout,
    panel: Panel,
    top: i32,
) -> Result<i32, PlotError> {
    let (px0, px1) = (l.plot_x0, l.plot_x0 + l.plot_w);
    let (py0, py1) = (top + TITLE_H, top + TITLE_H + PLOT_H);
    let max_w = f64::from(l.width as i32 - px0 - MARGIN_R);
    let t = c.m.fit(&title(r, panel), FONT_TITLE, max_w);
    c.text(
        &t,
        (px0, top + TITLE_H / 2),
        FONT_TITLE,
        TEXT,
        Anchor::Left,
        false,
    )?;

    let values: Vec<Option<f64>> = r.grasps.iter().map(|g| panel.value(g)).collect();
    let s = Scale::fit(
        values.iter().flatten().copied(),
        true,
        0.08,
        (f64::from(py1), f64::from(py0)),
    );
    y_grid(c, &s, px0, px1)?;
    let desc = match panel {
        Panel::Objective(_) => "z-score",
        Panel::Score => "score S",
    };
    c.text(
        desc,
        (Y_DESC_X, (py0 + py1) / 2),
        FONT_BODY,
        TEXT,
        Anchor::Middle,
        true,
    )?;

    let zero = s.pxi(0.0);
    for g in r.grasps.iter().filter(|g| !g.feasible) {
        let (col, _, _) = l.column(g.index);
        c.rect((col.0, py0), (col.1, py1), INFEASIBLE_BAND)?;
    }
    c.rect((px0, zero), (px1, zero + 1), ZERO_LINE)?;
    let winner = panel.winner(r);
    for (i, g) in r.grasps.iter().enumerate() {
        let (_, (b0, b1), centre) = l.column(i);
        match values[i] {
            Some(v) => {
                let color = if winner == Some(i) { WINNER } else { OTHER };
                let mut y = s.pxi(v);
                // A bar is at least 2 px tall, so that a z-score of 0 still shows.
                if (y - zero).abs() < 2 {
                    y = if v < 0.0 { zero + 2 } else { zero - 2 };
                }
                if y < zero {
                    c.rect((b0, y), (b1, zero), color)?;
                } else {
                    c.rect((b0, zero + 1), (b1, y + 1), color)?;
                }
            }
            None if !g.feasible => {
                c.rect((b0, zero - 3), (b1, zero + 4), INFEASIBLE)?;
                if l.show_codes {
                    code(c, g, centre.round() as i32, (py0, zero, py1))?;
                }
            }
            None => {}
        }
    }
    c.frame((px0, py0), (px1, py1))?;
    x_labels(c, r, l, py1)?;
    for (i, g) in r.grasps.iter().enumerate() {
        let (col, _, _) = l.column(i);
        c.tooltip((col.0, py0), (col.1, py1), &tooltip(g, panel));
    }
    Ok(py1 + l.labels.area + PANEL_GAP)
}

/// The reason code of an infeasible grasp, rotated in its column on the side of the
/// zero line with more room.
fn code(
    c: &mut Canvas,
    g: &GraspReport,
    x: i32,
    (py0, zero, py1): (i32, i32, i32),
) -> Result<(), PlotError> {
    let Some(reason) = &g.reason else {
        return Ok(());
    };
    let (above, below) = (zero - 6 - (py0 + 4), (py1 - 4) - (zero + 7));
    let room = f64::from(above.max(below));
    let text = c.m.fit(reason.code.as_str(), FONT_CODE, room);
    if text.chars().count() < 3 {
        return Ok(());
    }
    if above >= below {
        c.text(
            &text,
            (x, zero - 6),
            FONT_CODE,
            INFEASIBLE,
            Anchor::Left,
            true,
        )
    } else {
        c.text(
            &text,
            (x, zero + 7),
            FONT_CODE,
            INFEASIBLE,
            Anchor::Right,
            true,
        )
    }
}

/// The grasp labels under a plot ending at `py1`: every `every`-th grasp, infeasible ones
/// in grey.
fn x_labels(c: &mut Canvas, r: &RankReport, l: &Layout, py1: i32) -> Result<(), PlotError> {
    for (i, g) in r.grasps.iter().enumerate().step_by(l.labels.every) {
        let (_, _, centre) = l.column(i);
        let x = centre.round() as i32;
        let color = if g.feasible { TEXT } else { INFEASIBLE };
        let text = &l.labels.texts[i];
        if l.labels.rotated {
            c.text(text, (x, py1 + 6), FONT_LABEL, color, Anchor::Right, true)?;
        } else {
            // The line box reaches 0.68 em above a vertically centred anchor.
            let y = py1 + 5 + (0.7 * FONT_LABEL).ceil() as i32;
            c.text(text, (x, y), FONT_LABEL, color, Anchor::Middle, false)?;
        }
    }
    Ok(())
}

/// About five round y ticks of `s`: a grid line across `px0..px1` and a label left of
/// the plot area at each.
pub(crate) fn y_grid(c: &mut Canvas, s: &Scale, px0: i32, px1: i32) -> Result<(), PlotError> {
    let (ticks, decimals) = s.ticks(5);
    for v in &ticks {
        let y = s.pxi(*v);
        c.rect((px0, y), (px1, y + 1), GRID)?;
        c.text(
            &fmt_tick(*v, decimals),
            (px0 - 6, y),
            FONT_TICK,
            TEXT,
            Anchor::Right,
            false,
        )?;
    }
    Ok(())
}
