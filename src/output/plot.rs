//! Line plots: a figure of one or more panels on a grid, each with its own axes, axis labels
//! (with units), caption, legend and lines (solid, dashed or dotted, one colour each).
//!
//! Robust to the data a failing run produces: empty lines are drawn as nothing (but keep
//! their legend entry), a single point as a marker, constant data get a non-zero axis range,
//! and non-finite values (or magnitudes beyond 1e100) are gaps in the line.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{TickFormat, extent, padded_range, plottable};
use super::chart::{Line, LineStyle, Panel};
use super::colormap::line_colour;
use super::figure::{DrawResult, Figure, FontSizes, px, pxi, render_rgb, save};
use crate::error::{Error, Result};

/// Writes a figure titled `title` with `panels` laid out row by row on a grid of `columns`
/// columns (one column stacks them) to `path`, of `size` = (width, height) pixels. The format
/// follows the extension: `.png`, `.svg` or `.pdf`. Parent directories are created.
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
            let size = FontSizes::fitting(self.title, fonts.title, w);
            root.margin(px(6), 0, 0, 0)
                .titled(self.title, FontSizes::font(size))?
        };
        let areas = body.split_evenly((rows, columns));
        // One y-label width and one legend column for all panels, so that stacked panels'
        // time axes line up.
        let mut margins = Margins { y_area: 0, side: 0 };
        for (panel, area) in self.panels.iter().zip(&areas) {
            let m = panel_margins(area, panel)?;
            margins.y_area = margins.y_area.max(m.y_area);
            margins.side = margins.side.max(m.side);
        }
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(area, panel, margins)?;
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

/// Where a panel's legend goes: in a corner of the plot area that no line crosses, else in
/// a column of its own to the right of the plot.
#[derive(Clone, Copy, Debug, PartialEq)]
enum LegendPlace {
    /// Inside the plot area, with its top-left corner at this pixel offset from the plot
    /// area's.
    Inside(i32, i32),
    /// To the right of the plot, in a column this many pixels wide.
    Outside(u32),
}

/// The corners of a plot area of `plot` pixels where a legend box of `legend` pixels fits,
/// in order of preference (upper right, upper left, lower right, lower left), as the box's
/// top-left offset and the box in data coordinates.
fn corners(
    plot: (u32, u32),
    legend: (u32, u32),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<((i32, i32), [f64; 4])> {
    let (pw, ph) = (plot.0 as i32, plot.1 as i32);
    let (lw, lh) = (legend.0 as i32, legend.1 as i32);
    let m = px(LEGEND_MARGIN) as i32;
    let lefts = [pw - lw - m, m];
    let tops = [m, ph - lh - m];
    let to_x = |px: i32| x0 + (x1 - x0) * f64::from(px) / f64::from(pw.max(1));
    let to_y = |py: i32| y1 - (y1 - y0) * f64::from(py) / f64::from(ph.max(1));
    let mut out = Vec::new();
    for top in tops {
        for left in lefts {
            // A few pixels of clearance around the box.
            let clear = pxi(4);
            let (l, r) = (to_x(left - clear), to_x(left + lw + clear));
            let (b, t) = (to_y(top + lh + clear), to_y(top - clear));
            out.push(((left, top), [l, r, b, t]));
        }
    }
    out
}

/// Whether the segment from `p` to `q` passes through the box `[left, right, bottom, top]`
/// (Liang–Barsky clipping).
fn crosses(p: (f64, f64), q: (f64, f64), [l, r, b, t]: [f64; 4]) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for (den, num) in [(-dx, p.0 - l), (dx, r - p.0), (-dy, p.1 - b), (dy, t - p.1)] {
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else {
            let s = num / den;
            if den < 0.0 {
                lo = lo.max(s);
            } else {
                hi = hi.min(s);
            }
        }
    }
    lo <= hi
}

