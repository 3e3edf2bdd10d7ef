//! A side view (world x–z plane) of the vehicle, its arm and the wall: the picture of the
//! Gymnasium environments' `render()`.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::SideView;
use super::figure::{DrawResult, Figure, FontSizes, px, pxi, render_rgb};
use crate::error::{Error, Result};

/// Half the width of the picture (m); the height follows the image's aspect ratio.
const HALF_WIDTH: f64 = 0.5;

impl Figure for SideView {
    fn validate(&self, file: &str, _size: (u32, u32)) -> Result<()> {
        let finite = self
            .centre
            .iter()
            .chain(&self.body)
            .chain(&self.tip)
            .all(|v| v.is_finite());
        if finite {
            Ok(())
        } else {
            Err(Error::input(
                file,
                "side view: the vehicle's position is not finite",
            ))
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (w, h) = root.dim_in_pixel();
        let scale = w as f64 / (2.0 * HALF_WIDTH);
        let at = |p: [f64; 2]| -> (i32, i32) {
            (
                (w as f64 / 2.0 + (p[0] - self.centre[0]) * scale).round() as i32,
                (h as f64 / 2.0 - (p[1] - self.centre[1]) * scale).round() as i32,
            )
        };
        root.fill(&WHITE)?;
        // the wall: the line through its point along the normal's perpendicular, hatched behind
        if self.wall_point[0].is_finite() {
            let [nx, nz] = self.wall_normal;
            let t = [-nz, nx];
            let far = 2.0 * HALF_WIDTH * (w.max(h) as f64 / w as f64);
            let a = [
                self.wall_point[0] - far * t[0],
                self.wall_point[1] - far * t[1],
            ];
            let b = [
                self.wall_point[0] + far * t[0],
                self.wall_point[1] + far * t[1],
            ];
            let behind = |p: [f64; 2]| [p[0] - far * nx, p[1] - far * nz];
            root.draw(&Polygon::new(
                vec![at(a), at(b), at(behind(b)), at(behind(a))],
                RGBColor(200, 200, 205).filled(),
            ))?;
            root.draw(&PathElement::new(
                vec![at(a), at(b)],
                BLACK.stroke_width(px(3)),
            ))?;
        }
        let grey = RGBColor(200, 200, 205);
        for &(c, r) in &self.circles {
            let (cx, cz) = at(c);
            let radius = (r * scale).round().max(1.0) as i32;
            root.draw(&Circle::new((cx, cz), radius, grey.filled()))?;
            root.draw(&Circle::new((cx, cz), radius, BLACK.stroke_width(px(3))))?;
        }
        if self.trail.len() > 1 {
            let path: Vec<(i32, i32)> = self.trail.iter().map(|p| at(*p)).collect();
            root.draw(&PathElement::new(
                path,
                RGBColor(255, 127, 14).stroke_width(px(1)),
            ))?;
        }
        // the station
        let s = at(self.centre);
        root.draw(&Cross::new(
            s,
            pxi(6),
            RGBColor(120, 120, 120).stroke_width(px(1)),
        ))?;
        // vehicle: frame through the rotors, rotors as discs
        let blue = RGBColor(31, 119, 180);
        for r in &self.rotors {
            root.draw(&PathElement::new(
                vec![at(self.body), at(*r)],
                blue.stroke_width(px(4)),
            ))?;
            root.draw(&Circle::new(at(*r), px(5), blue.filled()))?;
        }
        root.draw(&Circle::new(at(self.body), px(7), blue.filled()))?;
        // arm and tip
        let orange = RGBColor(255, 127, 14);
        for l in &self.links {
            root.draw(&PathElement::new(
                vec![at(l[0]), at(l[1])],
                orange.stroke_width(px(4)),
            ))?;
        }
        let in_contact = self.contact_force > 0.0;
        let tip_colour = if in_contact {
            RGBColor(214, 39, 40)
        } else {
            orange
        };
        root.draw(&Circle::new(at(self.tip), px(5), tip_colour.filled()))?;
        let [fx, fz] = self.force;
        if in_contact && fx.hypot(fz) > 1e-9 {
            let head = [self.tip[0] + 0.1 * fx, self.tip[1] + 0.1 * fz];
            root.draw(&PathElement::new(
                vec![at(self.tip), at(head)],
                RGBColor(214, 39, 40).stroke_width(px(3)),
            ))?;
            root.draw(&Circle::new(
                at(head),
                px(3),
                RGBColor(214, 39, 40).filled(),
            ))?;
        }
        let fonts = FontSizes::for_panel((w, h));
        let text = format!(
            "t = {:.2} s, f = {:.3} N, F_d = {:.3} N",
            self.time, self.contact_force, self.force_desired
        );
        root.draw(&Text::new(
            text,
            (pxi(8), pxi(8)),
            FontSizes::font(fonts.tick).color(&BLACK),
        ))?;
        Ok(())
    }
}

/// Draws `view` into the file `path` (PNG, SVG or PDF by extension) of `size` pixels.
pub fn save_side_view(path: &std::path::Path, view: &SideView, size: (u32, u32)) -> Result<()> {
    super::figure::save(path, view, size)
}

/// Draws `view` into an RGB buffer (3 bytes a pixel, row-major, top row first) of `size`
/// pixels.
pub fn render_side_view_rgb(view: &SideView, size: (u32, u32)) -> Result<Vec<u8>> {
    render_rgb(view, size)
}
