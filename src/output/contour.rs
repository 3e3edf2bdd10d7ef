//! The zero level of a gridded field by marching squares: the boundary between stable
//! (negative) and unstable (positive) regions of a Lyapunov-exponent sweep.

/// A straight piece of a contour, between two points (x, y).
pub(crate) type Segment = [(f64, f64); 2];

/// The zero level of the field sampled at the nodes `(x[i], y[j])` with values
/// `values[j * x.len() + i]`, as segments, one or two per grid square whose corners differ in
/// sign (positive against non-positive). Crossings are placed by linear interpolation along
/// the square's edges; a square with alternating corners (a saddle) is resolved by the mean of
/// its corners. Squares with a non-finite corner are skipped.
pub(crate) fn zero_level(x: &[f64], y: &[f64], values: &[f64]) -> Vec<Segment> {
    let nx = x.len();
    let mut segments = Vec::new();
    if nx < 2 || y.len() < 2 || values.len() != nx * y.len() {
        return segments;
    }
    let crossing = |(pa, va): ((f64, f64), f64), (pb, vb): ((f64, f64), f64)| {
        let t = va / (va - vb);
        (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1))
    };
    for j in 0..y.len() - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from the lower left.
            let corner = |di: usize, dj: usize| {
                let (ii, jj) = (i + di, j + dj);
                ((x[ii], y[jj]), values[jj * nx + ii])
            };
            let (a, b, c, d) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
            if ![a.1, b.1, c.1, d.1].iter().all(|v| v.is_finite()) {
                continue;
            }
            let pos = |p: ((f64, f64), f64)| p.1 > 0.0;
            // Edges: bottom a–b, right b–c, top d–c, left a–d.
            let edges = [(a, b), (b, c), (d, c), (a, d)];
            let cut: Vec<(f64, f64)> = edges
                .iter()
                .filter(|(p, q)| pos(*p) != pos(*q))
                .map(|&(p, q)| crossing(p, q))
                .collect();
            match cut.len() {
                2 => segments.push([cut[0], cut[1]]),
                4 => {
                    let (bottom, right, top, left) = (cut[0], cut[1], cut[2], cut[3]);
                    let centre_positive = 0.25 * (a.1 + b.1 + c.1 + d.1) > 0.0;
                    if centre_positive == pos(a) {
                        // a and c connect through the centre: b and d are cut off.
                        segments.push([bottom, right]);
                        segments.push([top, left]);
                    } else {
                        segments.push([left, bottom]);
                        segments.push([right, top]);
                    }
                }
                _ => {}
            }
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect()
    }

    fn sample(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        y.iter()
            .flat_map(|&yj| x.iter().map(move |&xi| (xi, yj)))
            .map(|(xi, yj)| f(xi, yj))
            .collect()
    }

    #[test]
    fn linear_field_gives_straight_line() {
        let (x, y) = (grid(11, 0.0, 1.0), grid(7, 0.0, 2.0));
        let v = sample(&x, &y, |x, _| x - 0.37);
        let s = zero_level(&x, &y, &v);
        // One segment per row of squares, all on x = 0.37 (linear interpolation is exact).
        assert_eq!(s.len(), 6);
        for seg in &s {
            for p in seg {
                assert!((p.0 - 0.37).abs() < 1e-12, "{p:?}");
            }
        }
    }

    #[test]
    fn circle_is_traced_closely() {
        let (x, y) = (grid(41, -1.0, 1.0), grid(41, -1.0, 1.0));
        let r = 0.6;
        let v = sample(&x, &y, |x, y| x * x + y * y - r * r);
        let s = zero_level(&x, &y, &v);
        assert!(s.len() > 40);
        let length: f64 = s.iter().map(|[p, q]| (p.0 - q.0).hypot(p.1 - q.1)).sum();
        // Polygonal length approaches the circumference 2πr from below.
        let circumference = 2.0 * std::f64::consts::PI * r;
        assert!(
            (length - circumference).abs() < 0.01 * circumference,
            "{length}"
        );
        for [p, _] in &s {
            assert!((p.0.hypot(p.1) - r).abs() < 0.01, "{p:?}");
        }
    }

    #[test]
    fn saddle_and_missing_values() {
        let (x, y) = ([0.0, 1.0], [0.0, 1.0]);
        // Lower left and upper right positive; centre positive joins them.
        let s = zero_level(&x, &y, &[1.0, -0.5, -0.5, 1.0]);
        assert_eq!(s.len(), 2);
        // Each segment cuts off a negative corner: its points lie on that corner's edges.
        assert_eq!(s[0], [(2.0 / 3.0, 0.0), (1.0, 1.0 / 3.0)]);
        let s = zero_level(&x, &y, &[1.0, f64::NAN, -0.5, 1.0]);
        assert!(s.is_empty());
        assert!(zero_level(&[0.0], &[0.0, 1.0], &[1.0, -1.0]).is_empty());
    }
}
