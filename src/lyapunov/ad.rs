//! Exact Jacobians by forward-mode automatic differentiation of the same right-hand side the
//! simulator uses, so the variational equation needs no finite differences.
//!
//! [`AdSystem`] turns any [`GenericRhs`] into a [`DynamicalSystem`]. Two seeding
//! strategies ([`AdStrategy`]):
//!
//! * **columns** — one pass per state component with the scalar dual `num_dual::Dual64`;
//!   `n` evaluations of the cheapest dual type;
//! * **chunks** — one pass per [`CHUNK`] = 8 components with `num_dual::DualSVec64<8>`, so
//!   `⌈n / 8⌉` evaluations (23 states: 3 passes); the real part, including every
//!   transcendental function, is computed once per chunk instead of once per column.
//!
//! [`AdSystem::new`] uses columns only up to [`COLUMNS_UP_TO`] = 3 states and chunks above,
//! where the shared real part makes chunks several times faster (measurements:
//! `docs/performance.md`); [`AdSystem::with_strategy`] overrides the choice. Either way
//! `f` itself comes from the real parts of the first pass, so `rhs_and_jacobian` costs no
//! extra evaluation.

use super::system::{DynamicalSystem, GenericRhs};
use num_dual::{Dual64, DualSVec64};

/// Chunk width of the vector-dual strategy.
pub const CHUNK: usize = 8;

/// Largest dimension for which [`AdSystem::new`] picks [`AdStrategy::Columns`].
pub const COLUMNS_UP_TO: usize = 3;

/// How the Jacobian columns are seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdStrategy {
    /// One `Dual64` pass per column (`n` passes of the cheapest dual number).
    Columns,
    /// One `DualSVec64<CHUNK>` pass per chunk of [`CHUNK`] columns (`⌈n / CHUNK⌉` passes).
    Chunks,
}

/// A [`GenericRhs`] with its Jacobian by forward-mode automatic differentiation. Holds its
/// dual-number buffers and the system's workspaces (one per scalar type used), so
/// evaluations allocate nothing.
pub struct AdSystem<S: GenericRhs> {
    system: S,
    strategy: AdStrategy,
    ws_value: S::Workspace<f64>,
    ws_col: Option<S::Workspace<Dual64>>,
    ws_chunk: Option<S::Workspace<DualSVec64<CHUNK>>>,
    x_col: Vec<Dual64>,
    f_col: Vec<Dual64>,
    x_chunk: Vec<DualSVec64<CHUNK>>,
    f_chunk: Vec<DualSVec64<CHUNK>>,
}

impl<S: GenericRhs + Clone> Clone for AdSystem<S> {
    /// A copy of the system with fresh workspaces.
    fn clone(&self) -> Self {
        AdSystem::with_strategy(self.system.clone(), self.strategy)
    }
}

impl<S: GenericRhs + std::fmt::Debug> std::fmt::Debug for AdSystem<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AdSystem")
            .field("system", &self.system)
            .field("strategy", &self.strategy)
            .finish_non_exhaustive()
    }
}

impl<S: GenericRhs> AdSystem<S> {
    /// Wraps `system` with the strategy measured to be faster for its dimension:
    /// [`AdStrategy::Columns`] up to [`COLUMNS_UP_TO`] states, [`AdStrategy::Chunks`] above.
    pub fn new(system: S) -> Self {
        let strategy = if system.dim() <= COLUMNS_UP_TO {
            AdStrategy::Columns
        } else {
            AdStrategy::Chunks
        };
        Self::with_strategy(system, strategy)
    }