/// Where the legend of `runs` goes in a plot area of about `plot` pixels with axis ranges
/// `x_range` × `y_range`: the first free corner, else outside to the right.
fn legend_place(
    runs: &[Vec<(f64, f64)>],
    plot: (u32, u32),
    legend: (u32, u32),
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> LegendPlace {
    let margin = 2 * px(LEGEND_MARGIN);
    let fits = legend.0 + margin < plot.0 && legend.1 + margin < plot.1;
    if fits {
        for (offset, bbox) in corners(plot, legend, x_range, y_range) {
            let hit = runs.iter().any(|run| {
                run.iter().any(|&p| crosses(p, p, bbox))
                    || run.windows(2).any(|w| crosses(w[0], w[1], bbox))
            });
            if !hit {
                return LegendPlace::Inside(offset.0, offset.1);
            }
        }
    }
    LegendPlace::Outside(legend.0 + margin)
}

/// How one line is stroked: solid, or dashes of (on, off) pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dash {
    Solid,
    Pattern(u32, u32),
}

/// The stroke of line `i` of a panel: its own style, and for solid lines beyond the palette's
/// colours a dash pattern that tells apart lines of the same colour.
fn dash_of(style: LineStyle, i: usize, width: u32) -> Dash {
    match style {
        LineStyle::Dashed => Dash::Pattern(px(10), px(6)),
        LineStyle::Dotted => Dash::Pattern(width, 2 * width + px(2)),
        LineStyle::Solid => match (i / PALETTE_SIZE) % 4 {
            0 => Dash::Solid,
            1 => Dash::Pattern(px(10), px(6)),
            2 => Dash::Pattern(width, 2 * width + px(2)),
            _ => Dash::Pattern(px(22), px(6)),
        },
    }
}

/// Number of distinct line colours.
const PALETTE_SIZE: usize = 7;

/// `runs` cut to the vertical range `(lo, hi)`: a segment leaving the range ends its run at
/// the boundary, one entering it starts a new run there.
fn clip_runs(runs: Vec<Vec<(f64, f64)>>, (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.1 >= lo && p.1 <= hi;
    let at =
        |p: (f64, f64), q: (f64, f64), y: f64| (p.0 + (q.0 - p.0) * (y - p.1) / (q.1 - p.1), y);
    let mut out = Vec::new();
    for run in runs {
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for (k, &q) in run.iter().enumerate() {
            let prev = k.checked_sub(1).map(|j| run[j]);
            match (prev, inside(q)) {
                (None, true) => cur.push(q),
                (None, false) => {}
                (Some(p), true) if inside(p) => cur.push(q),
                (Some(p), true) => {
                    let edge = if p.1 > hi { hi } else { lo };
                    cur.push(at(p, q, edge));
                    cur.push(q);
                }
                (Some(p), false) => {
                    if inside(p) {
                        let edge = if q.1 > hi { hi } else { lo };
                        cur.push(at(p, q, edge));
                    }
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                }
            }
        }
        if !cur.is_empty() {
            out.push(cur);
        }
    }
    out
}

/// The vertical range of a panel: that of all its points, or of those at x ≥ `from`.
fn y_range_of(runs: &[Vec<Vec<(f64, f64)>>], from: Option<f64>) -> (f64, f64) {
    let x0 = from.unwrap_or(f64::NEG_INFINITY);
    let ys = runs
        .iter()
        .flatten()
        .flatten()
        .filter(|p| p.0 >= x0)
        .map(|p| p.1);
    padded_range(extent(ys), 0.05)
}

/// A legend entry: label, colour and stroke.
struct Entry<'a> {
    label: &'a str,
    colour: RGBColor,
    dash: Dash,
}

/// Size in pixels of the legend box of `entries`.
fn legend_size(entries: &[Entry], fonts: &FontSizes) -> (u32, u32) {
    let widest = entries
        .iter()
        .map(|e| FontSizes::text_width(e.label, fonts.tick))
        .max()
        .unwrap_or(0);
    let row = legend_row(fonts);
    (
        px(LEGEND_GLYPH + 24) + widest,
        row * entries.len() as u32 + px(10),
    )
}

/// Height in pixels of one legend row.
fn legend_row(fonts: &FontSizes) -> u32 {
    (1.45 * fonts.tick).round() as u32
}

/// The outline of the rectangle with corners `a` and `b` as a closed path (the SVG backend
/// draws a rectangle's outline one drawing pixel wide whatever the style says).
pub(crate) fn outline<C>([a, b]: [(C, C); 2], style: ShapeStyle) -> PathElement<(C, C)>
where
    C: Copy,
{
    PathElement::new(vec![a, (b.0, a.1), b, (a.0, b.1), a], style)
}

