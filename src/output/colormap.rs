//! Colour maps: a qualitative palette for lines, and the maps of the heatmap — viridis
//! (sequential, perceptually uniform) and a blue–white–red diverging map (ColorBrewer RdBu,
//! reversed so that negative is blue and positive red) for data whose sign matters.

use plotters::style::RGBColor;

/// Line colours: the Okabe–Ito palette (distinguishable under the common colour-vision
/// deficiencies), without its yellow, which is too light on white.
const LINE_PALETTE: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x00, 0x00, 0x00),
];

/// The colour of the `i`-th line of a panel (cycling through the palette).
pub(crate) fn line_colour(i: usize) -> RGBColor {
    LINE_PALETTE[i % LINE_PALETTE.len()]
}

/// Colour of cells without a finite value.
pub(crate) const MISSING: RGBColor = RGBColor(0x9E, 0x9E, 0x9E);

/// Viridis sampled at nine evenly spaced points.
const VIRIDIS: [RGBColor; 9] = [
    RGBColor(0x44, 0x01, 0x54),
    RGBColor(0x47, 0x2D, 0x7B),
    RGBColor(0x3B, 0x52, 0x8B),
    RGBColor(0x2C, 0x72, 0x8E),
    RGBColor(0x21, 0x90, 0x8C),
    RGBColor(0x27, 0xAD, 0x81),
    RGBColor(0x5D, 0xC8, 0x63),
    RGBColor(0xAA, 0xDC, 0x32),
    RGBColor(0xFD, 0xE7, 0x25),
];

/// ColorBrewer RdBu (11 classes) from blue (most negative) to red (most positive).
const BLUE_WHITE_RED: [RGBColor; 11] = [
    RGBColor(0x05, 0x30, 0x61),
    RGBColor(0x21, 0x66, 0xAC),
    RGBColor(0x43, 0x93, 0xC3),
    RGBColor(0x92, 0xC5, 0xDE),
    RGBColor(0xD1, 0xE5, 0xF0),
    RGBColor(0xF7, 0xF7, 0xF7),
    RGBColor(0xFD, 0xDB, 0xC7),
    RGBColor(0xF4, 0xA5, 0x82),
    RGBColor(0xD6, 0x60, 0x4D),
    RGBColor(0xB2, 0x18, 0x2B),
    RGBColor(0x67, 0x00, 0x1F),
];

/// Piecewise-linear interpolation of `anchors` at `t ∈ [0, 1]` (clamped; NaN gives the first).
fn interpolate(anchors: &[RGBColor], t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (anchors.len() - 1) as f64;
    let k = (s.floor() as usize).min(anchors.len() - 2);
    let f = s - k as f64;
    let (a, b) = (anchors[k], anchors[k + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// How values are mapped to colours in a heatmap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ColourScale {
    /// Blue–white–red over `[-limit, limit]`, white at zero.
    Diverging {
        /// The largest magnitude of the data.
        limit: f64,
    },
    /// Viridis over `[lo, hi]`.
    Sequential {
        /// Value drawn darkest.
        lo: f64,
        /// Value drawn brightest.
        hi: f64,
    },
}

impl ColourScale {
    /// The scale for data spanning `extent` (finite values only): diverging, symmetric about
    /// zero, when the data take both signs; sequential otherwise; a non-degenerate range
    /// for constant or missing data.
    pub(crate) fn for_extent(extent: Option<(f64, f64)>) -> Self {
        match extent {
            Some((lo, hi)) if lo < 0.0 && hi > 0.0 => ColourScale::Diverging {
                limit: lo.abs().max(hi),
            },
            Some((lo, hi)) if lo < hi => ColourScale::Sequential { lo, hi },
            _ => {
                let (lo, hi) = super::axis::padded_range(extent, 0.0);
                ColourScale::Sequential { lo, hi }
            }
        }
    }

    /// The scale of `kind` for data spanning `extent`.
    pub(crate) fn for_kind(kind: super::chart::MapKind, extent: Option<(f64, f64)>) -> Self {
        use super::chart::MapKind;
        match (kind, extent) {
            (MapKind::Auto, _) => Self::for_extent(extent),
            (MapKind::Diverging, Some((lo, hi))) if lo.abs().max(hi.abs()) > 0.0 => {
                ColourScale::Diverging {
                    limit: lo.abs().max(hi.abs()),
                }
            }
            (MapKind::Diverging, _) => ColourScale::Diverging { limit: 1.0 },
            (MapKind::Sequential, Some((lo, hi))) if lo < hi => ColourScale::Sequential { lo, hi },
            (MapKind::Sequential, _) => {
                let (lo, hi) = super::axis::padded_range(extent, 0.0);
                ColourScale::Sequential { lo, hi }
            }
        }
    }

    /// The range of values the colour bar shows.
    pub(crate) fn range(&self) -> (f64, f64) {
        match *self {
            ColourScale::Diverging { limit } => (-limit, limit),
            ColourScale::Sequential { lo, hi } => (lo, hi),
        }
    }

    /// The colour of value `v` (grey if it is not finite).
    pub(crate) fn colour(&self, v: f64) -> RGBColor {
        if !v.is_finite() {
            return MISSING;
        }
        let (lo, hi) = self.range();
        let t = (v - lo) / (hi - lo);
        match self {
            ColourScale::Diverging { .. } => interpolate(&BLUE_WHITE_RED, t),
            ColourScale::Sequential { .. } => interpolate(&VIRIDIS, t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_is_white_at_zero_and_signed() {
        let s = ColourScale::for_extent(Some((-2.0, 0.5)));
        assert_eq!(s, ColourScale::Diverging { limit: 2.0 });
        assert_eq!(s.colour(0.0), RGBColor(0xF7, 0xF7, 0xF7));
        let neg = s.colour(-2.0);
        let pos = s.colour(2.0);
        assert!(neg.2 > neg.0, "negative is blue: {neg:?}");
        assert!(pos.0 > pos.2, "positive is red: {pos:?}");
    }

    #[test]
    fn sequential_ends_and_missing() {
        let s = ColourScale::for_extent(Some((1.0, 3.0)));
        assert_eq!(s.colour(1.0), VIRIDIS[0]);
        assert_eq!(s.colour(3.0), VIRIDIS[8]);
        assert_eq!(s.colour(10.0), VIRIDIS[8]);
        assert_eq!(s.colour(f64::NAN), MISSING);
        // Midpoint is the middle anchor exactly.
        assert_eq!(s.colour(2.0), VIRIDIS[4]);
    }

    #[test]
    fn constant_data_get_a_range() {
        let (lo, hi) = ColourScale::for_extent(Some((-0.3, -0.3))).range();
        assert!(lo < -0.3 && hi > -0.3);
        let (lo, hi) = ColourScale::for_extent(None).range();
        assert!(lo < hi);
    }
}
