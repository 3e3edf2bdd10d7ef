//! Line plots: a figure of one or more panels on a grid, each with its own axes, axis labels
//! (with units), caption, legend and lines (solid, dashed or dotted, one colour each).
//!
//! Robust to the data a failing run produces: empty lines are drawn as nothing (but keep
//! their legend entry), a single point as a marker, constant data get a non-zero axis range,
//! and non-finite values (or magnitudes beyond 1e100) are gaps in the line.

use std::path::Path;

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{TickFormat, extent, padded_range, plottable};
use super::colormap::line_colour;
use super::figure::{DrawResult, Figure, FontSizes, render_rgb, save};
use crate::error::{Error, Result};

/// How a line is stroked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineStyle {
    /// A continuous line (measured or simulated data).
    #[default]
    Solid,
    /// Dashes (references and set points).
    Dashed,
    /// Dots (secondary references).
    Dotted,
}

/// One curve of a panel: `y` against `x`, point by point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Line {
    /// Legend entry; an empty label leaves the line out of the legend.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, as many as abscissae.
    pub y: Vec<f64>,
    /// Stroke.
    pub style: LineStyle,
}

impl Line {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Line {
            label: label.into(),
            x,
            y,
            style: LineStyle::Solid,
        }
    }

    /// The same line with stroke `style`.
    pub fn styled(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// One set of axes with its lines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Caption above the axes (may be empty).
    pub title: String,
    /// Horizontal axis description, with its unit, e.g. `"t [s]"`.
    pub x_label: String,
    /// Vertical axis description, with its unit, e.g. `"θ [rad]"`.
    pub y_label: String,
    /// The curves, coloured in order.
    pub lines: Vec<Line>,
}

impl Panel {
    /// An empty panel with a caption and axis descriptions.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines: Vec::new(),
        }
    }

    /// The same panel with `line` added.
    pub fn with_line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }
}

/// Writes a figure titled `title` with `panels` laid out row by row on a grid of `columns`
/// columns (one column stacks them) to `path`, of `size` = (width, height) pixels. The format
/// follows the extension: `.png` (bitmap) or `.svg` (vector). Parent directories are created.
///
/// Errors (each naming the file): no panel, zero columns, a line whose `x` and `y` differ in
/// length, an image too small for its panels, an unknown extension, or a write failure.
pub fn plot_panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: usize,
    size: (u32, u32),
) -> Result<()> {
    save(
        path,
        &PanelFigure {
            title,
            panels,
            columns,
        },
        size,
    )
}

/// Draws the same figure as [`plot_panels`] into an RGB pixel buffer (3 bytes a pixel,
/// row-major, top row first) instead of a file.
pub fn render_panels_rgb(
    title: &str,
    panels: &[Panel],
    columns: usize,
    size: (u32, u32),
) -> Result<Vec<u8>> {
    render_rgb(
        &PanelFigure {
            title,
            panels,
            columns,
        },
        size,
    )
}

/// Smallest panel, in pixels, that still holds its axes and labels.
const MIN_PANEL: (u32, u32) = (150, 110);

/// A figure of panels on a grid.
struct PanelFigure<'a> {
    title: &'a str,
    panels: &'a [Panel],
    columns: usize,
}

impl PanelFigure<'_> {
    /// (rows, columns) of the grid.
    fn grid(&self) -> (usize, usize) {
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        (self.panels.len().div_ceil(columns), columns)
    }
}

impl Figure for PanelFigure<'_> {
    fn validate(&self, file: &str, (w, h): (u32, u32)) -> Result<()> {
        if self.panels.is_empty() {
            return Err(Error::input(file, "a figure needs at least one panel"));
        }
        if self.columns == 0 {
            return Err(Error::input(
                file,
                "the number of panel columns must be positive",
            ));
        }
        for panel in self.panels {
            for line in &panel.lines {
                if line.x.len() != line.y.len() {
                    return Err(Error::input(
                        file,
                        format!(
                            "panel '{}', line '{}': {} x values but {} y values",
                            panel.title,
                            line.label,
                            line.x.len(),
                            line.y.len()
                        ),
                    ));
                }
            }
        }
        let (rows, columns) = self.grid();
        let (pw, ph) = (w / columns as u32, h / rows as u32);
        if pw < MIN_PANEL.0 || ph < MIN_PANEL.1 {
            return Err(Error::input(
                file,
                format!(
                    "{w}×{h} pixels leave {pw}×{ph} per panel for a {rows}×{columns} grid; \
                     at least {}×{} are needed",
                    MIN_PANEL.0, MIN_PANEL.1
                ),
            ));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (rows, columns) = self.grid();
        let (w, h) = root.dim_in_pixel();
        let fonts = FontSizes::for_panel((w / columns as u32, h / rows as u32));
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            root.margin(6, 0, 0, 0)
                .titled(self.title, FontSizes::font(fonts.title))?
        };
        for (panel, area) in self.panels.iter().zip(body.split_evenly((rows, columns))) {
            draw_panel(&area, panel)?;
        }
        Ok(())
    }
}