/// Draws the legend box of `entries` on `area` with its top-left corner at `at`.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    entries: &[Entry],
    fonts: &FontSizes,
) -> DrawResult<DB> {
    let (w, h) = legend_size(entries, fonts);
    let (x, y) = at;
    area.draw(&Rectangle::new(
        [(x, y), (x + w as i32, y + h as i32)],
        WHITE.mix(0.92).filled(),
    ))?;
    area.draw(&outline(
        [(x, y), (x + w as i32, y + h as i32)],
        RGBColor(0xA0, 0xA0, 0xA0).stroke_width(px(1)),
    ))?;
    let row = legend_row(fonts) as i32;
    for (k, e) in entries.iter().enumerate() {
        let cy = y + pxi(5) + row * k as i32 + row / 2;
        let stroke = ShapeStyle {
            color: e.colour.to_rgba(),
            filled: false,
            stroke_width: fonts.stroke,
        };
        let path = vec![(x + pxi(8), cy), (x + pxi(8 + LEGEND_GLYPH as i32), cy)];
        match e.dash {
            Dash::Solid => area.draw(&PathElement::new(path, stroke))?,
            Dash::Pattern(on, off) => area.draw(&DashedPathElement::new(path, on, off, stroke))?,
        }
        let style = FontSizes::font(fonts.tick).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(
            e.label,
            (x + pxi(16 + LEGEND_GLYPH as i32), cy),
            style,
        ))?;
    }
    Ok(())
}

/// Draws one panel filling `area`.
/// A panel's lines as runs of plottable points, its axis ranges and legend entries.
struct Prepared<'a> {
    fonts: FontSizes,
    runs: Vec<Vec<Vec<(f64, f64)>>>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    no_data: bool,
    entries: Vec<Entry<'a>>,
}

/// The runs, ranges and legend of `panel` drawn on an area of `(w, h)` pixels.
fn prepare(panel: &Panel, (w, h): (u32, u32)) -> Prepared<'_> {
    let fonts = FontSizes::for_panel((w, h));
    let runs: Vec<Vec<Vec<(f64, f64)>>> = panel.lines.iter().map(segments).collect();
    let x_range = padded_range(extent(runs.iter().flatten().flatten().map(|p| p.0)), 0.0);
    let y_range = y_range_of(&runs, panel.y_range_from);
    let no_data = runs.iter().flatten().flatten().next().is_none();
    let runs: Vec<Vec<Vec<(f64, f64)>>> = match panel.y_range_from {
        Some(_) => runs.into_iter().map(|r| clip_runs(r, y_range)).collect(),
        None => runs,
    };
    let entries: Vec<Entry> = panel
        .lines
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.label.is_empty())
        .map(|(i, l)| Entry {
            label: &l.label,
            colour: line_colour(i),
            dash: dash_of(l.style, i, fonts.stroke),
        })
        .collect();
    Prepared {
        fonts,
        runs,
        x_range,
        y_range,
        no_data,
        entries,
    }
}

/// The room a panel takes beside its plot: the width of the y tick labels and of a legend
/// column to the right of the plot (0: none).
#[derive(Clone, Copy, Debug)]
struct Margins {
    y_area: u32,
    side: u32,
}

/// Where the legend of a prepared panel goes on `body` with `y_area` pixels of y labels.
fn place_legend<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    p: &Prepared,
    y_area: u32,
) -> std::result::Result<LegendPlace, DrawingAreaErrorKind<DB::ErrorType>> {
    if p.entries.is_empty() {
        return Ok(LegendPlace::Inside(0, 0));
    }
    let legend = legend_size(&p.entries, &p.fonts);
    let all: Vec<Vec<(f64, f64)>> = p.runs.iter().flatten().cloned().collect();
    let probe = axes_on(body, &p.fonts, p.x_range, p.y_range, y_area)?;
    let plot = probe.plotting_area().dim_in_pixel();
    Ok(legend_place(&all, plot, legend, p.x_range, p.y_range))
}

/// The margins `panel` needs on `area` by itself.
fn panel_margins<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> std::result::Result<Margins, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let p = prepare(panel, (w, h));
    let y_area = p
        .fonts
        .y_label_area(&TickFormat::for_range(p.y_range.0, p.y_range.1), p.y_range);
    // The caption's height does not change the legend's width, only whether it fits.
    let side = match place_legend(area, &p, y_area)? {
        LegendPlace::Outside(width) if width < w / 2 => width,
        _ => 0,
    };
    Ok(Margins { y_area, side })
}

