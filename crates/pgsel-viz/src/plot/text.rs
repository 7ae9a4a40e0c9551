//! Text metrics of the bundled font (ab_glyph), and its registration with plotters, both
//! done once.
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef};

use super::style::{font_bytes, PlotError, SVG_FONT_FAMILY};

/// Advance widths and line height of the bundled font, in CSS pixels for a font size in
/// CSS pixels (the `font-size` of the SVG).
pub(crate) struct Metrics {
    face: FontRef<'static>,
    units_per_em: f64,
    ascent: f64,
    descent: f64,
}

static METRICS: OnceLock<Result<Metrics, String>> = OnceLock::new();

/// The metrics, after registering the font with plotters under [`SVG_FONT_FAMILY`]
/// (once per process).
pub(crate) fn metrics() -> Result<&'static Metrics, PlotError> {
    METRICS
        .get_or_init(|| {
            plotters::style::register_font(
                SVG_FONT_FAMILY,
                plotters::style::FontStyle::Normal,
                font_bytes(),
            )
            .map_err(|_| "plotters rejected it".to_string())?;
            let face = FontRef::try_from_slice(font_bytes()).map_err(|e| e.to_string())?;
            let units_per_em = f64::from(face.units_per_em().ok_or("no units per em")?);
            Ok(Metrics {
                ascent: f64::from(face.ascent_unscaled()),
                descent: f64::from(face.descent_unscaled()),
                face,
                units_per_em,
            })
        })
        .as_ref()
        .map_err(|e| PlotError::Font(e.clone()))
}

impl Metrics {
    /// The advance width of `s` at font size `px` (kerning included).
    pub(crate) fn width(&self, s: &str, px: f64) -> f64 {
        let mut units = 0.0f64;
        let mut prev = None;
        for c in s.chars() {
            let g = self.face.glyph_id(c);
            units += f64::from(self.face.h_advance_unscaled(g));
            if let Some(p) = prev {
                units += f64::from(self.face.kern_unscaled(p, g));
            }
            prev = Some(g);
        }
        units / self.units_per_em * px
    }

    /// The height of a line box (ascent to descent) at font size `px`: the thickness of a
    /// rotated label.
    pub(crate) fn line_height(&self, px: f64) -> f64 {
        (self.ascent - self.descent) / self.units_per_em * px
    }

    /// `s`, shortened with `…` until it is at most `max_w` wide.
    pub(crate) fn fit(&self, s: &str, px: f64, max_w: f64) -> String {
        if self.width(s, px) <= max_w {
            return s.to_string();
        }
        let chars: Vec<char> = s.chars().collect();
        for n in (0..chars.len()).rev() {
            let t: String = chars[..n].iter().chain(std::iter::once(&'…')).collect();
            if self.width(&t, px) <= max_w {
                return t;
            }
        }
        String::new()
    }

    /// `s`, shortened at its start with `…` until it is at most `max_w` wide: for ids
    /// that share a long prefix (`<file stem>-<row>`), the end tells them apart.
    pub(crate) fn fit_tail(&self, s: &str, px: f64, max_w: f64) -> String {
        if self.width(s, px) <= max_w {
            return s.to_string();
        }
        let chars: Vec<char> = s.chars().collect();
        for n in 1..=chars.len() {
            let t: String = std::iter::once(&'…').chain(chars[n..].iter()).collect();
            if self.width(&t, px) <= max_w {
                return t;
            }
        }
        String::new()
    }
}