/// The runs of consecutive plottable points of `line` (a non-plottable point ends a run).
fn segments(line: &Line) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&x, &y) in line.x.iter().zip(&line.y) {
        if plottable(x) && plottable(y) {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The plot corner with the fewest points of `runs` near it (normalised to the axis ranges),
/// where the legend hides the least data. Ties go to the upper right.
fn legend_corner(
    runs: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    for &(x, y) in runs.iter().flatten() {
        let u = (x - x0) / (x1 - x0);
        let v = (y - y0) / (y1 - y0);
        let right = u > 0.5;
        let left = u < 0.5;
        let upper = v > 0.6;
        let lower = v < 0.4;
        counts[0] += usize::from(upper && right);
        counts[1] += usize::from(upper && left);
        counts[2] += usize::from(lower && right);
        counts[3] += usize::from(lower && left);
    }
    match (0..4).min_by_key(|&k| counts[k]) {
        Some(1) => SeriesLabelPosition::UpperLeft,
        Some(2) => SeriesLabelPosition::LowerRight,
        Some(3) => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// Draws one panel filling `area`.
fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let fonts = FontSizes::for_panel((w, h));
    let runs: Vec<Vec<Vec<(f64, f64)>>> = panel.lines.iter().map(segments).collect();
    let points = || runs.iter().flatten().flatten();
    let x_range = padded_range(extent(points().map(|p| p.0)), 0.0);
    let y_range = padded_range(extent(points().map(|p| p.1)), 0.05);
    let x_format = TickFormat::for_range(x_range.0, x_range.1);
    let y_format = TickFormat::for_range(y_range.0, y_range.1);
    let x_fmt = |v: &f64| x_format.format(*v);
    let y_fmt = |v: &f64| y_format.format(*v);

    let mut builder = ChartBuilder::on(area);
    builder
        .margin(6)
        .margin_right(18)
        .x_label_area_size(fonts.x_label_area())
        .y_label_area_size(fonts.y_label_area(&y_format, y_range));
    if !panel.title.is_empty() {
        builder.caption(&panel.title, FontSizes::font(fonts.caption));
    }
    let mut chart = builder.build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels((w / 90).clamp(3, 10) as usize)
        .y_labels((h / 50).clamp(3, 10) as usize)
        .label_style(FontSizes::font(fonts.tick))
        .axis_desc_style(FontSizes::font(fonts.axis))
        .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD))
        .light_line_style(RGBColor(0xF2, 0xF2, 0xF2))
        .draw()?;

    if points().next().is_none() {
        let centre = (0.5 * (x_range.0 + x_range.1), 0.5 * (y_range.0 + y_range.1));
        let style = FontSizes::font(fonts.axis)
            .color(&RGBColor(0x80, 0x80, 0x80))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .plotting_area()
            .draw(&Text::new("no data", centre, style))?;
    }

    let mut labelled = false;
    for (i, (line, line_runs)) in panel.lines.iter().zip(&runs).enumerate() {
        let colour = line_colour(i);
        let stroke = ShapeStyle {
            color: colour.to_rgba(),
            filled: false,
            stroke_width: fonts.stroke,
        };
        let mut first = true;
        for run in line_runs {
            let series = draw_run(&mut chart, run, line.style, stroke)?;
            if first && !line.label.is_empty() {
                attach_legend(series, &line.label, line.style, stroke);
                labelled = true;
            }
            first = false;
        }
        if line_runs.is_empty() && !line.label.is_empty() {
            // Keep the legend entry of a line with nothing to draw.
            let series = chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?;
            attach_legend(series, &line.label, line.style, stroke);
            labelled = true;
        }
    }
    if labelled {
        let all: Vec<Vec<(f64, f64)>> = runs.into_iter().flatten().collect();
        chart
            .configure_series_labels()
            .position(legend_corner(&all, x_range, y_range))
            .margin(8)
            .legend_area_size(LEGEND_GLYPH + 10)
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(0xA0, 0xA0, 0xA0))
            .label_font(FontSizes::font(fonts.tick))
            .draw()?;
    }
    Ok(())
}

