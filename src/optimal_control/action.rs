//! Action models: one knot of a shooting problem, immutable, and its data filled by
//! [`ActionModel::calc`] (values) and [`ActionModel::calc_diff`] (values and exact
//! derivatives), after Crocoddyl's `ActionModelAbstract` / `ActionDataAbstract`.
//!
//! `calc_diff` seeds the state and control together in chunks of [`DUAL_WIDTH`] directions
//! of the vector dual `DualSVec64<DUAL_WIDTH>` and pushes them through the whole discrete
//! step and every residual at once, so `F_x`, `F_u` and the residual Jacobian come out of
//! `⌈(nx + nu) / DUAL_WIDTH⌉` passes, with the real parts (every transcendental function)
//! computed once per pass; no finite differences. Where the dynamics gives its right-hand
//! side's Jacobian in closed form ([`ControlledDynamics::rhs_jacobian`]) and the step is an
//! explicit Euler one, the passes take `ẋ`'s dual parts from it by the chain rule,
//! `δẋ = ∂f/∂x δx + ∂f/∂u δu`, instead of evaluating the right-hand side on dual numbers.

use super::cost::CostModel;
use super::dense::{add_columns, gauss_newton_hessian};
use super::integrator::{Integrator, StepScratch, advance, step};
use super::residual::Point;
use super::{DUAL_WIDTH, Dual};
use crate::dynamics::ControlledDynamics;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DMatrixView, DVector, DVectorView};
use std::cell::OnceCell;
use std::sync::Arc;

/// One knot: the dynamics, its discretisation and the cost terms with their weights at this
/// knot. A terminal model has no control and no dynamics step (`x⁺ = x`).
pub struct ActionModel<D: ControlledDynamics> {
    dynamics: Arc<D>,
    costs: Arc<CostModel<D>>,
    integrator: Integrator,
    dt: f64,
    t: f64,
    terminal: bool,
    /// Whether the derivatives are taken in the state's tangent space (`x ⊕ δ`, the next
    /// state's as `x⁺(δ) ⊖ x⁺`), as with the Lie-group step.
    tangent: bool,
    /// (term index, offset in the stacked residual) of the terms weighted at this knot.
    active: Vec<(usize, usize)>,
    /// `√(dt · weight · wᵢ)` (running) or `√(terminal_weight · wᵢ)` per stacked component.
    sqrt_w: Vec<f64>,
}

impl<D: ControlledDynamics> std::fmt::Debug for ActionModel<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActionModel")
            .field("integrator", &self.integrator)
            .field("dt", &self.dt)
            .field("t", &self.t)
            .field("terminal", &self.terminal)
            .field("costs", &self.costs)
            .finish_non_exhaustive()
    }
}

/// What [`ActionModel::calc`] and [`ActionModel::calc_diff`] fill in: the next state, the
/// cost and (after `calc_diff`) `F_x`, `F_u`, `ℓ_x`, `ℓ_u`, `ℓ_xx`, `ℓ_xu`, `ℓ_uu`. Holds
/// its scratch, so evaluations allocate nothing.
pub struct ActionData<D: ControlledDynamics> {
    xnext: DVector<f64>,
    cost: f64,
    /// `[F_x F_u]`, nx × (nx + nu).
    f: DMatrix<f64>,
    /// `[ℓ_x; ℓ_u]`.
    lz: DVector<f64>,
    /// `[[ℓ_xx ℓ_xu]; [ℓ_ux ℓ_uu]]`.
    lzz: DMatrix<f64>,
    /// The stacked residual (unweighted) and `√W r`.
    r: Vec<f64>,
    swr: DVector<f64>,
    /// `(√W ∂r/∂z)ᵀ`, (nx + nu) × m: one column per residual component.
    jrt: DMatrix<f64>,
    /// Scratch of the Gauss–Newton Hessian: one column's nonzero rows.
    rows: Vec<(usize, f64)>,
    s64: StepScratch<f64>,
    ws64: D::Workspace<f64>,
    /// `[∂f/∂x ∂f/∂u]` of the right-hand side, nx × (nx + nu) column-major, where the
    /// dynamics has it in closed form.
    dfdz: Vec<f64>,
    sd: StepScratch<Dual>,
    wsd: D::Workspace<Dual>,
    zd: Vec<Dual>,
    xnd: Vec<Dual>,
    rd: Vec<Dual>,
    /// The seeded tangent vector and the next state's difference (tangent space only).
    dxd: Vec<Dual>,
}

