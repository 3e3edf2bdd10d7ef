//! Axis ranges and tick labels shared by the line plots and the heatmap: which values can be
//! plotted, a non-degenerate range with a margin around the data, and tick labels with as
//! many decimals as the tick spacing needs.

/// Largest magnitude drawn. Larger (or non-finite) values are left out like gaps: a range
/// spanning more would overflow the renderer's coordinate arithmetic.
pub(crate) const PLOT_LIMIT: f64 = 1e100;

/// Whether `v` can be placed on an axis.
pub(crate) fn plottable(v: f64) -> bool {
    v.is_finite() && v.abs() <= PLOT_LIMIT
}

/// Smallest and largest plottable value of `values`, or `None` when there is none.
pub(crate) fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| plottable(*v))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// An axis range `lo < hi` covering `extent` with `margin` (a fraction of the width) added on
/// each side. No data gives `[0, 1]`; a constant (or a width below 1e-9 of its magnitude, i.e.
/// rounding noise) gives ±10 % around it, or ±1 around zero.
pub(crate) fn padded_range(extent: Option<(f64, f64)>, margin: f64) -> (f64, f64) {
    let Some((lo, hi)) = extent else {
        return (0.0, 1.0);
    };
    let mid = 0.5 * lo + 0.5 * hi;
    let half = 0.5 * hi - 0.5 * lo;
    let degenerate = half <= 1e-9 * mid.abs() || half < 1e-100;
    if degenerate {
        let h = if mid == 0.0 {
            1.0
        } else {
            (0.1 * mid.abs()).max(1e-100)
        };
        return (mid - h, mid + h);
    }
    let h = half * (1.0 + 2.0 * margin);
    (mid - h, mid + h)
}

/// How tick values of an axis are printed: fixed with a number of decimals, or scientific
/// with a number of mantissa decimals; trailing zeros are dropped either way.
#[cfg(feature = "plots")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TickFormat {
    decimals: usize,
    scientific: bool,
}

#[cfg(feature = "plots")]
impl TickFormat {
    /// The format for ticks on `[lo, hi]`, assuming about eight ticks: enough decimals to tell
    /// neighbouring ticks apart, scientific notation for magnitudes ≥ 1e5 or < 1e-3.
    pub(crate) fn for_range(lo: f64, hi: f64) -> Self {
        let step = ((hi - lo) / 8.0).abs();
        let magnitude = lo.abs().max(hi.abs());
        if !(step > 0.0 && step.is_finite() && magnitude.is_finite()) {
            return TickFormat {
                decimals: 3,
                scientific: false,
            };
        }
        let scientific = !(1e-3..1e5).contains(&magnitude);
        let decimals = if scientific {
            ((magnitude / step).log10().ceil() + 1.0).clamp(0.0, 12.0) as usize
        } else {
            (1.0 - step.log10().floor()).clamp(0.0, 12.0) as usize
        };
        TickFormat {
            decimals,
            scientific,
        }
    }

    /// The label of tick value `v`.
    pub(crate) fn format(&self, v: f64) -> String {
        if self.scientific {
            let s = format!("{:.*e}", self.decimals, v);
            let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
            let mantissa = trim_zeros(mantissa);
            if mantissa == "0" || mantissa == "-0" {
                "0".to_string()
            } else {
                format!("{mantissa}e{exponent}")
            }
        } else {
            let s = trim_zeros(&format!("{:.*}", self.decimals, v));
            if s == "-0" { "0".to_string() } else { s }
        }
    }
}

/// `s` without trailing zeros after a decimal point (and without a bare trailing point).
#[cfg(feature = "plots")]
fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extent_skips_non_finite_and_huge() {
        let e = extent([f64::NAN, 2.0, f64::INFINITY, -1.0, 1e300]);
        assert_eq!(e, Some((-1.0, 2.0)));
        assert_eq!(extent([f64::NAN]), None);
    }

    #[test]
    fn range_has_margin_and_covers_data() {
        let (lo, hi) = padded_range(Some((0.0, 10.0)), 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn degenerate_ranges_get_width() {
        assert_eq!(padded_range(None, 0.05), (0.0, 1.0));
        assert_eq!(padded_range(Some((0.0, 0.0)), 0.05), (-1.0, 1.0));
        let (lo, hi) = padded_range(Some((2.0, 2.0)), 0.05);
        assert!((lo - 1.8).abs() < 1e-12 && (hi - 2.2).abs() < 1e-12);
        let (lo, hi) = padded_range(Some((-3.0, -3.0 + 1e-15)), 0.05);
        assert!(lo < -3.0 && hi > -3.0 && hi - lo > 0.5);
        let (lo, hi) = padded_range(Some((-1e100, 1e100)), 0.05);
        assert!(lo.is_finite() && hi.is_finite() && lo < hi);
    }

    #[cfg(feature = "plots")]
    #[test]
    fn tick_labels_follow_step() {
        let f = TickFormat::for_range(0.0, 1.0);
        assert_eq!(f.format(0.30000000000000004), "0.3");
        assert_eq!(f.format(-0.0), "0");
        let f = TickFormat::for_range(0.0, 20.0);
        assert_eq!(f.format(5.0), "5");
        assert_eq!(f.format(2.5), "2.5");
        let f = TickFormat::for_range(0.0, 2e6);
        assert_eq!(f.format(5e5), "5e5");
        assert_eq!(f.format(1.25e6), "1.25e6");
        let f = TickFormat::for_range(-1e-5, 1e-5);
        assert_eq!(f.format(5e-6), "5e-6");
        assert_eq!(f.format(0.0), "0");
    }
}
