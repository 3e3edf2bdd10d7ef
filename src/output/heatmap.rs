//! Heatmaps of a quantity over a two-parameter grid — in muav the maximal Lyapunov exponent
//! over arm-motion amplitude × frequency (the stability map of `muav sweep`), or the weight of
//! each state in each Lyapunov vector — with a colour bar and, optionally, the zero level
//! drawn as a contour.
//!
//! Colours ([`MapKind`]): a blue–white–red diverging map symmetric about zero (negative,
//! i.e. stable, is blue; positive, unstable, red) for signed quantities, viridis over the data
//! range for the others. Cells without a finite value are grey; marked cells carry a white
//! disc with a black ring, visible on every colour of both maps.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{PLOT_LIMIT, TickFormat, extent};
use super::chart::Heatmap;
use super::colormap::{ColourScale, MISSING};
use super::contour::zero_level;
use super::figure::{DrawResult, Figure, FontSizes, px, pxi, render_rgb, save};
use crate::error::{Error, Result};

/// Writes `heatmap` to `path` (`.png` or `.svg`), of `size` = (width, height) pixels,
/// creating parent directories. Errors (naming the file): empty or non-increasing or
/// non-finite grid values, a value count other than `x.len() * y.len()`, a bad size or
/// extension, or a write failure.
pub fn plot_heatmap(path: &Path, heatmap: &Heatmap, size: (u32, u32)) -> Result<()> {
    save(path, heatmap, size)
}

/// Draws the same image as [`plot_heatmap`] into an RGB pixel buffer (3 bytes a pixel,
/// row-major, top row first) instead of a file.
pub fn render_heatmap_rgb(heatmap: &Heatmap, size: (u32, u32)) -> Result<Vec<u8>> {
    render_rgb(heatmap, size)
}

/// Checks that `grid` is non-empty, finite and strictly increasing.
fn check_grid(file: &str, axis: &str, grid: &[f64]) -> Result<()> {
    if grid.is_empty() {
        return Err(Error::input(
            file,
            format!("heatmap {axis}: no grid values"),
        ));
    }
    if let Some(v) = grid
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= PLOT_LIMIT))
    {
        return Err(Error::input(
            file,
            format!("heatmap {axis}: grid value {v} cannot be plotted"),
        ));
    }
    if let Some(w) = grid.windows(2).find(|w| w[1] <= w[0]) {
        return Err(Error::input(
            file,
            format!(
                "heatmap {axis}: grid values must increase, but {} follows {}",
                w[1], w[0]
            ),
        ));
    }
    Ok(())
}