/// The `k`-th derivative component of a dual number (zero for a constant).
#[inline(always)]
fn eps(d: &Dual, k: usize) -> f64 {
    d.eps.0.as_ref().map_or(0.0, |e| e[k])
}

/// `ẋ`'s dual numbers from its value `xdot` and the Jacobian `dfdz` (nx × nz column-major)
/// of the seeded `z = (x, u)`: `δẋ = Σ_j ∂f/∂z_j δz_j`, over the seeded components only.
fn chain_rule(xdot: &[f64], dfdz: &[f64], z: &[Dual], out: &mut [Dual]) {
    let nx = xdot.len();
    let zero = nalgebra::SVector::<f64, DUAL_WIDTH>::zeros();
    for (o, &v) in out.iter_mut().zip(xdot) {
        *o = Dual::new(v, num_dual::Derivative::some(zero));
    }
    for (j, zj) in z.iter().enumerate() {
        let Some(e) = zj.eps.0.as_ref() else { continue };
        let col = &dfdz[j * nx..(j + 1) * nx];
        for (o, &c) in out.iter_mut().zip(col) {
            if c != 0.0
                && let Some(oe) = o.eps.0.as_mut()
            {
                *oe += e * c;
            }
        }
    }
}

impl<D: ControlledDynamics> ActionModel<D> {
    /// A running knot at time `t` of length `dt`.
    pub fn running(
        dynamics: Arc<D>,
        costs: Arc<CostModel<D>>,
        integrator: Integrator,
        t: f64,
        dt: f64,
    ) -> Result<Self> {
        crate::error::check_positive("dt", dt)?;
        Ok(Self::build(dynamics, costs, integrator, t, dt, false))
    }

    /// The terminal knot at time `t`.
    pub fn terminal(dynamics: Arc<D>, costs: Arc<CostModel<D>>, t: f64) -> Self {
        Self::build(dynamics, costs, Integrator::Euler, t, 0.0, true)
    }

    fn build(
        dynamics: Arc<D>,
        costs: Arc<CostModel<D>>,
        integrator: Integrator,
        t: f64,
        dt: f64,
        terminal: bool,
    ) -> Self {
        let mut active = Vec::new();
        let mut sqrt_w = Vec::new();
        for (i, term) in costs.terms.iter().enumerate() {
            let scale = if terminal {
                term.terminal_weight
            } else {
                dt * term.weight
            };
            if scale > 0.0 {
                active.push((i, sqrt_w.len()));
                sqrt_w.extend(term.weights.iter().map(|w| (scale * w).sqrt()));
            }
        }
        ActionModel {
            dynamics,
            costs,
            integrator,
            dt,
            t,
            terminal,
            tangent: integrator == Integrator::EulerSe3,
            active,
            sqrt_w,
        }
    }

