//! The drawing functions of a build without the `plots` feature: each fails with one line
//! saying that this build draws no figures. Commands built this way leave figures out by
//! default ([`super::Outputs::default`]), so only an explicit request reaches these.

use std::path::Path;

use super::chart::{Heatmap, Panel, SideView};
use crate::error::{Error, Result};

fn no_figures<T>() -> Result<T> {
    Err(Error::input(
        "figures",
        "this build of muav draws no figures (it was built without the `plots` feature)",
    ))
}

/// See the `plots` build: writes a figure of line-plot panels.
pub fn plot_panels(
    _path: &Path,
    _title: &str,
    _panels: &[Panel],
    _columns: usize,
    _size: (u32, u32),
) -> Result<()> {
    no_figures()
}

/// See the `plots` build: draws a figure of line-plot panels into pixels.
pub fn render_panels_rgb(
    _title: &str,
    _panels: &[Panel],
    _columns: usize,
    _size: (u32, u32),
) -> Result<Vec<u8>> {
    no_figures()
}

/// See the `plots` build: writes a heatmap.
pub fn plot_heatmap(_path: &Path, _heatmap: &Heatmap, _size: (u32, u32)) -> Result<()> {
    no_figures()
}

/// See the `plots` build: draws a heatmap into pixels.
pub fn render_heatmap_rgb(_heatmap: &Heatmap, _size: (u32, u32)) -> Result<Vec<u8>> {
    no_figures()
}

/// See the `plots` build: draws the side view into pixels.
pub fn render_side_view_rgb(_view: &SideView, _size: (u32, u32)) -> Result<Vec<u8>> {
    no_figures()
}

/// See the `plots` build: writes the side view.
pub fn save_side_view(_path: &Path, _view: &SideView, _size: (u32, u32)) -> Result<()> {
    no_figures()
}
