//! Pictures of a pgsel ranking (`docs/visualization.md`):
//!
//! - [`mcap`]: a Foxglove recording of the grasps' motions (`pgsel rank --mcap`);
//! - [`plot`]: the paper's bar charts of standard scores as SVG (`--plot`), and a Pareto
//!   scatter (`--plot-pareto`);
//! - [`html`]: one self-contained HTML page with the table and the charts (`--report`).
//!
//! Every writer renders into memory; [`pgsel_core::io::write_files_atomically`] puts the
//! files in place only when all of them rendered.
pub mod html;
mod markup;
pub mod mcap;
pub mod plot;