    /// State length.
    pub fn nx(&self) -> usize {
        self.dynamics.nx()
    }
    /// Control length (0 for the terminal knot).
    pub fn nu(&self) -> usize {
        if self.terminal { 0 } else { self.dynamics.nu() }
    }
    /// Whether this is the terminal knot.
    pub fn is_terminal(&self) -> bool {
        self.terminal
    }
    /// Whether the derivatives are taken in the state's tangent space (`F_x`, `F_u`, `ℓ_x`, …
    /// with respect to `δ` in `x ⊕ δ`, `F` as `x⁺ ⊖ F(x, u)`); true for the Lie-group Euler step.
    pub fn in_tangent_space(&self) -> bool {
        self.tangent
    }
    /// Sets [`Self::in_tangent_space`] (the terminal knot takes its problem's).
    pub(crate) fn set_tangent_space(&mut self, on: bool) {
        self.tangent = on;
    }
    /// Time at the start of the knot.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Moves the knot to start at `t` (a receding horizon's knots move with the sample time).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }
    /// Length of the knot (0 for the terminal knot).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The dynamics.
    pub fn dynamics(&self) -> &D {
        &self.dynamics
    }
    /// The cost terms.
    pub fn costs(&self) -> &CostModel<D> {
        &self.costs
    }

    /// Adds each cost term's share of the knot's cost in `data` (after [`Self::calc`] or
    /// [`Self::calc_diff`]) to `out[term]` (one entry per term of [`Self::costs`]).
    pub fn add_term_costs(&self, data: &ActionData<D>, out: &mut [f64]) {
        for &(i, off) in &self.active {
            let dim = self.costs.terms[i].residual.dim();
            let swr = &data.swr.as_slice()[off..off + dim];
            out[i] += 0.5 * swr.iter().map(|v| v * v).sum::<f64>();
        }
    }

    /// Fresh data for this model.
    pub fn create_data(&self) -> ActionData<D> {
        let (nx, nu) = (self.nx(), self.nu());
        let nz = nx + nu;
        let m = self.sqrt_w.len();
        let z = Dual::from_re(0.0);
        let mut f = DMatrix::zeros(nx, nz);
        if self.terminal {
            f.fill_with_identity();
        }
        ActionData {
            xnext: DVector::zeros(nx),
            cost: 0.0,
            f,
            lz: DVector::zeros(nz),
            lzz: DMatrix::zeros(nz, nz),
            r: vec![0.0; m],
            swr: DVector::zeros(m),
            jrt: DMatrix::zeros(nz, m),
            rows: Vec::with_capacity(m),
            s64: StepScratch::new(nx),
            ws64: self.dynamics.workspace(),
            dfdz: vec![0.0; nx * nz],
            sd: StepScratch::new(nx),
            wsd: self.dynamics.workspace(),
            zd: vec![z; nz],
            xnd: vec![z; nx],
            rd: vec![z; m],
            dxd: vec![z; nx],
        }
    }

    fn check_input(&self, x: &[f64], u: &[f64]) -> Result<()> {
        if x.len() != self.nx() || u.len() != self.nu() {
            return Err(Error::input(
                "action model",
                format!(
                    "expected a state of length {} and a control of length {}, got {} and {}",
                    self.nx(),
                    self.nu(),
                    x.len(),
                    u.len()
                ),
            ));
        }
        Ok(())
    }

    /// Fills `data.xnext`, the residuals and `data.cost` at `(x, u)` (`u` empty at the
    /// terminal knot).
    pub fn calc(&self, data: &mut ActionData<D>, x: &[f64], u: &[f64]) -> Result<()> {
        self.check_input(x, u)?;
        let dyn_ = &*self.dynamics;
        let d = data;
        if self.terminal {
            d.xnext.as_mut_slice().copy_from_slice(x);
        } else {
            let xn = d.xnext.as_mut_slice();
            step(
                dyn_,
                self.integrator,
                self.t,
                self.dt,
                x,
                u,
                xn,
                &mut d.s64,
                &mut d.ws64,
            )?;
        }
        let p = Point {
            t: self.t,
            x,
            u: (!self.terminal).then_some(u),
            xdot: (!self.terminal).then_some(&d.s64.xdot[..]),
            task: &OnceCell::new(),
        };
        let terms = &self.costs.terms;
        for &(i, off) in &self.active {
            let res = &terms[i].residual;
            res.eval_f64(dyn_, &p, &mut d.r[off..off + res.dim()], &mut d.ws64)?;
        }
        let mut cost = 0.0;
        for ((swr, &r), &sw) in d.swr.iter_mut().zip(&d.r).zip(&self.sqrt_w) {
            *swr = sw * r;
            cost += *swr * *swr;
        }
        d.cost = 0.5 * cost;
        if !d.cost.is_finite() {
            return Err(Error::diverged(format!(
                "cost not finite at t = {} s",
                self.t
            )));
        }
        Ok(())
    }

