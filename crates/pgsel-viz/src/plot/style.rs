//! The charts' colours, the bundled font, the error type and the small text helpers
//! shared by the panels (re-exported by [`super`]).
use pgsel_core::grasp::Objective;
use plotters::style::RGBColor;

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

/// `J_C collision`: the paper's symbol and the name of an objective.
pub(crate) fn objective_label(o: Objective) -> String {
    format!("J_{} {}", o.symbol(), o.name())
}

/// A weight as written in titles: `1`, `0.5`, `2.5e-3`.
pub(crate) fn fmt_weight(w: f64) -> String {
    if w == 0.0 || (1e-3..1e4).contains(&w.abs()) {
        let s = format!("{w:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{w:.2e}")
    }
}