/// Length in pixels of the line sample in a legend entry.
const LEGEND_GLYPH: u32 = 24;

/// The chart type of a panel.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one run of points: a stroke for two or more, a marker for a lone point.
fn draw_run<'c, 'a, DB: DrawingBackend + 'a>(
    chart: &'c mut Chart<'a, DB>,
    run: &[(f64, f64)],
    style: LineStyle,
    stroke: ShapeStyle,
) -> std::result::Result<
    &'c mut SeriesAnno<'a, DB>,
    DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>,
> {
    let points = run.iter().copied();
    if run.len() == 1 {
        let marker = Circle::new(run[0], stroke.stroke_width + 2, stroke.color.filled());
        return chart.draw_series(std::iter::once(marker));
    }
    match style {
        LineStyle::Solid => chart.draw_series(LineSeries::new(points, stroke)),
        LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(points, 10, 6, stroke)),
        LineStyle::Dotted => chart.draw_series(DashedLineSeries::new(
            points,
            stroke.stroke_width,
            2 * stroke.stroke_width + 2,
            stroke,
        )),
    }
}

/// Gives `series` a legend entry `label` drawn as a short stroke of `style`.
fn attach_legend<'a, DB: DrawingBackend + 'a>(
    series: &mut SeriesAnno<'a, DB>,
    label: &str,
    style: LineStyle,
    stroke: ShapeStyle,
) {
    let width = stroke.stroke_width;
    series.label(label).legend(move |(x, y)| {
        let path = vec![(x, y), (x + LEGEND_GLYPH as i32, y)];
        match style {
            LineStyle::Solid => PathElement::new(path, stroke).into_dyn(),
            LineStyle::Dashed => DashedPathElement::new(path, 7, 4, stroke).into_dyn(),
            LineStyle::Dotted => {
                DashedPathElement::new(path, width, 2 * width + 2, stroke).into_dyn()
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_split_at_gaps() {
        let line = Line::new(
            "l",
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            vec![1.0, f64::NAN, 2.0, 3.0, f64::INFINITY, 4.0],
        );
        assert_eq!(
            segments(&line),
            vec![
                vec![(0.0, 1.0)],
                vec![(2.0, 2.0), (3.0, 3.0)],
                vec![(5.0, 4.0)]
            ]
        );
    }

    #[test]
    fn legend_avoids_data() {
        // Data fill the upper right: the legend goes elsewhere.
        let runs = vec![vec![(0.9, 0.9), (0.8, 0.95), (0.7, 0.7)]];
        let pos = legend_corner(&runs, (0.0, 1.0), (0.0, 1.0));
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
    }

    /// Number of distinct colours in an RGB buffer.
    fn distinct_colours(rgb: &[u8]) -> usize {
        let mut set = std::collections::HashSet::new();
        for px in rgb.chunks_exact(3) {
            set.insert([px[0], px[1], px[2]]);
        }
        set.len()
    }

    #[test]
    fn rendered_panels_are_not_blank_and_show_line_colours() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let panel = Panel::new("pitch", "t [s]", "θ [rad]")
            .with_line(Line::new(
                "θ",
                t.clone(),
                t.iter().map(|t| t.sin()).collect(),
            ))
            .with_line(Line::new("θ_ref", t.clone(), vec![0.0; t.len()]).styled(LineStyle::Dashed));
        let rgb = render_panels_rgb("test", &[panel], 1, (640, 400)).unwrap();
        assert_eq!(rgb.len(), 640 * 400 * 3);
        assert!(distinct_colours(&rgb) > 10);
        let has = |c: RGBColor| rgb.chunks_exact(3).any(|p| p == [c.0, c.1, c.2]);
        assert!(has(line_colour(0)) && has(line_colour(1)));
    }
}