    /// Fills everything [`Self::calc`] does and the derivatives `F_x`, `F_u`, `ℓ_x`, `ℓ_u`,
    /// `ℓ_xx`, `ℓ_xu`, `ℓ_uu` (Gauss–Newton) at `(x, u)`, exactly, by dual numbers.
    pub fn calc_diff(&self, data: &mut ActionData<D>, x: &[f64], u: &[f64]) -> Result<()> {
        self.check_input(x, u)?;
        let dyn_ = &*self.dynamics;
        let (nx, nu) = (self.nx(), self.nu());
        let nz = nx + nu;
        let d = data;
        let terms = &self.costs.terms;
        let closed_form = !self.terminal && self.integrator.explicit_first_stage() && {
            let (dfdx, dfdu) = d.dfdz.split_at_mut(nx * nx);
            dyn_.rhs_jacobian(self.t, x, u, &mut d.s64.xdot, dfdx, dfdu, &mut d.ws64)?
        };
        for c0 in (0..nz).step_by(DUAL_WIDTH) {
            let width = DUAL_WIDTH.min(nz - c0);
            for (j, (zd, &v)) in d.zd.iter_mut().zip(x.iter().chain(u)).enumerate() {
                *zd = Dual::from_re(v);
                if j >= c0 && j < c0 + width {
                    *zd = zd.derivative(j - c0);
                }
            }
            if self.tangent && c0 < dyn_.manifold_dims() {
                // x ⊕ δ with δ the seeds of the state's directions (plain beyond the manifold)
                for (dx, zd) in d.dxd.iter_mut().zip(&d.zd) {
                    *dx = *zd - zd.re;
                }
                dyn_.integrate_state(x, &d.dxd, &mut d.zd[..nx]);
                // the value parts exactly x (x ⊕ 0 = x up to rounding)
                for (zd, &v) in d.zd.iter_mut().zip(x) {
                    zd.re = v;
                }
            }
            let (xd, ud) = d.zd.split_at(nx);
            if !self.terminal {
                if closed_form {
                    chain_rule(&d.s64.xdot, &d.dfdz, &d.zd, &mut d.sd.xdot);
                } else {
                    dyn_.rhs(self.t, xd, ud, &mut d.sd.xdot, &mut d.wsd)?;
                }
                advance(
                    dyn_,
                    self.integrator,
                    self.t,
                    self.dt,
                    xd,
                    ud,
                    &mut d.xnd,
                    &mut d.sd,
                    &mut d.wsd,
                )?;
            }
            let p = Point {
                t: self.t,
                x: xd,
                u: (!self.terminal).then_some(ud),
                xdot: (!self.terminal).then_some(&d.sd.xdot[..]),
                task: &OnceCell::new(),
            };
            for &(i, off) in &self.active {
                let res = &terms[i].residual;
                res.eval_dual(dyn_, &p, &mut d.rd[off..off + res.dim()], &mut d.wsd)?;
            }
            if !self.terminal {
                let xn = if self.tangent {
                    let xnext = d.xnext.as_mut_slice();
                    for (v, xn) in xnext.iter_mut().zip(&d.xnd) {
                        *v = xn.re;
                    }
                    dyn_.state_difference(xnext, &d.xnd, &mut d.dxd);
                    &d.dxd
                } else {
                    &d.xnd
                };
                for (i, xn) in xn.iter().enumerate() {
                    for k in 0..width {
                        d.f[(i, c0 + k)] = eps(xn, k);
                    }
                }
            }
            for (i, (rd, &sw)) in d.rd.iter().zip(&self.sqrt_w).enumerate() {
                for k in 0..width {
                    d.jrt[(c0 + k, i)] = sw * eps(rd, k);
                }
            }
        }
        if self.terminal {
            d.xnext.as_mut_slice().copy_from_slice(x);
        } else {
            for (v, xn) in d.xnext.iter_mut().zip(&d.xnd) {
                *v = xn.re;
            }
        }
        let mut cost = 0.0;
        for (((swr, r), rd), &sw) in d.swr.iter_mut().zip(&mut d.r).zip(&d.rd).zip(&self.sqrt_w) {
            *r = rd.re;
            *swr = sw * *r;
            cost += *swr * *swr;
        }
        d.cost = 0.5 * cost;
        if !d.cost.is_finite() {
            return Err(Error::diverged(format!(
                "cost not finite at t = {} s",
                self.t
            )));
        }
        d.lz.fill(0.0);
        add_columns(d.lz.as_mut_slice(), d.jrt.as_slice(), nz, d.swr.as_slice());
        gauss_newton_hessian(&d.jrt, &mut d.lzz, &mut d.rows);
        Ok(())
    }
}

