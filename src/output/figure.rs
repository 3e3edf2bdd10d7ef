//! Rendering a figure to a file or a pixel buffer. Every figure is drawn once, by plotters,
//! as SVG; a PNG is that SVG rasterised by resvg (anti-aliased, at [`PNG_SCALE`] times the
//! nominal size, so it stays crisp on high-density screens and in print), a PDF is it
//! converted by svg2pdf. Text is set in the embedded font in all three formats. This module
//! picks the format from the file extension, creates the parent directories, maps renderer
//! failures to errors naming the file, and leaves no half-written image behind.

use std::path::Path;
use std::sync::Arc;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::TickFormat;
use super::chart::{ImageFormat, PNG_SCALE};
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
/// Plotters places everything on whole pixels; figures are drawn on a canvas this many
/// times the nominal size (and the SVG scaled back by its `viewBox`), so that a curve's
/// points are placed to a quarter of a nominal pixel and a nearly flat line shows no steps.
pub(crate) const DRAW_SCALE: u32 = 4;

/// `v` nominal pixels in drawing pixels.
pub(crate) const fn px(v: u32) -> u32 {
    v * DRAW_SCALE
}

/// `v` nominal pixels in drawing pixels, signed.
pub(crate) const fn pxi(v: i32) -> i32 {
    v * DRAW_SCALE as i32
}

/// The format named by the extension of `path`.
fn format_of(path: &Path) -> Result<ImageFormat> {
    path.extension()
        .and_then(|e| e.to_str())
        .and_then(ImageFormat::parse)
        .ok_or_else(|| {
            Error::input(
                &path.display().to_string(),
                "plot file must end in .png, .svg or .pdf",
            )
        })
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

/// Draws `figure` into the file `path` (PNG, SVG or PDF by extension) of `size` nominal pixels.
pub(crate) fn save(path: &Path, figure: &impl Figure, size: (u32, u32)) -> Result<()> {
    let file = path.display().to_string();
    let format = format_of(path)?;
    check_size(&file, size)?;
    figure.validate(&file, size)?;
    let svg = to_svg(figure, size).map_err(|m| io_failure(path, m))?;
    let bytes = match format {
        ImageFormat::Svg => svg.into_bytes(),
        ImageFormat::Png => {
            let pixmap = rasterise(&svg, size, PNG_SCALE).map_err(|m| io_failure(path, m))?;
            pixmap
                .encode_png()
                .map_err(|e| io_failure(path, format!("cannot encode the PNG: {e}")))?
        }
        ImageFormat::Pdf => {
            let tree = parse_svg(&svg).map_err(|m| io_failure(path, m))?;
            svg2pdf::to_pdf(&tree, Default::default(), Default::default())
                .map_err(|e| io_failure(path, format!("cannot convert to PDF: {e}")))?
        }
    };
    create_parent_dirs(path)?;
    std::fs::write(path, bytes).map_err(|e| {
        let _ = std::fs::remove_file(path);
        io_failure(path, e.to_string())
    })
}

/// Draws `figure` into an RGB buffer (3 bytes a pixel, row-major, top row first) of `size`
/// pixels instead of a file, rasterised as a PNG is but at the nominal size.
pub(crate) fn render_rgb(figure: &impl Figure, size: (u32, u32)) -> Result<Vec<u8>> {
    let file = "<in-memory image>";
    check_size(file, size)?;
    figure.validate(file, size)?;
    let fail = |m: String| io_failure(Path::new(file), m);
    let svg = to_svg(figure, size).map_err(fail)?;
    let pixmap = rasterise(&svg, size, 1).map_err(fail)?;
    // The background is opaque white, so the premultiplied RGBA pixels are plain RGB.
    Ok(pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect())
}

/// The SVG text of `figure` drawn at `size` pixels.
pub(crate) fn to_svg(
    figure: &impl Figure,
    size: (u32, u32),
) -> std::result::Result<String, String> {
    font::ensure_registered().map_err(|e| e.to_string())?;
    let mut svg = String::new();
    let drawn = (px(size.0), px(size.1));
    {
        let root = SVGBackend::with_string(&mut svg, drawn).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present())
            .map_err(|e| format!("cannot draw the plot: {e}"))?;
    }
    // The image keeps its nominal size; the viewBox maps the drawing canvas onto it.
    let drawn_size = format!("width=\"{}\" height=\"{}\"", drawn.0, drawn.1);
    let nominal = format!("width=\"{}\" height=\"{}\"", size.0, size.1);
    // Rectangles (heatmap cells, colour bars, boxes) are axis-aligned: drawn without
    // anti-aliasing, neighbouring cells meet without a seam.
    Ok(svg
        .replacen(&drawn_size, &nominal, 1)
        .replace("<rect ", "<rect shape-rendering=\"crispEdges\" "))
}

