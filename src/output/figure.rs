//! Rendering a figure to a file or a pixel buffer: picks the backend from the file extension
//! (`.png` bitmap, `.svg` vector), registers the font, creates the parent directories, maps
//! renderer failures to errors naming the file, and removes a half-written image on failure.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::TickFormat;
use super::files::{create_parent_dirs, io_failure};
use super::font;
use crate::error::{Error, Result};

/// The outcome of drawing on a backend `DB`.
pub(crate) type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Something that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Checks the figure's data, for an image of `size` pixels, before anything is drawn
    /// (`file` names the target in errors).
    fn validate(&self, file: &str, size: (u32, u32)) -> Result<()>;
    /// Draws the figure on `root`, which covers the whole image.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Smallest image accepted, in pixels: below it axes and labels no longer fit.
pub(crate) const MIN_SIZE: (u32, u32) = (160, 120);
/// Largest image accepted, in pixels (width × height).
const MAX_PIXELS: u64 = 100_000_000;

/// The output formats.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Png,
    Svg,
}

/// The format named by the extension of `path`.
fn format_of(path: &Path) -> Result<Format> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(Error::input(
            &path.display().to_string(),
            "plot file must end in .png or .svg",
        )),
    }
}

/// Checks that an image of `size` pixels is neither too small to hold a plot nor too large.
pub(crate) fn check_size(file: &str, (w, h): (u32, u32)) -> Result<()> {
    if w < MIN_SIZE.0 || h < MIN_SIZE.1 {
        return Err(Error::input(
            file,
            format!(
                "plot size {w}×{h} is below the minimum {}×{} pixels",
                MIN_SIZE.0, MIN_SIZE.1
            ),
        ));
    }
    if u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(Error::input(
            file,
            format!("plot size {w}×{h} exceeds {MAX_PIXELS} pixels"),
        ));
    }
    Ok(())
}

/// Draws `figure` into the file `path` (PNG or SVG by extension) of `size` pixels.
pub(crate) fn save(path: &Path, figure: &impl Figure, size: (u32, u32)) -> Result<()> {
    let file = path.display().to_string();
    let format = format_of(path)?;
    check_size(&file, size)?;
    figure.validate(&file, size)?;
    font::ensure_registered()?;
    create_parent_dirs(path)?;
    let outcome = match format {
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            figure
                .draw(&root)
                .and_then(|()| root.present())
                .map_err(|e| e.to_string())
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            figure
                .draw(&root)
                .and_then(|()| root.present())
                .map_err(|e| e.to_string())
        }
    };
    // The backend is dropped by now; on failure it may have left a partial image behind.
    outcome.map_err(|message| {
        let _ = std::fs::remove_file(path);
        io_failure(path, format!("cannot draw the plot: {message}"))
    })
}

/// Draws `figure` into an RGB buffer (3 bytes a pixel, row-major, top row first) of `size`
/// pixels instead of a file.
pub(crate) fn render_rgb(figure: &impl Figure, size: (u32, u32)) -> Result<Vec<u8>> {
    let file = "<in-memory image>";
    check_size(file, size)?;
    figure.validate(file, size)?;
    font::ensure_registered()?;
    let mut buffer = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, size).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present())
            .map_err(|e| io_failure(Path::new(file), format!("cannot draw the plot: {e}")))?;
    }
    Ok(buffer)
}

/// Font sizes (pixels) of one figure, scaled with the size of a panel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FontSizes {
    /// Figure title.
    pub title: f64,
    /// Panel caption.
    pub caption: f64,
    /// Axis descriptions (labels with units).
    pub axis: f64,
    /// Tick labels and legend entries.
    pub tick: f64,
    /// Line width of data lines.
    pub stroke: u32,
}

impl FontSizes {
    /// Sizes for panels of `panel` pixels (width, height).
    pub(crate) fn for_panel((w, h): (u32, u32)) -> Self {
        let s = (f64::from(w.min(h)) / 400.0).clamp(0.7, 1.5);
        FontSizes {
            title: (24.0 * s).round(),
            caption: (19.0 * s).round(),
            axis: (16.0 * s).round(),
            tick: (14.0 * s).round(),
            stroke: if s > 1.3 { 3 } else { 2 },
        }
    }

    /// Height in pixels of the horizontal-axis label area: tick labels plus axis description.
    pub(crate) fn x_label_area(&self) -> u32 {
        (1.2 * self.tick + 1.4 * self.axis + 6.0).round() as u32
    }

    /// Width in pixels of a vertical-axis label area for ticks on `(lo, hi)` printed with
    /// `format`: the widest tick label plus the rotated axis description.
    pub(crate) fn y_label_area(&self, format: &TickFormat, (lo, hi): (f64, f64)) -> u32 {
        let widest = [
            lo,
            hi,
            0.5 * (lo + hi),
            0.9 * lo + 0.1 * hi,
            0.1 * lo + 0.9 * hi,
        ]
        .iter()
        .map(|&v| format.format(v).chars().count())
        .max()
        .unwrap_or(4);
        (widest as f64 * 0.58 * self.tick + 1.5 * self.axis + 10.0).round() as u32
    }

    /// A text style of `size` pixels in the embedded font.
    pub(crate) fn font(size: f64) -> TextStyle<'static> {
        (font::FAMILY, size).into_font().color(&BLACK)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_picks_format() {
        assert_eq!(format_of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(format_of(Path::new("b.svg")).unwrap(), Format::Svg);
        let e = format_of(Path::new("out/plot.jpg"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("out/plot.jpg"), "{e}");
    }

    #[test]
    fn sizes_are_bounded() {
        assert!(check_size("f.png", (100, 100)).is_err());
        assert!(check_size("f.png", (200_000, 200_000)).is_err());
        assert!(check_size("f.png", (800, 600)).is_ok());
    }
}