    /// Wraps `system` with the given seeding strategy.
    pub fn with_strategy(system: S, strategy: AdStrategy) -> Self {
        let n = system.dim();
        let (nc, nv) = match strategy {
            AdStrategy::Columns => (n, 0),
            AdStrategy::Chunks => (0, n),
        };
        AdSystem {
            ws_value: system.workspace(),
            ws_col: (strategy == AdStrategy::Columns).then(|| system.workspace()),
            ws_chunk: (strategy == AdStrategy::Chunks).then(|| system.workspace()),
            system,
            strategy,
            x_col: vec![Dual64::from_re(0.0); nc],
            f_col: vec![Dual64::from_re(0.0); nc],
            x_chunk: vec![DualSVec64::from_re(0.0); nv],
            f_chunk: vec![DualSVec64::from_re(0.0); nv],
        }
    }
    /// The seeding strategy in use.
    pub fn strategy(&self) -> AdStrategy {
        self.strategy
    }
    /// The wrapped system.
    pub fn inner(&self) -> &S {
        &self.system
    }
    /// The wrapped system, mutably (e.g. to change a parameter between runs).
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.system
    }
    /// Unwraps the system.
    pub fn into_inner(self) -> S {
        self.system
    }

    /// The `n` `Dual64` passes, one per column, with `f` from the real parts. The seed moves
    /// from one component to the next instead of rebuilding the dual state each pass.
    #[inline]
    fn column_passes(
        &mut self,
        t: f64,
        x: &[f64],
        jac: &mut [f64],
        dx: Option<&mut [f64]>,
    ) -> Result<(), String> {
        let n = x.len();
        let AdSystem {
            system,
            ws_col,
            x_col,
            f_col,
            ..
        } = self;
        let ws = ws_col.get_or_insert_with(|| system.workspace());
        for (xd, &xj) in x_col.iter_mut().zip(x) {
            *xd = Dual64::from_re(xj);
        }
        for c in 0..n {
            if c > 0 {
                x_col[c - 1].eps = 0.0;
            }
            x_col[c].eps = 1.0;
            system.eval(t, x_col, f_col, ws)?;
            for (row, fi) in jac.chunks_exact_mut(n).zip(f_col.iter()) {
                row[c] = fi.eps;
            }
        }
        if let Some(dx) = dx {
            for (d, fi) in dx.iter_mut().zip(f_col.iter()) {
                *d = fi.re;
            }
        }
        Ok(())
    }

    /// One vector-dual pass over the chunk of columns starting at `c0`.
    fn chunk_pass(
        &mut self,
        t: f64,
        x: &[f64],
        c0: usize,
        jac: &mut [f64],
        dx: Option<&mut [f64]>,
    ) -> Result<(), String> {
        let n = x.len();
        let width = CHUNK.min(n - c0);
        for (j, (xd, &xj)) in self.x_chunk.iter_mut().zip(x).enumerate() {
            let v = DualSVec64::<CHUNK>::from_re(xj);
            *xd = if j >= c0 && j < c0 + width {
                v.derivative(j - c0)
            } else {
                v
            };
        }
        let ws = self.ws_chunk.get_or_insert_with(|| self.system.workspace());
        self.system.eval(t, &self.x_chunk, &mut self.f_chunk, ws)?;
        for (i, fi) in self.f_chunk.iter().enumerate() {
            let row = &mut jac[i * n + c0..i * n + c0 + width];
            match &fi.eps.0 {
                Some(d) => row.copy_from_slice(&d.as_slice()[..width]),
                None => row.fill(0.0),
            }
        }
        if let Some(dx) = dx {
            for (d, fi) in dx.iter_mut().zip(&self.f_chunk) {
                *d = fi.re;
            }
        }
        Ok(())
    }

    /// All passes; `f` from the first if `dx` is given.
    fn passes(
        &mut self,
        t: f64,
        x: &[f64],
        jac: &mut [f64],
        mut dx: Option<&mut [f64]>,
    ) -> Result<(), String> {
        let n = self.system.dim();
        if x.len() != n || jac.len() != n * n || dx.as_ref().is_some_and(|d| d.len() != n) {
            return Err(format!(
                "Jacobian buffers: expected state of length {n} and matrix of length {}, got {} and {}",
                n * n,
                x.len(),
                jac.len()
            ));
        }
        match self.strategy {
            AdStrategy::Columns => self.column_passes(t, x, jac, dx),
            AdStrategy::Chunks => {
                for c0 in (0..n).step_by(CHUNK) {
                    let d = if c0 == 0 { dx.take() } else { None };
                    self.chunk_pass(t, x, c0, jac, d)?;
                }
                Ok(())
            }
        }
    }
}

impl<S: GenericRhs> AdSystem<S> {
    /// `f` and `dy = J·y` for one tangent vector: one `Dual64` pass seeded with `y`.
    fn tangent_one(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        dx: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), String> {
        let n = x.len();
        if self.x_col.len() != n {
            self.x_col = vec![Dual64::from_re(0.0); n];
            self.f_col = vec![Dual64::from_re(0.0); n];
        }
        for ((xd, &xj), &yj) in self.x_col.iter_mut().zip(x).zip(y) {
            *xd = Dual64::new(xj, yj);
        }
        let ws = self.ws_col.get_or_insert_with(|| self.system.workspace());
        self.system.eval(t, &self.x_col, &mut self.f_col, ws)?;
        for ((d, g), fi) in dx.iter_mut().zip(dy.iter_mut()).zip(&self.f_col) {
            *d = fi.re;
            *g = fi.eps;
        }
        Ok(())
    }