/// Parses SVG text with the embedded font as the only font (and the sans-serif family).
fn parse_svg(svg: &str) -> std::result::Result<usvg::Tree, String> {
    let mut options = usvg::Options {
        font_family: font::NAME.to_string(),
        ..usvg::Options::default()
    };
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(font::DATA.to_vec());
    db.set_sans_serif_family(font::NAME);
    options.fontdb = Arc::new(db);
    usvg::Tree::from_str(svg, &options).map_err(|e| format!("cannot read the drawn SVG: {e}"))
}

/// Rasterises SVG text of `size` nominal pixels at `scale` pixels per nominal pixel.
fn rasterise(
    svg: &str,
    (w, h): (u32, u32),
    scale: u32,
) -> std::result::Result<tiny_skia::Pixmap, String> {
    let tree = parse_svg(svg)?;
    debug_assert_eq!(tree.size().width().round() as u32, w);
    let mut pixmap = tiny_skia::Pixmap::new(w * scale, h * scale)
        .ok_or_else(|| format!("cannot allocate a {}×{} image", w * scale, h * scale))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let s = scale as f32;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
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
    /// Sizes (in drawing pixels) for panels of `panel` drawing pixels (width, height).
    pub(crate) fn for_panel((w, h): (u32, u32)) -> Self {
        let s = (f64::from(w.min(h)) / f64::from(px(400))).clamp(0.7, 1.5);
        let k = f64::from(DRAW_SCALE);
        FontSizes {
            title: (24.0 * s).round() * k,
            caption: (19.0 * s).round() * k,
            axis: (16.0 * s).round() * k,
            tick: (14.0 * s).round() * k,
            stroke: px(if s > 1.3 { 3 } else { 2 }),
        }
    }

    /// Height in pixels of the horizontal-axis label area: tick labels plus axis description.
    pub(crate) fn x_label_area(&self) -> u32 {
        (1.2 * self.tick + 1.4 * self.axis) as u32 + px(6)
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
        (widest as f64 * 0.58 * self.tick + 1.5 * self.axis) as u32 + px(10)
    }

    /// A text style of `size` pixels in the embedded font.
    pub(crate) fn font(size: f64) -> TextStyle<'static> {
        (font::FAMILY, size).into_font().color(&BLACK)
    }

    /// Width in pixels of `text` set at `size` pixels in the embedded font.
    pub(crate) fn text_width(text: &str, size: f64) -> u32 {
        (font::FAMILY, size)
            .into_font()
            .box_size(text)
            .map(|(w, _)| w)
            .unwrap_or((0.6 * size * text.chars().count() as f64) as u32)
    }

    /// The size, at most `size`, at which `text` fits into `width` pixels (a title that would
    /// run off the image is set smaller; not below 9 pixels).
    pub(crate) fn fitting(text: &str, size: f64, width: u32) -> f64 {
        let w = Self::text_width(text, size).max(1);
        let room = 0.96 * f64::from(width);
        if f64::from(w) <= room {
            size
        } else {
            (size * room / f64::from(w)).floor().max(f64::from(px(9)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_picks_format() {
        assert_eq!(format_of(Path::new("a/b.PNG")).unwrap(), ImageFormat::Png);
        assert_eq!(format_of(Path::new("b.svg")).unwrap(), ImageFormat::Svg);
        assert_eq!(format_of(Path::new("b.pdf")).unwrap(), ImageFormat::Pdf);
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
