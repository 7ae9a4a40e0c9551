//! A thin layer over plotters' SVG backend in pixel coordinates: crisp filled rectangles
//! on whole pixels, text in the bundled font, and the tooltips written after the drawing.
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use super::style::{PlotError, FRAME, SVG_FONT_FAMILY};
use super::text::Metrics;

/// plotters writes `font-size` as its size / 1.24; sizes here are CSS pixels.
const PLOTTERS_FONT_SCALE: f64 = 1.24;

/// Where text is drawn from its anchor (always vertically centred: plotters' `0.5ex`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Anchor {
    /// The anchor is the left end.
    Left,
    /// The anchor is the middle.
    Middle,
    /// The anchor is the right end.
    Right,
}

/// The drawing surface of one figure.
pub(crate) struct Canvas<'a> {
    root: DrawingArea<SVGBackend<'a>, Shift>,
    /// The bundled font's metrics.
    pub(crate) m: &'static Metrics,
    tooltips: Vec<String>,
}

fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

impl<'a> Canvas<'a> {
    /// A white canvas of `size` pixels writing into `svg`.
    pub(crate) fn new(
        svg: &'a mut String,
        size: (u32, u32),
        m: &'static Metrics,
    ) -> Result<Self, PlotError> {
        let root = SVGBackend::with_string(svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        Ok(Self {
            root,
            m,
            tooltips: Vec::new(),
        })
    }

    /// A filled rectangle covering the pixels `x0..x1` × `y0..y1`.
    pub(crate) fn rect(
        &mut self,
        (x0, y0): (i32, i32),
        (x1, y1): (i32, i32),
        color: RGBColor,
    ) -> Result<(), PlotError> {
        let (x0, x1) = (x0.min(x1), x0.max(x1));
        let (y0, y1) = (y0.min(y1), y0.max(y1));
        if x0 == x1 || y0 == y1 {
            return Ok(());
        }
        self.root
            .draw(&Rectangle::new([(x0, y0), (x1, y1)], color.filled()))
            .map_err(draw_err)
    }

    /// A 1 px [`FRAME`] just outside the pixels `x0..x1` × `y0..y1`.
    pub(crate) fn frame(
        &mut self,
        (x0, y0): (i32, i32),
        (x1, y1): (i32, i32),
    ) -> Result<(), PlotError> {
        self.rect((x0 - 1, y0 - 1), (x1 + 1, y0), FRAME)?;
        self.rect((x0 - 1, y1), (x1 + 1, y1 + 1), FRAME)?;
        self.rect((x0 - 1, y0), (x0, y1), FRAME)?;
        self.rect((x1, y0), (x1 + 1, y1), FRAME)
    }

    /// A circle of radius `r` at `c`, filled or as a 1.5 px ring.
    pub(crate) fn circle(
        &mut self,
        c: (i32, i32),
        r: i32,
        color: RGBColor,
        filled: bool,
    ) -> Result<(), PlotError> {
        let style = if filled {
            color.filled()
        } else {
            color.stroke_width(2)
        };
        self.root.draw(&Circle::new(c, r, style)).map_err(draw_err)
    }

    /// `s` at font size `px`, vertically centred on `at`; `rotated` turns it to read
    /// bottom to top, the anchor then being at its `Left` (bottom) or `Right` (top) end.
    pub(crate) fn text(
        &mut self,
        s: &str,
        at: (i32, i32),
        px: f64,
        color: RGBColor,
        anchor: Anchor,
        rotated: bool,
    ) -> Result<(), PlotError> {
        if s.is_empty() {
            return Ok(());
        }
        let h = match anchor {
            Anchor::Left => HPos::Left,
            Anchor::Middle => HPos::Center,
            Anchor::Right => HPos::Right,
        };
        let mut style = TextStyle::from((SVG_FONT_FAMILY, px * PLOTTERS_FONT_SCALE))
            .color(&color)
            .pos(Pos::new(h, VPos::Center));
        if rotated {
            style = style.transform(FontTransform::Rotate270);
        }
        self.root
            .draw(&Text::new(s.to_string(), at, style))
            .map_err(draw_err)
    }

    /// A tooltip: an invisible rectangle over `x0..x1` × `y0..y1` with `title` as its
    /// SVG `<title>`.
    pub(crate) fn tooltip(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), title: &str) {
        self.tooltips.push(format!(
            "<rect x=\"{x0}\" y=\"{y0}\" width=\"{}\" height=\"{}\" fill=\"none\" \
             pointer-events=\"all\"><title>{}</title></rect>",
            (x1 - x0).max(1),
            (y1 - y0).max(1),
            escape(title)
        ));
    }

    /// Ends the drawing; the tooltips to add with [`with_tooltips`].
    pub(crate) fn finish(self) -> Result<Vec<String>, PlotError> {
        self.root.present().map_err(draw_err)?;
        Ok(self.tooltips)
    }
}

/// `s` escaped for XML text.
pub(crate) fn escape(s: &str) -> String {
    crate::markup::escape(s)
}

/// The finished SVG with the tooltips as a last group (drawn last, so they are on top
/// for the pointer; they paint nothing).
pub(crate) fn with_tooltips(mut svg: String, tooltips: &[String]) -> String {
    if tooltips.is_empty() {
        return svg;
    }
    let group = format!("<g id=\"pgsel-tooltips\">\n{}\n</g>\n", tooltips.join("\n"));
    match svg.rfind("</svg>") {
        Some(at) => svg.insert_str(at, &group),
        None => svg.push_str(&group),
    }
    svg
}
