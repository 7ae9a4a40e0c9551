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

mod axes;
mod bars;
mod canvas;
mod pareto;
mod style;
mod text;

pub use style::{
    font_bytes, PlotError, FONT_FAMILY, FRAME, GRID, INFEASIBLE, INFEASIBLE_BAND, OTHER, PARETO,
    SVG_FONT_FAMILY, TEXT, WINNER, ZERO_LINE,
};

/// What [`scores_svg`] draws beyond the bar panels.
#[derive(Clone, Debug, Default)]
pub struct PlotOptions {
    /// Add a last panel: a scatter of these two raw objectives `(x, y)` of the feasible
    /// grasps, with the Pareto front (over all four objectives) marked and the best grasp
    /// labelled. See [`parse_objective_pair`].
    pub pareto: Option<(Objective, Objective)>,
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::style::fmt_weight;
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
