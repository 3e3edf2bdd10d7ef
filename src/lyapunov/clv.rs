//! Covariant Lyapunov vectors by Ginelli's method (Ginelli et al., PRL 99, 130601, 2007),
//! used to attribute each exponent to state coordinates.
//!
//! The forward QR iteration gives `Φ(t_j, t_{j−1}) Q_{j−1} = Q_j R_j`. The covariant vectors
//! are `V_j = Q_j C_j` with `C_j` upper triangular; they satisfy `C_{j−1} ∝ R_j^{-1} C_j`
//! (columns normalised), an iteration that converges *backward* in time from an arbitrary
//! upper-triangular start. The recorder stores `R_j` over the last stretch of the run and
//! `Q_j` over a sampling window before its final `clv_convergence_steps` intervals; the
//! backward pass runs from the end (random `C`), converges over that final stretch, then
//! samples `V_j` over the window and averages the squared components of each unit vector.
//!
//! Memory: `(window + convergence) k²` plus `window · n k` numbers (for `n = k = 23` and the
//! defaults 2000 + 1000, about 21 MB).

use super::qr::dot;

/// Storage of `R_j` and `Q_j` over the end of the run and the backward pass over them.
#[derive(Debug, Clone)]
pub(super) struct ClvRecorder {
    n: usize,
    k: usize,
    /// QR index of the first sampled point.
    first: usize,
    /// Number of sampled points.
    samples: usize,
    /// Index of the last QR point of the run.
    last: usize,
    /// `R_j` for `j = first+1 ..= last`, row-major `k × k` each.
    r: Vec<f64>,
    /// `Q_j` for `j = first .. first+samples`, column-major `n × k` each.
    q: Vec<f64>,
}

impl ClvRecorder {
    /// Plans the storage for a run whose QR points `avg_start+1 ..= last` are averaged:
    /// `samples` points followed by `convergence` intervals, both shrunk (to 2/3 and 1/3 of
    /// the averaging points) when the run is too short.
    pub fn plan(
        n: usize,
        k: usize,
        avg_start: usize,
        last: usize,
        samples: usize,
        convergence: usize,
    ) -> Option<Self> {
        let avail = last.saturating_sub(avg_start);
        let (samples, convergence) = if samples + convergence <= avail {
            (samples, convergence)
        } else {
            let conv = avail / 3;
            (avail - conv, conv)
        };
        if samples == 0 {
            return None;
        }
        let first = last - convergence - samples + 1;
        Some(ClvRecorder {
            n,
            k,
            first,
            samples,
            last,
            r: vec![0.0; (last - first) * k * k],
            q: vec![0.0; samples * n * k],
        })
    }

    /// Whether QR point `j` is recorded (so its `R_j` must be formed).
    pub fn wants(&self, j: usize) -> bool {
        j >= self.first && j <= self.last
    }

    /// Records the QR factors of QR point `j` (`q` the new orthonormal vectors, `r` the
    /// triangular factor of the step that ended at `j`).
    pub fn record(&mut self, j: usize, q: &[f64], r: &[f64]) {
        let (nk, kk) = (self.n * self.k, self.k * self.k);
        if j > self.first && j <= self.last {
            let at = (j - self.first - 1) * kk;
            self.r[at..at + kk].copy_from_slice(r);
        }
        if j >= self.first && j < self.first + self.samples {
            let at = (j - self.first) * nk;
            self.q[at..at + nk].copy_from_slice(&q[..nk]);
        }
    }

    /// The backward pass: for each covariant vector `i`, the time-averaged squared components
    /// `w[i*n + c]` (each row sums to 1).
    pub fn weights(&self) -> Vec<f64> {
        let (n, k) = (self.n, self.k);
        let mut c = vec![0.0; k * k];
        let mut rng = SplitMix(0x9e37_79b9_7f4a_7c15);
        for a in 0..k {
            for b in a..k {
                c[a * k + b] = 0.1 + 0.9 * rng.unit();
            }
        }
        normalise_columns(k, &mut c);
        let mut w = vec![0.0; k * n];
        let mut v = vec![0.0; n];
        for j in (self.first..=self.last).rev() {
            if j < self.first + self.samples {
                let q = &self.q[(j - self.first) * n * k..(j - self.first + 1) * n * k];
                for i in 0..k {
                    // v = Σ_{l ≤ i} c_li q_l, the covariant vector in state coordinates
                    let c0i = c[i];
                    for (vc, qc) in v.iter_mut().zip(&q[..n]) {
                        *vc = qc * c0i;
                    }
                    for l in 1..=i {
                        let cli = c[l * k + i];
                        for (vc, qc) in v.iter_mut().zip(&q[l * n..(l + 1) * n]) {
                            *vc += qc * cli;
                        }
                    }
                    let inv_norm2 = 1.0 / dot(&v, &v);
                    for (wc, vc) in w[i * n..(i + 1) * n].iter_mut().zip(&v) {
                        *wc += vc * vc * inv_norm2;
                    }
                }
            }
            if j > self.first {
                let at = (j - self.first - 1) * k * k;
                solve_upper_in_place(k, &self.r[at..at + k * k], &mut c);
                normalise_columns(k, &mut c);
            }
        }
        let inv = 1.0 / self.samples as f64;
        w.iter_mut().for_each(|x| *x *= inv);
        w
    }
}

/// `C ← R^{-1} C` for upper-triangular `R` and `C` (row-major `k × k`), by back substitution
/// a row at a time from the bottom: `row_a ← (row_a − Σ_{l>a} R_al row_l) / R_aa`, whose
/// inner loops run along contiguous rows.
fn solve_upper_in_place(k: usize, r: &[f64], c: &mut [f64]) {
    for a in (0..k).rev() {
        let (upper, solved) = c.split_at_mut((a + 1) * k);
        let row_a = &mut upper[a * k..];
        for (l, row_l) in (a + 1..k).zip(solved.chunks_exact(k)) {
            let r_al = r[a * k + l];
            for (x, y) in row_a[l..].iter_mut().zip(&row_l[l..]) {
                *x -= r_al * y;
            }
        }
        let r_aa = r[a * k + a];
        row_a[a..].iter_mut().for_each(|x| *x /= r_aa);
    }
}

/// Scales every column of the row-major `k × k` matrix to unit length.
fn normalise_columns(k: usize, c: &mut [f64]) {
    for b in 0..k {
        let norm = (0..k)
            .map(|a| c[a * k + b] * c[a * k + b])
            .sum::<f64>()
            .sqrt();
        if norm > 0.0 {
            let inv = 1.0 / norm;
            (0..k).for_each(|a| c[a * k + b] *= inv);
        }
    }
}

/// A small deterministic generator (SplitMix64) for the random starts of the tangent
/// vectors and of the backward pass (runs are reproducible).
pub(super) struct SplitMix(pub u64);

impl SplitMix {
    /// A uniform number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_substitution_inverts() {
        let k = 3;
        let r = [2.0, 1.0, -1.0, 0.0, 3.0, 0.5, 0.0, 0.0, 4.0];
        // C = R  ⇒  R^{-1} C = I.
        let mut c = r;
        solve_upper_in_place(k, &r, &mut c);
        for a in 0..k {
            for b in 0..k {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((c[a * k + b] - want).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn plan_shrinks_for_short_runs() {
        let p = ClvRecorder::plan(3, 3, 10, 40, 2000, 1000).unwrap();
        assert_eq!((p.samples, p.last - (p.first + p.samples - 1)), (20, 10));
        assert!(ClvRecorder::plan(3, 3, 10, 10, 5, 5).is_none());
    }
}
