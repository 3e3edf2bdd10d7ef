//! # Output layer
//!
//! Everything `muav simulate`, `muav lyapunov` and `muav sweep` write to disk:
//!
//! - [`TimeSeriesWriter`] streams a run to CSV (`timeseries.csv`, sweep grids) one row at a
//!   time, flushing regularly so that a run failing midway keeps what it wrote; values keep
//!   full round-trip precision, and a non-finite value is refused with its column and time.
//! - [`OutputLimit`] checks an [`OutputEstimate`] of what a command will write against the
//!   `--max-output` limit before it starts.
//! - [`write_json`] writes summaries and spectra (`summary.json`, `spectrum.json`) as pretty
//!   JSON.
//! - [`plot_panels`] draws figures of line plots (time responses, convergence of Lyapunov
//!   exponents), [`plot_heatmap`] a parameter sweep's maximal Lyapunov exponent as a colour
//!   map with colour bar and zero level; both to PNG, SVG or PDF ([`ImageFormat`]).
//! - [`report`] writes the self-contained interactive HTML reports (`report.html`).
//! - [`render_side_view_rgb`] draws a [`SideView`] of the vehicle, arm and wall into pixels
//!   (the picture of the Gymnasium environments).
//!
//! Plots need no system library: plotters draws SVG, resvg rasterises it anti-aliased
//! (PNG at twice the nominal size), svg2pdf converts it to PDF, all pure Rust, and the font
//! (DejaVu Sans, `assets/fonts/`) is embedded in the binary. Every failure is a
//! [`crate::error::Error`] naming the file.

mod axis;
pub mod budget;
mod chart;
#[cfg(feature = "plots")]
mod colormap;
#[cfg(feature = "plots")]
mod contour;
#[cfg(feature = "plots")]
mod figure;
mod files;
#[cfg(feature = "plots")]
mod font;
#[cfg(feature = "plots")]
mod heatmap;
pub mod json;
#[cfg(not(feature = "plots"))]
mod no_plots;
#[cfg(feature = "plots")]
mod plot;
pub mod report;
#[cfg(feature = "plots")]
mod side_view;
pub mod timeseries;

pub use budget::{OutputEstimate, OutputLimit};
pub use chart::{Heatmap, ImageFormat, Line, LineStyle, MapKind, PNG_SCALE, Panel, SideView};
#[cfg(feature = "plots")]
pub use heatmap::{plot_heatmap, render_heatmap_rgb};
pub use json::write_json;
#[cfg(not(feature = "plots"))]
pub use no_plots::{
    plot_heatmap, plot_panels, render_heatmap_rgb, render_panels_rgb, render_side_view_rgb,
    save_side_view,
};
#[cfg(feature = "plots")]
pub use plot::{plot_panels, render_panels_rgb};
#[cfg(feature = "plots")]
pub use side_view::{render_side_view_rgb, save_side_view};

/// Whether this build draws figures (the `plots` feature).
pub const DRAWS_FIGURES: bool = cfg!(feature = "plots");
pub use timeseries::TimeSeriesWriter;

/// Which of the optional outputs a command writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// The figures, in this format (`None`: no figures).
    pub figures: Option<ImageFormat>,
    /// The interactive HTML report (`report.html`).
    pub report: bool,
}

impl Default for Outputs {
    /// PNG figures (in a build that draws them) and the report.
    fn default() -> Self {
        Outputs {
            figures: DRAWS_FIGURES.then_some(ImageFormat::Png),
            report: true,
        }
    }
}
