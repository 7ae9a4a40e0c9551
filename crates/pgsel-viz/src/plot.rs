//! The paper's bar charts (Figs. 3 and 4) as one SVG document: the standard scores
//! (z-scores) of every grasp, one panel per objective, then the weighted score, and
//! optionally a Pareto scatter of two raw objectives ([`scores_svg`]).
//!
//! Layout, top to bottom: a title and a legend ([`WINNER`], [`OTHER`], [`INFEASIBLE`]);
//! one panel per objective in [`Objective::ALL`] order with that objective's z-scores;
//! a panel with the weighted score `S = Σ_i w_i z_i`; and, with
//! [`PlotOptions::pareto`], a scatter of two raw costs. Grasps stand in input order
//! (`index`), as in the paper. In every bar panel the plot area, framed by a 1 px
//! [`FRAME`] line just outside it, spans the grasp indices `-0.5 ..= n - 0.5` exactly:
//! grasp `i`'s column is the `i`-th of `n` equal columns. The winner of the panel
//! (`report.winners`, the smallest raw cost; `report.best` for the score) is the one
//! [`WINNER`] bar; infeasible grasps get a [`INFEASIBLE_BAND`] column with a
//! [`INFEASIBLE`] placeholder at 0 and their reason code. Every column carries an SVG
//! `<title>` (a tooltip in a browser) with the grasp's id and value or reason.
//!
//! Text is laid out with the metrics of the bundled font ([`font_bytes`], measured with
//! ab_glyph) and written with `font-family` [`SVG_FONT_FAMILY`]; grasp labels are thinned
//! to every `k`-th so that no two overlap, and rotated when they do not fit side by side.
//! The figure widens with the grasp count up to a cap.
use pgsel_core::grasp::{Objective, RankReport};
use plotters::style::RGBColor;

mod axes;
mod bars;
mod canvas;
mod pareto;
mod text;

/// The bar (or point) of a winner: the panel's objective winner, or the best grasp in the
/// score panel. Red, as in the paper.
pub const WINNER: RGBColor = RGBColor(214, 39, 40);
/// The bars of the other feasible grasps (a neutral slate blue).
pub const OTHER: RGBColor = RGBColor(133, 153, 179);
/// The placeholder at 0 of an infeasible grasp, and its reason code (grey).
pub const INFEASIBLE: RGBColor = RGBColor(150, 150, 150);
/// The light background band of an infeasible grasp's column.
pub const INFEASIBLE_BAND: RGBColor = RGBColor(238, 238, 238);
/// Members of the four-objective Pareto front in the scatter panel (blue).
pub const PARETO: RGBColor = RGBColor(31, 119, 180);
/// The 1 px frame around every plot area.
pub const FRAME: RGBColor = RGBColor(80, 80, 80);
/// The line at 0 in the bar panels.
pub const ZERO_LINE: RGBColor = RGBColor(60, 60, 60);
/// The light horizontal grid lines at the ticks.
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Titles, labels and ticks.
pub const TEXT: RGBColor = RGBColor(33, 33, 33);

/// The family name of the bundled font ([`font_bytes`]), as its `name` table gives it:
/// what an HTML page declares in `@font-face` to show the charts with the same font.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The `font-family` every `<text>` of the charts carries: [`FONT_FAMILY`] with the
/// generic `sans-serif` as fallback. It is also the name the font is registered under
/// with plotters.
pub const SVG_FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

/// The bundled font: DejaVu Sans (regular), a TrueType file from the `dejavu` crate
/// (Bitstream Vera licence with the DejaVu changes in the public domain; the licence
/// ships in that crate). The charts are measured with it.
pub fn font_bytes() -> &'static [u8] {
    dejavu::sans::regular()
}

/// What [`scores_svg`] draws beyond the bar panels.
#[derive(Clone, Debug, Default)]
pub struct PlotOptions {
    /// Add a last panel: a scatter of these two raw objectives `(x, y)` of the feasible
    /// grasps, with the Pareto front (over all four objectives) marked and the best grasp
    /// labelled. See [`parse_objective_pair`].
    pub pareto: Option<(Objective, Objective)>,
}

/// Why a chart could not be made, or an option could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A word that names no objective.
    #[error("unknown objective '{word}' (valid: {valid})")]
    UnknownObjective {
        /// The word as given.
        word: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// The pair is not two comma-separated words.
    #[error("expected two objectives separated by a comma (e.g. 'collision,torque'), got '{0}'")]
    PairSyntax(String),
    /// The same objective twice.
    #[error("the two objectives must differ, got '{0}' twice")]
    SameObjective(Objective),
    /// The bundled font could not be read (a broken build).
    #[error("the bundled font could not be loaded: {0}")]
    Font(String),
    /// plotters failed to draw.
    #[error("drawing the chart failed: {0}")]
    Draw(String),
}