/// Draws `panel` on `area` with the y-label width and the legend column of `margins`
/// (shared by the panels of a figure); a legend that fits goes inside the plot.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    margins: Margins,
) -> DrawResult<DB> {
    let (w, _) = area.dim_in_pixel();
    let p = prepare(panel, area.dim_in_pixel());
    let (fonts, x_range, y_range, no_data) = (p.fonts, p.x_range, p.y_range, p.no_data);
    let (runs, entries) = (&p.runs, &p.entries);
    let body = draw_caption(area, &panel.title, &fonts)?;
    let y_area = margins.y_area;
    let legend = legend_size(entries, &fonts);
    let (chart_area, side) = if margins.side > 0 && margins.side < w / 2 {
        let (a, b) = body.split_horizontally(w - margins.side);
        (a, Some(b))
    } else {
        (body.clone(), None)
    };
    let place = place_legend(&chart_area, &p, y_area)?;
    let side = match (place, side) {
        (LegendPlace::Outside(width), Some(side)) if width <= margins.side => Some(side),
        _ => None,
    };
    let mut chart = build_chart(&chart_area, panel, &fonts, x_range, y_range, y_area)?;
    if no_data {
        let centre = (0.5 * (x_range.0 + x_range.1), 0.5 * (y_range.0 + y_range.1));
        let style = FontSizes::font(fonts.axis)
            .color(&RGBColor(0x80, 0x80, 0x80))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .plotting_area()
            .draw(&Text::new("no data", centre, style))?;
    }
    for (i, (line, line_runs)) in panel.lines.iter().zip(runs.iter()).enumerate() {
        let stroke = ShapeStyle {
            color: line_colour(i).to_rgba(),
            filled: false,
            stroke_width: fonts.stroke,
        };
        for run in line_runs {
            draw_run(
                &mut chart,
                run,
                dash_of(line.style, i, fonts.stroke),
                stroke,
            )?;
        }
    }
    if entries.is_empty() {
        return Ok(());
    }
    match (place, side) {
        (LegendPlace::Inside(x, y), None) => {
            let plot_area = chart.plotting_area().strip_coord_spec();
            draw_legend(&plot_area, (x, y), entries, &fonts)
        }
        (_, Some(side)) => {
            let top = pxi(6 + LEGEND_MARGIN as i32);
            draw_legend(&side, (pxi(LEGEND_MARGIN as i32), top), entries, &fonts)
        }
        // No corner is free and no column fits: the upper right, over the data.
        (LegendPlace::Outside(_), None) => {
            let plot_area = chart.plotting_area().strip_coord_spec();
            let (pw, _) = plot_area.dim_in_pixel();
            let x = pw as i32 - legend.0 as i32 - pxi(LEGEND_MARGIN as i32);
            draw_legend(
                &plot_area,
                (x.max(0), pxi(LEGEND_MARGIN as i32)),
                entries,
                &fonts,
            )
        }
    }
}

/// Draws the panel's caption across the whole panel (above the axes and an outside legend
/// alike) and returns the area below it; no caption, the whole area.
fn draw_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    fonts: &FontSizes,
) -> std::result::Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    if title.is_empty() {
        return Ok(area.clone());
    }
    let size = FontSizes::fitting(title, fonts.caption, area.dim_in_pixel().0);
    let (caption, body) = area.split_vertically((1.5 * fonts.caption) as u32);
    let (cw, ch) = caption.dim_in_pixel();
    let style = FontSizes::font(size).pos(Pos::new(HPos::Center, VPos::Center));
    caption.draw(&Text::new(
        title,
        (cw as i32 / 2, ch as i32 / 2 + pxi(2)),
        style,
    ))?;
    Ok(body)
}

/// Axes over `x_range` × `y_range` on `area`, nothing drawn yet.
fn axes_on<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    fonts: &FontSizes,
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_area: u32,
) -> std::result::Result<Chart<'a, DB>, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>> {
    ChartBuilder::on(area)
        .margin(px(6))
        .margin_right(px(18))
        .x_label_area_size(fonts.x_label_area())
        .y_label_area_size(y_area)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
}

