//! The Pareto panel: a scatter of two raw objectives of the feasible grasps, the
//! four-objective front marked, the best grasp labelled.
use pgsel_core::grasp::{Objective, RankReport};

use super::axes::{fmt_tick, Scale};
use super::bars::{
    legend, y_grid, Swatch, FONT_BODY, FONT_TICK, FONT_TITLE, MARGIN_R, PANEL_GAP, TITLE_H,
    Y_DESC_X,
};
use super::canvas::{Anchor, Canvas};
use super::style::{objective_label, PlotError, GRID, OTHER, PARETO, TEXT, WINNER};
use super::text::Metrics;

const LEGEND_H: i32 = 26;
const PLOT_H: i32 = 300;
const MAX_PLOT_W: i32 = 560;

/// The room for the x tick labels and the x description below the plot.
fn below(m: &Metrics) -> i32 {
    (6.0 + 1.5 * m.line_height(FONT_TICK) + 6.0 + 1.5 * m.line_height(FONT_BODY)).ceil() as i32
}

/// The height of the panel.
pub(crate) fn height(m: &Metrics) -> u32 {
    (TITLE_H + LEGEND_H + PLOT_H + below(m) + PANEL_GAP) as u32
}

/// Draws the panel from `top`, its plot starting at `px0` in a figure `width` wide.
pub(crate) fn panel(
    c: &mut Canvas,
    r: &RankReport,
    (ox, oy): (Objective, Objective),
    px0: i32,
    width: u32,
    top: i32,
) -> Result<(), PlotError> {
    let avail = width as i32 - px0 - MARGIN_R;
    let px1 = px0 + avail.min(MAX_PLOT_W);
    let py0 = top + TITLE_H + LEGEND_H;
    let py1 = py0 + PLOT_H;
    let title = format!(
        "Pareto: {} (x) vs {} (y), raw costs of the feasible grasps",
        objective_label(ox),
        objective_label(oy)
    );
    let title = c.m.fit(&title, FONT_TITLE, f64::from(avail));
    c.text(
        &title,
        (px0, top + TITLE_H / 2),
        FONT_TITLE,
        TEXT,
        Anchor::Left,
        false,
    )?;
    legend(
        c,
        (px0, top + TITLE_H + LEGEND_H / 2 - 2),
        width as i32 - MARGIN_R,
        &[
            (Swatch::Dot(PARETO, 5), "Pareto front (all four objectives)"),
            (Swatch::Ring(OTHER), "dominated"),
            (Swatch::Dot(WINNER, 6), "best score"),
        ],
    )?;

    let points: Vec<(usize, f64, f64)> = r
        .grasps
        .iter()
        .filter_map(|g| {
            let c = g.costs.filter(|_| g.feasible)?;
            (c[ox].is_finite() && c[oy].is_finite()).then_some((g.index, c[ox], c[oy]))
        })
        .collect();
    let sx = Scale::fit(
        points.iter().map(|p| p.1),
        false,
        0.06,
        (f64::from(px0), f64::from(px1)),
    );
    let sy = Scale::fit(
        points.iter().map(|p| p.2),
        false,
        0.08,
        (f64::from(py1), f64::from(py0)),
    );

    // y ticks, and x ticks thinned until their labels fit side by side.
    y_grid(c, &sy, px0, px1)?;
    let mut target = 6;
    let (ticks, decimals) = loop {
        let (t, d) = sx.ticks(target);
        let widest = t
            .iter()
            .map(|v| c.m.width(&fmt_tick(*v, d), FONT_TICK))
            .fold(0.0, f64::max);
        let spacing = match t.as_slice() {
            [a, b, ..] => sx.px(*b) - sx.px(*a),
            _ => f64::INFINITY,
        };
        if widest + 8.0 <= spacing || target <= 2 {
            break (t, d);
        }
        target -= 1;
    };
    let tick_y = py1 + 6 + (0.7 * FONT_TICK).ceil() as i32;
    for v in &ticks {
        let x = sx.pxi(*v);
        c.rect((x, py0), (x + 1, py1), GRID)?;
        c.text(
            &fmt_tick(*v, decimals),
            (x, tick_y),
            FONT_TICK,
            TEXT,
            Anchor::Middle,
            false,
        )?;
    }
    let desc_y = tick_y + (0.7 * FONT_TICK + 6.0 + 0.7 * FONT_BODY).ceil() as i32;
    c.text(
        &format!("{} (raw cost)", objective_label(ox)),
        ((px0 + px1) / 2, desc_y),
        FONT_BODY,
        TEXT,
        Anchor::Middle,
        false,
    )?;
    c.text(
        &objective_label(oy),
        (Y_DESC_X, (py0 + py1) / 2),
        FONT_BODY,
        TEXT,
        Anchor::Middle,
        true,
    )?;

    if points.is_empty() {
        let msg = if r.grasps.is_empty() {
            "no grasps"
        } else {
            "no feasible grasp"
        };
        c.text(
            msg,
            ((px0 + px1) / 2, (py0 + py1) / 2),
            FONT_BODY,
            TEXT,
            Anchor::Middle,
            false,
        )?;
    }
    let at = |p: &(usize, f64, f64)| (sx.pxi(p.1), sy.pxi(p.2));
    // Dominated first, then the front, then the best on top.
    for p in points.iter().filter(|p| !r.grasps[p.0].pareto) {
        c.circle(at(p), 4, OTHER, false)?;
    }
    for p in points.iter().filter(|p| r.grasps[p.0].pareto) {
        c.circle(at(p), 5, PARETO, true)?;
    }
    if let Some(p) = points.iter().find(|p| Some(p.0) == r.best) {
        let (x, y) = at(p);
        c.circle((x, y), 7, WINNER, true)?;
        let label = format!("best: {}", r.grasps[p.0].id);
        let w = c.m.width(&label, FONT_BODY);
        if f64::from(x + 12) + w <= f64::from(px1 - 4) {
            c.text(&label, (x + 12, y), FONT_BODY, TEXT, Anchor::Left, false)?;
        } else {
            c.text(&label, (x - 12, y), FONT_BODY, TEXT, Anchor::Right, false)?;
        }
    }
    c.frame((px0, py0), (px1, py1))?;
    for p in &points {
        let g = &r.grasps[p.0];
        let (x, y) = at(p);
        let front = if g.pareto {
            ", on the Pareto front"
        } else {
            ""
        };
        c.tooltip(
            (x - 6, y - 6),
            (x + 6, y + 6),
            &format!(
                "{} (index {}): J_{} = {:.4e}, J_{} = {:.4e}{front}",
                g.id,
                g.index,
                ox.symbol(),
                p.1,
                oy.symbol(),
                p.2
            ),
        );
    }
    Ok(())
}