/// Cell edges around the centres `grid` (increasing): midpoints inside, half a spacing beyond
/// the ends; a single centre `c` gets the cell `c ± |c|/2` (`±1/2` at zero).
fn cell_edges(grid: &[f64]) -> Vec<f64> {
    let n = grid.len();
    if n == 1 {
        let c = grid[0];
        let h = if c == 0.0 { 0.5 } else { 0.5 * c.abs() };
        return vec![c - h, c + h];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(grid[0] - 0.5 * (grid[1] - grid[0]));
    edges.extend(grid.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    edges.push(grid[n - 1] + 0.5 * (grid[n - 1] - grid[n - 2]));
    edges
}

/// Radius (pixels) of a cell's mark, in the map and in its legend.
fn mark_radius(fonts: &FontSizes) -> i32 {
    (fonts.stroke + px(3)) as i32
}

/// The name of the grid value at `v` when `names` label the grid (ticks between grid values
/// get no label), `None` for a numeric axis.
fn name_at(grid: &[f64], names: &[String], v: f64) -> Option<String> {
    if names.is_empty() {
        return None;
    }
    let tolerance = if grid.len() > 1 {
        1e-6 * (grid[grid.len() - 1] - grid[0]).abs()
    } else {
        1e-9
    };
    let k = grid.iter().position(|g| (g - v).abs() <= tolerance);
    Some(k.map(|k| names[k].clone()).unwrap_or_default())
}

/// How many ticks to ask for: one per name on a named axis (plotters puts ticks at round
/// values, which for a grid of integers are the grid values), else `numeric`.
fn tick_count(names: &[String], numeric: usize) -> usize {
    if names.is_empty() {
        numeric
    } else {
        names.len() + 1
    }
}

/// Slices of the colour bar.
const BAR_STEPS: usize = 128;

impl Figure for Heatmap {
    fn validate(&self, file: &str, _size: (u32, u32)) -> Result<()> {
        check_grid(file, "x", &self.x)?;
        check_grid(file, "y", &self.y)?;
        let expected = self.x.len() * self.y.len();
        let miscounted = |count: usize, what: &str| {
            Error::input(
                file,
                format!(
                    "heatmap: {count} {what} for a {}×{} grid ({expected} expected)",
                    self.x.len(),
                    self.y.len()
                ),
            )
        };
        if self.values.len() != expected {
            return Err(miscounted(self.values.len(), "values"));
        }
        if !self.marked.is_empty() && self.marked.len() != expected {
            return Err(miscounted(self.marked.len(), "marks"));
        }
        if !self.x_names.is_empty() && self.x_names.len() != self.x.len() {
            return Err(Error::input(
                file,
                format!(
                    "heatmap: {} column names for {} columns",
                    self.x_names.len(),
                    self.x.len()
                ),
            ));
        }
        if !self.y_names.is_empty() && self.y_names.len() != self.y.len() {
            return Err(Error::input(
                file,
                format!(
                    "heatmap: {} row names for {} rows",
                    self.y_names.len(),
                    self.y.len()
                ),
            ));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (w, h) = root.dim_in_pixel();
        let fonts = FontSizes::for_panel((w, h));
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let size = FontSizes::fitting(&self.title, fonts.title, w);
            root.margin(px(6), 0, 0, 0)
                .titled(&self.title, FontSizes::font(size))?
        };
        let scale = ColourScale::for_kind(self.map, self.scale_extent());
        let value_format = {
            let (lo, hi) = scale.range();
            TickFormat::for_range(lo, hi)
        };
        let bar_width = (fonts.y_label_area(&value_format, scale.range()) + px(50)).min(w / 3);
        let (main, bar) = body.split_horizontally(w - bar_width);
        self.draw_cells(&main, &scale, &fonts)?;
        self.draw_colour_bar(&bar, &scale, &value_format, &fonts)
    }
}

impl Heatmap {
    /// The range the colour scale spans: that of the unmarked cells' values if there are
    /// any (marked cells beyond it take the colours of its ends), else of all values.
    fn scale_extent(&self) -> Option<(f64, f64)> {
        let unmarked = self
            .values
            .iter()
            .enumerate()
            .filter(|(k, _)| !self.marked.get(*k).copied().unwrap_or(false))
            .map(|(_, v)| *v);
        extent(unmarked).or_else(|| extent(self.values.iter().copied()))
    }

    /// The grid of coloured cells, its axes and the zero level.
    fn draw_cells<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: &ColourScale,
        fonts: &FontSizes,
    ) -> DrawResult<DB> {
        let (xe, ye) = (cell_edges(&self.x), cell_edges(&self.y));
        let x_range = (xe[0], xe[xe.len() - 1]);
        let y_range = (ye[0], ye[ye.len() - 1]);
        let x_format = TickFormat::for_range(x_range.0, x_range.1);
        let y_format = TickFormat::for_range(y_range.0, y_range.1);
        let x_fmt =
            |v: &f64| name_at(&self.x, &self.x_names, *v).unwrap_or_else(|| x_format.format(*v));
        let y_fmt =
            |v: &f64| name_at(&self.y, &self.y_names, *v).unwrap_or_else(|| y_format.format(*v));
        let (w, h) = area.dim_in_pixel();
        let y_area = if self.y_names.is_empty() {
            fonts.y_label_area(&y_format, y_range)
        } else {
            let widest = self
                .y_names
                .iter()
                .map(|n| FontSizes::text_width(n, fonts.tick))
                .max()
                .unwrap_or(0);
            widest + (1.5 * fonts.axis) as u32 + px(14)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(px(8))
            .margin_right(px(4))
            .x_label_area_size(fonts.x_label_area())
            .y_label_area_size(y_area)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
        let nx = self.x.len();
        chart.draw_series(self.values.iter().enumerate().map(|(k, &v)| {
            let (i, j) = (k % nx, k / nx);
            Rectangle::new(
                [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                scale.colour(v).filled(),
            )
        }))?;
        if self.marked.contains(&true) {
            chart.draw_series(self.marked.iter().enumerate().filter(|(_, m)| **m).map(
                |(k, _)| {
                    let (i, j) = (k % nx, k / nx);
                    let centre = (0.5 * (xe[i] + xe[i + 1]), 0.5 * (ye[j] + ye[j + 1]));
                    Circle::new(centre, mark_radius(fonts), WHITE.filled())
                },
            ))?;
            chart.draw_series(self.marked.iter().enumerate().filter(|(_, m)| **m).map(
                |(k, _)| {
                    let (i, j) = (k % nx, k / nx);
                    let centre = (0.5 * (xe[i] + xe[i + 1]), 0.5 * (ye[j] + ye[j + 1]));
                    Circle::new(centre, mark_radius(fonts), BLACK.stroke_width(px(2)))
                },
            ))?;
        }
        if self.contour_zero {
            let level = ShapeStyle {
                color: BLACK.to_rgba(),
                filled: false,
                stroke_width: fonts.stroke,
            };
            chart.draw_series(
                zero_level(&self.x, &self.y, &self.values)
                    .into_iter()
                    .map(|[p, q]| PathElement::new(vec![p, q], level)),
            )?;
        }
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(BLACK.stroke_width(px(1)))
            .set_all_tick_mark_size(pxi(5))
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .x_labels(tick_count(
                &self.x_names,
                (w / px(90)).clamp(3, 10) as usize,
            ))
            .y_labels(tick_count(
                &self.y_names,
                (h / px(50)).clamp(3, 10) as usize,
            ))
            .label_style(FontSizes::font(fonts.tick))
            .axis_desc_style(FontSizes::font(fonts.axis))
            .draw()
    }

    /// The colour bar: the colour map over the value range, with ticks and the value label,
    /// and a grey swatch when some cells have no finite value.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: &ColourScale,
        format: &TickFormat,
        fonts: &FontSizes,
    ) -> DrawResult<DB> {
        let (lo, hi) = scale.range();
        let fmt = |v: &f64| format.format(*v);
        let (_, h) = area.dim_in_pixel();
        let label_area = fonts.y_label_area(format, (lo, hi));
        let bar_left: i32 = pxi(14);
        let mut chart = ChartBuilder::on(area)
            .margin(px(8))
            .margin_left(bar_left as u32)
            .x_label_area_size(fonts.x_label_area())
            .right_y_label_area_size(label_area)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        let step = (hi - lo) / BAR_STEPS as f64;
        chart.draw_series((0..BAR_STEPS).map(|k| {
            let v0 = lo + k as f64 * step;
            Rectangle::new(
                [(0.0, v0), (1.0, v0 + step)],
                scale.colour(v0 + 0.5 * step).filled(),
            )
        }))?;
        chart.draw_series(std::iter::once(super::plot::outline(
            [(0.0, lo), (1.0, hi)],
            BLACK.stroke_width(px(1)),
        )))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .axis_style(BLACK.stroke_width(px(1)))
            .set_all_tick_mark_size(pxi(5))
            .y_desc(self.value_label.as_str())
            .y_label_formatter(&fmt)
            .y_labels((h / px(50)).clamp(3, 10) as usize)
            .label_style(FontSizes::font(fonts.tick))
            .axis_desc_style(FontSizes::font(fonts.axis))
            .draw()?;
        let side = fonts.tick.round() as i32;
        let mut top = h as i32 - fonts.x_label_area() as i32 + pxi(8);
        let left = bar_left;
        if self.values.iter().any(|v| !v.is_finite()) {
            area.draw(&Rectangle::new(
                [(left, top), (left + side, top + side)],
                MISSING.filled(),
            ))?;
            area.draw(&Text::new(
                "no value",
                (left + side + pxi(6), top),
                FontSizes::font(fonts.tick),
            ))?;
            top += side + pxi(6);
        }
        if self.marked.contains(&true) {
            let centre = (left + side / 2, top + side / 2);
            area.draw(&Circle::new(centre, mark_radius(fonts), WHITE.filled()))?;
            area.draw(&Circle::new(
                centre,
                mark_radius(fonts),
                BLACK.stroke_width(px(2)),
            ))?;
            area.draw(&Text::new(
                self.mark_label.as_str(),
                (left + side + pxi(6), top),
                FontSizes::font(fonts.tick),
            ))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_bracket_centres() {
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), vec![1.0, 3.0]);
        assert_eq!(cell_edges(&[0.0]), vec![-0.5, 0.5]);
    }

    #[test]
    fn validation_names_the_problem() {
        let mut map = Heatmap {
            x: vec![0.0, 1.0],
            y: vec![0.0, 1.0, 2.0],
            values: vec![0.0; 5],
            ..Heatmap::default()
        };
        let e = map.validate("s.png", (400, 300)).unwrap_err().to_string();
        assert!(e.contains("s.png") && e.contains("5 values"), "{e}");
        map.values.push(1.0);
        assert!(map.validate("s.png", (400, 300)).is_ok());
        map.y[2] = 1.0;
        let e = map.validate("s.png", (400, 300)).unwrap_err().to_string();
        assert!(e.contains("increase"), "{e}");
    }

    #[test]
    fn marked_cells_do_not_stretch_the_colour_scale() {
        let x: Vec<f64> = (0..4).map(|i| i as f64).collect();
        let y = x.clone();
        let mut values: Vec<f64> = (0..16).map(|k| (k as f64 - 8.0) / 8.0).collect();
        values[15] = 100.0;
        let mut marked = vec![false; 16];
        marked[15] = true;
        let map = Heatmap {
            x,
            y,
            values,
            marked,
            mark_label: "lost".into(),
            ..Heatmap::default()
        };
        assert_eq!(map.scale_extent(), Some((-1.0, 0.75)));
        // the most negative cell is the darkest blue of the scale over the unmarked cells
        let rgb = render_heatmap_rgb(&map, (400, 300)).unwrap();
        let blue = ColourScale::for_extent(Some((-1.0, 0.75))).colour(-1.0);
        assert!(rgb.chunks_exact(3).any(|p| p == [blue.0, blue.1, blue.2]));
        // a wrong number of marks is an error
        let bad = Heatmap {
            marked: vec![true; 3],
            ..map
        };
        let e = bad.validate("m.png", (400, 300)).unwrap_err().to_string();
        assert!(e.contains("3 marks"), "{e}");
    }

    #[test]
    fn rendered_heatmap_uses_both_ends_of_the_diverging_map() {
        let x: Vec<f64> = (0..20).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = (0..15).map(|j| j as f64 * 0.2).collect();
        let values = y
            .iter()
            .flat_map(|&b| x.iter().map(move |&a| a - b))
            .collect();
        let map = Heatmap {
            title: "t".into(),
            x,
            y,
            values,
            contour_zero: true,
            ..Heatmap::default()
        };
        let rgb = render_heatmap_rgb(&map, (500, 400)).unwrap();
        let scale = ColourScale::for_extent(Some((-2.8, 1.9)));
        // The most negative cell is the darkest blue of the map.
        let blue = scale.colour(-2.8);
        assert!(rgb.chunks_exact(3).any(|p| p == [blue.0, blue.1, blue.2]));
        // The colour bar reaches deep red (the limit +2.8), which no cell has.
        let deep_red = |p: &[u8]| p[0] > 120 && p[1] < 40 && p[2] < 60;
        assert!(rgb.chunks_exact(3).any(deep_red));
    }
}