/// The axes of `panel` on `area`, with grid, tick labels and axis descriptions.
fn build_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &Panel,
    fonts: &FontSizes,
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_area: u32,
) -> std::result::Result<Chart<'a, DB>, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let x_format = TickFormat::for_range(x_range.0, x_range.1);
    let y_format = TickFormat::for_range(y_range.0, y_range.1);
    let x_fmt = |v: &f64| x_format.format(*v);
    let y_fmt = |v: &f64| y_format.format(*v);
    let mut chart = axes_on(area, fonts, x_range, y_range, y_area)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_labels((w / px(90)).clamp(3, 10) as usize)
        .y_labels((h / px(50)).clamp(3, 10) as usize)
        .label_style(FontSizes::font(fonts.tick))
        .axis_desc_style(FontSizes::font(fonts.axis))
        .axis_style(BLACK.stroke_width(px(1)))
        .set_all_tick_mark_size(pxi(5))
        .bold_line_style(RGBColor(0xDD, 0xDD, 0xDD).stroke_width(px(1)))
        .light_line_style(RGBColor(0xF2, 0xF2, 0xF2).stroke_width(px(1)))
        .draw()?;
    Ok(chart)
}

/// Length in pixels of the line sample in a legend entry.
const LEGEND_GLYPH: u32 = 44;
/// Gap in pixels between a legend box and the plot area's edge.
const LEGEND_MARGIN: u32 = 10;

/// The chart type of a panel.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one run of points: a stroke for two or more, a marker for a lone point.
fn draw_run<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    run: &[(f64, f64)],
    dash: Dash,
    stroke: ShapeStyle,
) -> DrawResult<DB> {
    let points = run.iter().copied();
    if run.len() == 1 {
        let marker = Circle::new(run[0], stroke.stroke_width + px(2), stroke.color.filled());
        chart.draw_series(std::iter::once(marker))?;
        return Ok(());
    }
    match dash {
        Dash::Solid => chart.draw_series(LineSeries::new(points, stroke))?,
        Dash::Pattern(on, off) => {
            chart.draw_series(DashedLineSeries::new(points, on, off, stroke))?
        }
    };
    Ok(())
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
        // A line through the upper right: the legend goes to the upper left.
        let runs = vec![vec![(0.5, 0.5), (1.0, 1.0)]];
        let place = legend_place(
            &runs,
            (px(500), px(400)),
            (px(100), px(60)),
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(place, LegendPlace::Inside(pxi(10), pxi(10)));
        // Lines along all four edges leave no corner free: outside, to the right.
        let frame = vec![vec![
            (0.0, 0.02),
            (1.0, 0.02),
            (1.0, 0.98),
            (0.0, 0.98),
            (0.0, 0.02),
        ]];
        let place = legend_place(
            &frame,
            (px(500), px(400)),
            (px(100), px(60)),
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(place, LegendPlace::Outside(px(120)));
    }

    #[test]
    fn a_segment_through_a_box_crosses_it() {
        let bbox = [0.4, 0.6, 0.4, 0.6];
        assert!(crosses((0.0, 0.5), (1.0, 0.5), bbox));
        assert!(crosses((0.5, 0.5), (0.5, 0.5), bbox));
        assert!(!crosses((0.0, 0.0), (1.0, 0.1), bbox));
        assert!(!crosses((0.0, 0.9), (0.3, 0.5), bbox));
    }

    #[test]
    fn clipping_cuts_runs_at_the_range() {
        let runs = vec![vec![(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)]];
        let clipped = clip_runs(runs, (-1.0, 1.0));
        assert_eq!(
            clipped,
            vec![
                vec![(0.0, 0.0), (0.5, 1.0)],
                vec![(1.5, 1.0), (2.0, 0.0), (3.0, 0.5)]
            ]
        );
    }

    #[test]
    fn many_lines_differ_in_colour_or_dash() {
        let styles: Vec<(RGBColor, Dash)> = (0..28)
            .map(|i| (line_colour(i), dash_of(LineStyle::Solid, i, 2)))
            .collect();
        for a in 0..styles.len() {
            for b in 0..a {
                assert_ne!(styles[a], styles[b], "lines {a} and {b}");
            }
        }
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