impl<D: ControlledDynamics> ActionData<D> {
    /// The next state `x⁺ = F(x, u)` (`x` itself at the terminal knot).
    pub fn xnext(&self) -> &DVector<f64> {
        &self.xnext
    }
    /// The knot's cost.
    pub fn cost(&self) -> f64 {
        self.cost
    }
    /// `√W r`: the stacked residual scaled by the square roots of its weights at this knot
    /// (`cost = ½ ‖√W r‖²`).
    pub fn weighted_residual(&self) -> &[f64] {
        self.swr.as_slice()
    }
    /// The stacked residual of the terms weighted at this knot (unweighted).
    pub fn residual(&self) -> &[f64] {
        &self.r
    }
    /// `∂x⁺/∂x` (identity at the terminal knot).
    pub fn fx(&self) -> DMatrixView<'_, f64> {
        let nx = self.xnext.len();
        self.f.columns(0, nx)
    }
    /// `∂x⁺/∂u`.
    pub fn fu(&self) -> DMatrixView<'_, f64> {
        let nx = self.xnext.len();
        self.f.columns(nx, self.f.ncols() - nx)
    }
    /// `[F_x F_u]`.
    pub(crate) fn fz(&self) -> &DMatrix<f64> {
        &self.f
    }
    /// `ℓ_x`.
    pub fn lx(&self) -> DVectorView<'_, f64> {
        self.lz.rows(0, self.xnext.len())
    }
    /// `ℓ_u`.
    pub fn lu(&self) -> DVectorView<'_, f64> {
        let nx = self.xnext.len();
        self.lz.rows(nx, self.lz.len() - nx)
    }
    /// `[ℓ_x; ℓ_u]`.
    pub(crate) fn lz(&self) -> &DVector<f64> {
        &self.lz
    }
    /// `ℓ_xx`.
    pub fn lxx(&self) -> DMatrixView<'_, f64> {
        let nx = self.xnext.len();
        self.lzz.view((0, 0), (nx, nx))
    }
    /// `ℓ_xu`.
    pub fn lxu(&self) -> DMatrixView<'_, f64> {
        let nx = self.xnext.len();
        let nu = self.lz.len() - nx;
        self.lzz.view((0, nx), (nx, nu))
    }
    /// `ℓ_uu`.
    pub fn luu(&self) -> DMatrixView<'_, f64> {
        let nx = self.xnext.len();
        let nu = self.lz.len() - nx;
        self.lzz.view((nx, nx), (nu, nu))
    }
    /// The full Hessian `[[ℓ_xx ℓ_xu]; [ℓ_ux ℓ_uu]]`.
    pub(crate) fn lzz(&self) -> &DMatrix<f64> {
        &self.lzz
    }
}