    /// `f` and `dy = J·Y` for `k ≤ CHUNK` tangent vectors: one `DualSVec64<CHUNK>` pass seeded
    /// with the columns of `Y`.
    fn tangent_chunk(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        k: usize,
        dx: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), String> {
        let n = x.len();
        if self.x_chunk.len() != n {
            self.x_chunk = vec![DualSVec64::from_re(0.0); n];
            self.f_chunk = vec![DualSVec64::from_re(0.0); n];
        }
        for (j, (xd, &xj)) in self.x_chunk.iter_mut().zip(x).enumerate() {
            let mut eps = nalgebra::SVector::<f64, CHUNK>::zeros();
            for c in 0..k {
                eps[c] = y[c * n + j];
            }
            *xd = DualSVec64::new(xj, num_dual::Derivative::some(eps));
        }
        let ws = self.ws_chunk.get_or_insert_with(|| self.system.workspace());
        self.system.eval(t, &self.x_chunk, &mut self.f_chunk, ws)?;
        for (i, fi) in self.f_chunk.iter().enumerate() {
            dx[i] = fi.re;
            for c in 0..k {
                dy[c * n + i] = fi.eps.0.as_ref().map_or(0.0, |d| d[c]);
            }
        }
        Ok(())
    }
}

impl<S: GenericRhs> DynamicalSystem for AdSystem<S> {
    fn tangent_directions(&self) -> usize {
        CHUNK
    }
    fn rhs_and_tangent(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        k: usize,
        dx: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), String> {
        match k {
            1 => self.tangent_one(t, x, y, dx, dy),
            k if k <= CHUNK => self.tangent_chunk(t, x, y, k, dx, dy),
            _ => Err(format!(
                "direct tangent products take at most {CHUNK} vectors (got {k})"
            )),
        }
    }
    fn dim(&self) -> usize {
        self.system.dim()
    }
    fn state_names(&self) -> Vec<String> {
        self.system.state_names()
    }
    fn envelope(&self) -> Option<super::system::EnvelopeTest> {
        self.system.envelope()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
        self.system.eval(t, x, dx, &mut self.ws_value)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<(), String> {
        self.passes(t, x, jac, None)
    }
    fn rhs_and_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        jac: &mut [f64],
    ) -> Result<(), String> {
        self.passes(t, x, jac, Some(dx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::Scalar;

    /// A dense nonlinear test system of any dimension: f_i = sin(x_{i+1}) * x_i + x_{i-1}^2.
    struct Ring(usize);
    impl GenericRhs for Ring {
        type Workspace<T: Scalar> = ();
        fn workspace<T: Scalar>(&self) {}
        fn dim(&self) -> usize {
            self.0
        }
        fn eval<T: Scalar>(
            &self,
            _t: f64,
            x: &[T],
            dx: &mut [T],
            _ws: &mut (),
        ) -> Result<(), String> {
            let n = self.0;
            for i in 0..n {
                let next = x[(i + 1) % n];
                let prev = x[(i + n - 1) % n];
                dx[i] = next.sin() * x[i] + prev * prev;
            }
            Ok(())
        }
    }

    fn analytic(n: usize, x: &[f64]) -> Vec<f64> {
        let mut j = vec![0.0; n * n];
        for i in 0..n {
            let ip = (i + 1) % n;
            let im = (i + n - 1) % n;
            j[i * n + i] += x[ip].sin();
            j[i * n + ip] += x[ip].cos() * x[i];
            j[i * n + im] += 2.0 * x[im];
        }
        j
    }

    fn check(n: usize, strategy: AdStrategy) {
        let x: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
        let mut sys = AdSystem::with_strategy(Ring(n), strategy);
        let mut jac = vec![f64::NAN; n * n];
        let mut f = vec![f64::NAN; n];
        sys.rhs_and_jacobian(0.0, &x, &mut f, &mut jac).unwrap();
        let mut f_plain = vec![0.0; n];
        sys.rhs(0.0, &x, &mut f_plain).unwrap();
        assert_eq!(f, f_plain);
        let want = analytic(n, &x);
        for (a, b) in jac.iter().zip(&want) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
    }

    #[test]
    fn chunked_jacobian_matches_analytic_for_all_widths() {
        for n in [3, 4, 5, 8, 9, 23] {
            check(n, AdStrategy::Columns);
            check(n, AdStrategy::Chunks);
        }
    }
}