/// Reads an objective pair such as `collision,torque` (names as [`Objective::name`],
/// spaces around the words allowed) for [`PlotOptions::pareto`].
///
/// ```
/// use pgsel_core::grasp::Objective;
/// use pgsel_viz::plot::parse_objective_pair;
/// assert_eq!(
///     parse_objective_pair("collision,torque").unwrap(),
///     (Objective::Collision, Objective::Torque)
/// );
/// assert!(parse_objective_pair("torque,torque").is_err());
/// ```
///
/// # Errors
/// [`PlotError::PairSyntax`] unless there are exactly two words,
/// [`PlotError::UnknownObjective`] naming the first bad word and the valid names,
/// [`PlotError::SameObjective`] for the same objective twice.
pub fn parse_objective_pair(s: &str) -> Result<(Objective, Objective), PlotError> {
    let words: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b] = words.as_slice() else {
        return Err(PlotError::PairSyntax(s.to_string()));
    };
    if a.is_empty() || b.is_empty() {
        return Err(PlotError::PairSyntax(s.to_string()));
    }
    let one = |w: &str| {
        Objective::from_name(w).ok_or_else(|| PlotError::UnknownObjective {
            word: w.to_string(),
            valid: Objective::ALL.map(Objective::name).join(", "),
        })
    };
    let (x, y) = (one(a)?, one(b)?);
    if x == y {
        return Err(PlotError::SameObjective(x));
    }
    Ok((x, y))
}

/// The standard-score bar charts of a ranking as a complete SVG document (see the
/// [module documentation](self) for the layout). A ranking without feasible grasps (or
/// without grasps) still gives a figure, which says so and shows the infeasible grasps
/// greyed with their reason codes.
///
/// # Errors
/// [`PlotError::Font`] if the bundled font cannot be read, [`PlotError::Draw`] if
/// plotters fails.
pub fn scores_svg(report: &RankReport, options: &PlotOptions) -> Result<String, PlotError> {
    let m = text::metrics()?;
    let layout = bars::Layout::new(report, m);
    let pareto_h = options.pareto.map_or(0, |_| pareto::height(m));
    let width = layout.width;
    let height = layout.height() + pareto_h;
    let mut svg = String::new();
    let tooltips = {
        let mut c = canvas::Canvas::new(&mut svg, (width, height), m)?;
        let mut y = bars::header(&mut c, report, &layout)?;
        for panel in bars::Panel::all() {
            y = bars::panel(&mut c, report, &layout, panel, y)?;
        }
        if let Some(pair) = options.pareto {
            pareto::panel(&mut c, report, pair, layout.plot_x0, width, y)?;
        }
        c.finish()?
    };
    Ok(canvas::with_tooltips(svg, &tooltips))
}

/// `J_C collision`: the paper's symbol and the name of an objective.
fn objective_label(o: Objective) -> String {
    format!("J_{} {}", o.symbol(), o.name())
}

/// A weight as written in titles: `1`, `0.5`, `2.5e-3`.
fn fmt_weight(w: f64) -> String {
    if w == 0.0 || (1e-3..1e4).contains(&w.abs()) {
        let s = format!("{w:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{w:.2e}")
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn parse_objective_pair_reads_names_and_rejects_bad_ones() {
        assert_eq!(
            parse_objective_pair(" safety , manipulability").unwrap(),
            (Objective::Safety, Objective::Manipulability)
        );
        let e = parse_objective_pair("collision,torqe").unwrap_err();
        assert!(matches!(&e, PlotError::UnknownObjective { word, .. } if word == "torqe"));
        let msg = e.to_string();
        assert!(msg.contains("'torqe'"), "{msg}");
        for o in Objective::ALL {
            assert!(msg.contains(o.name()), "{msg} lacks {o}");
        }
        let e = parse_objective_pair("Collision,torque").unwrap_err();
        assert!(e.to_string().contains("'Collision'"), "{e}");
        let e = parse_objective_pair("torque,torque").unwrap_err();
        assert!(matches!(e, PlotError::SameObjective(Objective::Torque)));
        assert!(e.to_string().contains("'torque' twice"), "{e}");
        for bad in [
            "",
            "collision",
            "collision,",
            ",torque",
            "collision,torque,safety",
        ] {
            let e = parse_objective_pair(bad).unwrap_err();
            assert!(matches!(e, PlotError::PairSyntax(_)), "{bad:?}: {e}");
        }
    }

    #[test]
    fn weights_are_short() {
        assert_eq!(fmt_weight(1.0), "1");
        assert_eq!(fmt_weight(0.25), "0.25");
        assert_eq!(fmt_weight(0.0), "0");
        assert_eq!(fmt_weight(2.5e-5), "2.50e-5");
    }

    #[test]
    fn the_font_is_registered_and_measured() {
        let m = text::metrics().unwrap();
        assert!(m.width("grasp", 12.0) > 20.0);
        assert!(m.width("WWW", 12.0) > m.width("iii", 12.0));
        let s = m.fit("a-very-long-grasp-identifier", 11.0, 60.0);
        assert!(m.width(&s, 11.0) <= 60.0, "{s}");
        assert!(s.ends_with('…'), "{s}");
        let s = m.fit_tail("mug_line_obstacle_gpd-41", 11.0, 60.0);
        assert!(m.width(&s, 11.0) <= 60.0, "{s}");
        assert!(s.starts_with('…') && s.ends_with("gpd-41"), "{s}");
    }
}
