//! Box-FDDP: feasibility-driven differential dynamic programming with control bounds
//! (Mastalli et al., "Crocoddyl", ICRA 2020, Algorithm 1 and §V; the bounds through the
//! box-QP of Tassa, Mansard and Todorov, ICRA 2014, as Crocoddyl's `SolverBoxFDDP`).
//!
//! The trajectory is multiple-shooting: the states `x_k` need not be a rollout, the gaps
//! `f_0 = x̂_0 − x_0`, `f_{k+1} = F(x_k, u_k) − x_{k+1}` enter the backward pass
//! (`V_x ← V_x + V_xx f`) and the forward pass closes a fraction `α` of them
//! (`x̂_k = F(x̂_{k−1}, û_{k−1}) − (1 − α) f_k`), so a full step makes the trajectory
//! feasible. The backward pass solves the box-QP in `δu` at each knot (Levenberg–Marquardt
//! regularisation `Q_uu + μ I`), giving `δu = α k + K δx`; the line search backtracks
//! `α = 1, ½, …, 2⁻⁹` on FDDP's expected improvement `ΔJ(α) = α (d₁ + ½ α d₂)` (the paper's
//! eq. 17, with the gap terms). Controls are clamped to their bounds in the forward pass, so
//! they hold exactly. Every buffer is allocated at construction: an iteration allocates
//! nothing.

use super::action::ActionData;
use super::box_qp::BoxQp;
use super::dense::{
    add_columns, add_symmetric_tn, aligned_start, col, col_mut, from, mirror_lower, symmetric_mul,
    transpose_into,
};
use super::problem::{ProblemData, ShootingProblem};
use crate::dynamics::ControlledDynamics;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

/// The gap terms of the expected improvement at one knot: `d₁ −= V_xᵀ f`, `d₂ += fᵀ V_xx f`.
fn gap_terms(
    vxx: &DMatrix<f64>,
    vx: &DVector<f64>,
    f: &DVector<f64>,
    scratch: &mut DVector<f64>,
    dg: &mut f64,
    dq: &mut f64,
) {
    scratch.gemv(1.0, vxx, f, 0.0);
    *dg -= vx.dot(f);
    *dq += f.dot(scratch);
}

/// The feedback gains `K_f = −(Q_uu + μ I)_ff⁻¹ Q_ux,f` on the box-QP's free rows, zero on
/// the clamped ones, from the QP's kept factor: into `gains` (nu × nx) and `kt = Kᵀ`.
fn feedback_gains(
    qp: &BoxQp,
    qzz: &DMatrix<f64>,
    rows: &mut [f64],
    kt: &mut DMatrix<f64>,
    gains: &mut DMatrix<f64>,
) {
    let nx = gains.ncols();
    let free = qp.free();
    let b = &mut rows[..free.len() * nx];
    for (row, &i) in b.chunks_exact_mut(nx).zip(free) {
        // row i of Q_ux is column i of Q_xu (Q_zz is symmetric)
        row.copy_from_slice(col(qzz, nx + i, 0, nx));
    }
    qp.solve_free_rows(b, nx);
    kt.fill(0.0);
    for (row, &i) in b.chunks_exact(nx).zip(free) {
        for (k, &v) in col_mut(kt, i, 0, nx).iter_mut().zip(row) {
            *k = -v;
        }
    }
    transpose_into(kt, gains);
}

/// `V_x += Kᵀ g (+ Q_xu k)`, with `vx` holding `Q_x`, from `Q_zz` and `kt = Kᵀ`.
fn value_gradient(
    vx: &mut DVector<f64>,
    qzz: &DMatrix<f64>,
    kt: &DMatrix<f64>,
    g: &[f64],
    k: Option<&[f64]>,
) {
    let nx = vx.len();
    add_columns(vx.as_mut_slice(), kt.as_slice(), nx, g);
    if let Some(k) = k {
        add_columns(vx.as_mut_slice(), from(qzz, 0, nx), qzz.nrows(), k);
    }
}

/// `T = Q_uu K + Q_ux` (nu × nx), from `Q_zz` and the gains `K`.
fn quu_k_plus_qux(tk: &mut DMatrix<f64>, qzz: &DMatrix<f64>, gains: &DMatrix<f64>) {
    let (nu, nx) = tk.shape();
    for j in 0..nx {
        let tj = col_mut(tk, j, 0, nu);
        tj.copy_from_slice(col(qzz, j, nx, nu));
        add_columns(tj, from(qzz, nx, nx), nx + nu, col(gains, j, 0, nu));
    }
}

/// `V_xx = Q_xx + Q_xu K (+ Kᵀ T)`, symmetric: its lower triangle from `Q_zz`, the gains `K`,
/// `kt = Kᵀ` and `T` (nu × nx, see [`quu_k_plus_qux`]), then mirrored.
fn value_hessian(
    vxx: &mut DMatrix<f64>,
    qzz: &DMatrix<f64>,
    gains: &DMatrix<f64>,
    kt: &DMatrix<f64>,
    tk: Option<&DMatrix<f64>>,
) {
    let (nu, nx) = gains.shape();
    for j in 0..nx {
        let lo = aligned_start(j, nx);
        let vj = col_mut(vxx, j, lo, nx - lo);
        vj.copy_from_slice(col(qzz, j, lo, nx - lo));
        add_columns(vj, from(qzz, lo, nx), nx + nu, col(gains, j, 0, nu));
        if let Some(tk) = tk {
            add_columns(vj, from(kt, lo, 0), nx, col(tk, j, 0, nu));
        }
    }
    mirror_lower(vxx);
}

/// `μ` raised by the factor (from at least `1e-9`, so that a zero `μ` can grow).
fn increase(reg: f64, opts: &FddpOptions) -> f64 {
    (reg * opts.regularization_factor)
        .max(opts.regularization_min)
        .max(1e-9)
        .min(opts.regularization_max)
}

/// `μ` after a step of length `accepted`: lowered after a long step, raised after a failed
/// or tiny one.
fn adapt(reg: f64, accepted: f64, opts: &FddpOptions) -> f64 {
    if accepted > 0.5 {
        (reg / opts.regularization_factor).max(opts.regularization_min)
    } else if accepted <= 0.01 {
        increase(reg, opts)
    } else {
        reg
    }
}

/// Settings of [`BoxFddp`]; the defaults are Crocoddyl's.
#[derive(Debug, Clone, PartialEq)]
pub struct FddpOptions {
    /// Largest number of iterations (backward pass and line search).
    pub max_iterations: usize,
    /// Converged when the trajectory is feasible and the expected improvement of a full
    /// step, `|d₁ + ½ d₂|`, is below this.
    pub tolerance: f64,
    /// Initial Levenberg–Marquardt regularisation `μ` of `Q_uu`.
    pub regularization_init: f64,
    /// Smallest `μ` (it decreases after full steps).
    pub regularization_min: f64,
    /// Largest `μ`: reaching it stops the solver.
    pub regularization_max: f64,
    /// Factor by which `μ` grows (after failed or tiny steps) and shrinks (after full ones).
    pub regularization_factor: f64,
    /// Armijo fraction: a step is accepted when the actual decrease exceeds this share of
    /// the expected one.
    pub accept_step: f64,
    /// Where the step is expected to raise the cost (closing gaps), a step is accepted while
    /// the rise stays below this multiple of the expected one.
    pub accept_negative_step: f64,
    /// Gaps below this (largest component) make the trajectory feasible.
    pub gap_tolerance: f64,
}

impl Default for FddpOptions {
    fn default() -> Self {
        FddpOptions {
            max_iterations: 200,
            tolerance: 1e-9,
            regularization_init: 1e-9,
            regularization_min: 1e-9,
            regularization_max: 1e9,
            regularization_factor: 10.0,
            accept_step: 0.1,
            accept_negative_step: 2.0,
            gap_tolerance: 1e-12,
        }
    }
}

/// Why [`BoxFddp::solve`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Feasible and the expected improvement below the tolerance.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// The regularisation reached its largest value (no descent found).
    RegularizationLimit,
}

impl StopReason {
    /// The name used in reports (`"converged"`, `"max_iterations"`, `"regularization_limit"`).
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::RegularizationLimit => "regularization_limit",
        }
    }
}

/// One iteration of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// Cost after the iteration.
    pub cost: f64,
    /// Largest component of the projected gradient `Q_u` over the knots, before the step.
    pub gradient: f64,
    /// Expected improvement of a full step, `d₁ + ½ d₂`, before the step.
    pub expected_improvement: f64,
    /// Accepted step length, 0 if none was.
    pub step: f64,
    /// Regularisation `μ` of this iteration's backward pass.
    pub regularization: f64,
    /// Largest gap component before the step.
    pub gap: f64,
    /// Wall time of the iteration, s.
    pub time_s: f64,
}

/// The outcome of [`BoxFddp::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Why the solver stopped.
    pub stop_reason: StopReason,
    /// Iterations taken (backward pass and line search each).
    pub iterations: usize,
    /// Total cost of the final trajectory.
    pub cost: f64,
    /// Expected improvement of a full step at the final trajectory.
    pub expected_improvement: f64,
    /// Largest projected-gradient component at the final trajectory.
    pub gradient: f64,
    /// Largest gap component of the final trajectory (0 when feasible).
    pub gap: f64,
    /// Wall time of the solve, s.
    pub solve_time_s: f64,
}

/// The derivative pass over all knots (serial or parallel).
type Derivatives<D> =
    fn(&ShootingProblem<D>, &mut ProblemData<D>, &[DVector<f64>], &[DVector<f64>]) -> Result<f64>;

/// The Box-FDDP solver of a [`ShootingProblem`]: owns the problem, its data, the trajectory
/// and the backward-pass quantities.
pub struct BoxFddp<D: ControlledDynamics> {
    problem: ShootingProblem<D>,
    derivatives: Derivatives<D>,
    data: ProblemData<D>,
    /// Settings; may be changed between solves.
    pub options: FddpOptions,
    xs: Vec<DVector<f64>>,
    us: Vec<DVector<f64>>,
    xs_try: Vec<DVector<f64>>,
    us_try: Vec<DVector<f64>>,
    fs: Vec<DVector<f64>>,
    vx: Vec<DVector<f64>>,
    vxx: Vec<DMatrix<f64>>,
    qz: Vec<DVector<f64>>,
    qzz: Vec<DMatrix<f64>>,
    k: Vec<DVector<f64>>,
    gains: Vec<DMatrix<f64>>,
    // scratch
    vf: DMatrix<f64>,
    /// `Fᵀ` of the knot, (nx + nu) × nx.
    ft: DMatrix<f64>,
    /// `Kᵀ` of the knot, nx × nu.
    kt: DMatrix<f64>,
    /// The gains' right-hand sides by rows, nu · nx.
    rows: Vec<f64>,
    tmp_ux: DMatrix<f64>,
    tmp_u: DVector<f64>,
    quuk: DVector<f64>,
    dx: DVector<f64>,
    vdx: DVector<f64>,
    lb_du: Vec<f64>,
    ub_du: Vec<f64>,
    qp: BoxQp,
    cost: f64,
    feasible: bool,
    gap: f64,
    dg: f64,
    dq: f64,
    gradient: f64,
    history: Vec<Iteration>,
}

impl<D: ControlledDynamics> std::fmt::Debug for BoxFddp<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BoxFddp")
            .field("problem", &self.problem)
            .field("options", &self.options)
            .field("cost", &self.cost)
            .finish_non_exhaustive()
    }
}

impl<D: ControlledDynamics> BoxFddp<D> {
    /// A solver of `problem` with the initial guess `x_k = x0`, `u_k = 0` clamped to the
    /// bounds (see [`Self::set_initial_guess`]).
    pub fn new(problem: ShootingProblem<D>, options: FddpOptions) -> Self {
        let (n, nx, nu) = (problem.knots(), problem.nx(), problem.nu());
        let nz = nx + nu;
        let data = problem.create_data();
        let vx = |m| vec![DVector::zeros(m); n + 1];
        let (lb, ub) = problem.control_bounds();
        let u0 = DVector::from_fn(nu, |i, _| 0.0f64.min(ub[i]).max(lb[i]));
        let xs = vec![problem.x0().clone(); n + 1];
        let us = vec![u0; n];
        BoxFddp {
            data,
            derivatives: ShootingProblem::calc_diff,
            options,
            xs_try: xs.clone(),
            us_try: us.clone(),
            xs,
            us,
            fs: vx(nx),
            vx: vx(nx),
            vxx: vec![DMatrix::zeros(nx, nx); n + 1],
            qz: vec![DVector::zeros(nz); n],
            qzz: vec![DMatrix::zeros(nz, nz); n],
            k: vec![DVector::zeros(nu); n],
            gains: vec![DMatrix::zeros(nu, nx); n],
            vf: DMatrix::zeros(nx, nz),
            ft: DMatrix::zeros(nz, nx),
            kt: DMatrix::zeros(nx, nu),
            rows: vec![0.0; nu * nx],
            tmp_ux: DMatrix::zeros(nu, nx),
            tmp_u: DVector::zeros(nu),
            quuk: DVector::zeros(nu),
            dx: DVector::zeros(nx),
            vdx: DVector::zeros(nx),
            lb_du: vec![0.0; nu],
            ub_du: vec![0.0; nu],
            qp: BoxQp::new(nu),
            cost: f64::NAN,
            feasible: false,
            gap: f64::NAN,
            dg: 0.0,
            dq: 0.0,
            gradient: f64::NAN,
            history: Vec::with_capacity(1),
            problem,
        }
    }

    /// The problem.
    pub fn problem(&self) -> &ShootingProblem<D> {
        &self.problem
    }
    /// The problem, mutably (e.g. [`ShootingProblem::set_x0`] between receding-horizon solves).
    pub fn problem_mut(&mut self) -> &mut ShootingProblem<D> {
        self.feasible = false;
        &mut self.problem
    }
    /// The states `x_0 … x_N`.
    pub fn xs(&self) -> &[DVector<f64>] {
        &self.xs
    }
    /// The controls `u_0 … u_{N−1}`.
    pub fn us(&self) -> &[DVector<f64>] {
        &self.us
    }
    /// The feedback gains `K_k` of the last backward pass: `u = u_k + K_k (x − x_k)`.
    pub fn gains(&self) -> &[DMatrix<f64>] {
        &self.gains
    }
    /// The feed-forward steps `k_k` of the last backward pass (`δu = α k + K δx`).
    pub fn feedforward(&self) -> &[DVector<f64>] {
        &self.k
    }
    /// `[Q_x; Q_u]` of the last backward pass per knot (`Q_u`: the control gradient).
    pub fn q_gradient(&self) -> &[DVector<f64>] {
        &self.qz
    }
    /// The Hessian `[[Q_xx Q_xu]; [Q_ux Q_uu]]` (unregularised) of the last backward pass.
    pub fn q_hessian(&self) -> &[DMatrix<f64>] {
        &self.qzz
    }
    /// The per-iteration history of the last solve.
    pub fn history(&self) -> &[Iteration] {
        &self.history
    }
    /// The data of every knot at the last evaluation.
    pub fn data(&self) -> &ProblemData<D> {
        &self.data
    }

    /// Warm start: the states and controls to start from (`N + 1` and `N`); the controls
    /// are clamped to their bounds. The states need not be a rollout (their gaps are closed
    /// by the iterations).
    pub fn set_initial_guess(&mut self, xs: &[DVector<f64>], us: &[DVector<f64>]) -> Result<()> {
        let (n, nx, nu) = (self.problem.knots(), self.problem.nx(), self.problem.nu());
        if xs.len() != n + 1
            || us.len() != n
            || xs.iter().any(|x| x.len() != nx)
            || us.iter().any(|u| u.len() != nu)
        {
            return Err(Error::input(
                "initial guess",
                format!("expected {} states of {nx} and {n} controls of {nu}", n + 1),
            ));
        }
        let (lb, ub) = self.problem.control_bounds();
        for (dst, src) in self.xs.iter_mut().zip(xs) {
            dst.copy_from(src);
        }
        for (dst, src) in self.us.iter_mut().zip(us) {
            for i in 0..nu {
                dst[i] = src[i].min(ub[i]).max(lb[i]);
            }
        }
        self.feasible = false;
        Ok(())
    }

    /// Moves the trajectory `knots` knots ahead for the next receding-horizon step:
    /// `x_k ← x_{k+knots}`, `u_k ← u_{k+knots}`, the last state and control repeated where
    /// the old trajectory ends. Allocates nothing.
    pub fn shift_trajectory(&mut self, knots: usize) {
        let n = self.problem.knots();
        let s = knots.min(n);
        if s == 0 {
            return;
        }
        self.xs.rotate_left(s);
        let (head, tail) = self.xs.split_at_mut(n + 1 - s);
        for x in tail {
            x.copy_from(&head[n - s]);
        }
        self.us.rotate_left(s.min(n));
        if s < n {
            let (head, tail) = self.us.split_at_mut(n - s);
            for u in tail {
                u.copy_from(&head[n - s - 1]);
            }
        }
        self.feasible = false;
    }

    /// Derivatives at the trajectory and its gaps.
    fn calc_diff(&mut self) -> Result<()> {
        self.cost = (self.derivatives)(&self.problem, &mut self.data, &self.xs, &self.us)?;
        if self.feasible {
            for f in &mut self.fs {
                f.fill(0.0);
            }
            self.gap = 0.0;
            return Ok(());
        }
        if self.problem.in_tangent_space() {
            let p = &self.problem;
            p.difference(
                self.xs[0].as_slice(),
                p.x0().as_slice(),
                self.fs[0].as_mut_slice(),
            );
            for (k, d) in self.data.running.iter().enumerate() {
                let (x, f) = (self.xs[k + 1].as_slice(), self.fs[k + 1].as_mut_slice());
                p.difference(x, d.xnext().as_slice(), f);
            }
        } else {
            self.fs[0].copy_from(self.problem.x0());
            self.fs[0] -= &self.xs[0];
            for (k, d) in self.data.running.iter().enumerate() {
                self.fs[k + 1].copy_from(d.xnext());
                self.fs[k + 1] -= &self.xs[k + 1];
            }
        }
        self.gap = self.fs.iter().map(|f| f.amax()).fold(0.0, f64::max);
        if !self.gap.is_finite() {
            return Err(Error::diverged("gaps not finite"));
        }
        if self.gap <= self.options.gap_tolerance {
            self.feasible = true;
        }
        Ok(())
    }

    /// The backward pass with regularisation `reg`; `false` if a `Q_uu` was not positive
    /// definite or a value not finite. Accumulates the expected-improvement terms.
    fn backward_pass(&mut self, reg: f64) -> bool {
        let n = self.problem.knots();
        let (nx, nu) = (self.problem.nx(), self.problem.nu());
        let feasible = self.feasible;
        let use_box = feasible && self.problem.has_control_bounds();
        let tangent = self.problem.in_tangent_space();
        let term = &self.data.terminal;
        self.vxx[n].copy_from(&term.lxx());
        self.vx[n].copy_from(&term.lx());
        let (mut dg, mut dq, mut grad) = (0.0, 0.0, 0.0f64);
        if !feasible {
            self.vx[n].gemv(1.0, &self.vxx[n], &self.fs[n], 1.0);
            gap_terms(
                &self.vxx[n],
                &self.vx[n],
                &self.fs[n],
                &mut self.vdx,
                &mut dg,
                &mut dq,
            );
        }
        for t in (0..n).rev() {
            self.q_function(t);
            if !self.control_step(t, reg, use_box) {
                return false;
            }
            let (qzz, qz, k) = (&self.qzz[t], &self.qz[t], &self.k[t]);
            let quu = qzz.view((nx, nx), (nu, nu));
            let qu = qz.rows(nx, nu);
            // projected gradient and expected improvement
            let (u_lb, u_ub) = self.problem.control_bounds();
            let u = &self.us[t];
            for i in 0..nu {
                let g = qu[i];
                let out = (u[i] <= u_lb[i] && g > 0.0) || (u[i] >= u_ub[i] && g < 0.0);
                if !out {
                    grad = grad.max(g.abs());
                }
            }
            self.quuk.gemv(1.0, &quu, k, 0.0);
            let (vx, vxx) = (&mut self.vx[t], &mut self.vxx[t]);
            vx.copy_from(&qz.rows(0, nx));
            if tangent {
                // as Crocoddyl's Box-FDDP: Q_u without its clamped components,
                // V_x = Q_x + Kᵀ Q_u,f, V_xx = Q_xx + Q_xu K (+ μ I)
                self.tmp_u.copy_from(&qu);
                if use_box {
                    for i in 0..nu {
                        if !self.qp.is_free(i) {
                            self.tmp_u[i] = 0.0;
                        }
                    }
                }
                dg -= self.tmp_u.dot(k);
                dq -= k.dot(&self.quuk);
                value_gradient(vx, qzz, &self.kt, self.tmp_u.as_slice(), None);
                value_hessian(vxx, qzz, &self.gains[t], &self.kt, None);
                for i in 0..nx {
                    vxx[(i, i)] += reg;
                }
            } else {
                dg -= qu.dot(k);
                dq -= k.dot(&self.quuk);
                // value function (Tassa et al. 2012, eq. 11, with the unregularised Q_uu):
                // V_x = Q_x + Kᵀ (Q_u + Q_uu k) + Q_uxᵀ k,
                // V_xx = Q_xx + Kᵀ (Q_uu K + Q_ux) + Q_uxᵀ K
                self.tmp_u.copy_from(&qu);
                self.tmp_u += &self.quuk;
                value_gradient(vx, qzz, &self.kt, self.tmp_u.as_slice(), Some(k.as_slice()));
                quu_k_plus_qux(&mut self.tmp_ux, qzz, &self.gains[t]);
                value_hessian(vxx, qzz, &self.gains[t], &self.kt, Some(&self.tmp_ux));
            }
            if !feasible {
                vx.gemv(1.0, vxx, &self.fs[t], 1.0);
                gap_terms(
                    &self.vxx[t],
                    &self.vx[t],
                    &self.fs[t],
                    &mut self.vdx,
                    &mut dg,
                    &mut dq,
                );
            }
            if !(self.vx[t].amax().is_finite() && self.vxx[t].amax().is_finite()) {
                return false;
            }
        }
        self.dg = dg;
        self.dq = dq;
        self.gradient = grad;
        true
    }

    /// `Q_zz = ℓ_zz + Fᵀ V′_xx F` and `Q_z = ℓ_z + Fᵀ V′_x` of knot `t` (`V′_xx` symmetric).
    fn q_function(&mut self, t: usize) {
        let nz = self.problem.nx() + self.problem.nu();
        let d = &self.data.running[t];
        let f = d.fz();
        transpose_into(f, &mut self.ft);
        symmetric_mul(&mut self.vf, &self.vxx[t + 1], f);
        let qzz = &mut self.qzz[t];
        qzz.copy_from(d.lzz());
        add_symmetric_tn(qzz, &self.ft, &self.vf);
        let qz = &mut self.qz[t];
        qz.copy_from(d.lz());
        let vx = self.vx[t + 1].as_slice();
        add_columns(qz.as_mut_slice(), self.ft.as_slice(), nz, vx);
    }

    /// The control step of knot `t`: the box-QP (`use_box`: feasible and bounded) or the
    /// unconstrained minimiser of `½ δuᵀ (Q_uu + μ I) δu + Q_uᵀ δu`, into `k[t]`, and its
    /// feedback gains; `false` if `Q_uu + μ I` is not positive definite.
    fn control_step(&mut self, t: usize, reg: f64, use_box: bool) -> bool {
        let (nx, nu) = (self.problem.nx(), self.problem.nu());
        let (qzz, qz) = (&self.qzz[t], &self.qz[t]);
        let quu = qzz.view((nx, nx), (nu, nu));
        let qu = qz.rows(nx, nu);
        let solved = if use_box {
            let (u_lb, u_ub) = self.problem.control_bounds();
            let u = &self.us[t];
            for i in 0..nu {
                self.lb_du[i] = u_lb[i] - u[i];
                self.ub_du[i] = u_ub[i] - u[i];
            }
            let (lb, ub, k0) = (&self.lb_du, &self.ub_du, self.k[t].as_slice());
            self.qp.solve(quu, qu.as_slice(), reg, lb, ub, k0)
        } else {
            self.qp.solve_unconstrained(quu, qu.as_slice(), reg)
        };
        if solved.is_err() {
            return false;
        }
        self.k[t].as_mut_slice().copy_from_slice(self.qp.x());
        let (rows, kt) = (&mut self.rows, &mut self.kt);
        feedback_gains(&self.qp, qzz, rows, kt, &mut self.gains[t]);
        true
    }

    /// The forward pass of step `alpha` into `xs_try`, `us_try`; returns the trial cost and
    /// the gap term `Σ fᵀ V_xx (x − x̂)` of the expected improvement.
    fn forward_pass(&mut self, alpha: f64) -> Result<(f64, f64)> {
        let n = self.problem.knots();
        let nu = self.problem.nu();
        let close = self.feasible || alpha == 1.0;
        let (u_lb, u_ub) = self.problem.control_bounds();
        let tangent = self.problem.in_tangent_space();
        let mut cost = 0.0;
        let mut dv = 0.0;
        for t in 0..=n {
            let xt = &mut self.xs_try[t];
            let xnext = if t == 0 {
                self.problem.x0()
            } else {
                self.data.running[t - 1].xnext()
            };
            if tangent {
                // x̂ = F ⊕ (α − 1) f, dx = x̂ ⊖ x
                if close {
                    xt.copy_from(xnext);
                } else {
                    self.vdx.copy_from(&self.fs[t]);
                    self.vdx *= alpha - 1.0;
                    self.problem.integrate(
                        xnext.as_slice(),
                        self.vdx.as_slice(),
                        xt.as_mut_slice(),
                    );
                }
                let (x, dx) = (self.xs[t].as_slice(), self.dx.as_mut_slice());
                self.problem.difference(x, xt.as_slice(), dx);
            } else {
                xt.copy_from(xnext);
                if !close {
                    xt.axpy(alpha - 1.0, &self.fs[t], 1.0);
                }
                // dx = x̂ − x
                self.dx.copy_from(xt);
                self.dx -= &self.xs[t];
            }
            if !self.feasible {
                self.vdx.gemv(1.0, &self.vxx[t], &self.dx, 0.0);
                dv += self.fs[t].dot(&self.vdx);
            }
            if t == n {
                break;
            }
            let ut = &mut self.us_try[t];
            ut.copy_from(&self.us[t]);
            ut.axpy(alpha, &self.k[t], 1.0);
            ut.gemv(1.0, &self.gains[t], &self.dx, 1.0);
            for i in 0..nu {
                ut[i] = ut[i].min(u_ub[i]).max(u_lb[i]);
            }
            let d = &mut self.data.running[t];
            self.problem.running()[t].calc(d, xt.as_slice(), ut.as_slice())?;
            cost += d.cost();
            if !d.xnext().amax().is_finite() {
                return Err(Error::diverged("forward pass not finite"));
            }
        }
        let term = &mut self.data.terminal;
        self.problem
            .terminal()
            .calc(term, self.xs_try[n].as_slice(), &[])?;
        cost += term.cost();
        if !cost.is_finite() {
            return Err(Error::diverged("forward pass cost not finite"));
        }
        Ok((cost, dv))
    }
}

impl<D: ControlledDynamics> BoxFddp<D>
where
    ActionData<D>: Send,
{
    /// Evaluates the knots' derivatives in parallel (rayon) or serially (the default).
    pub fn set_parallel(&mut self, parallel: bool) {
        self.derivatives = if parallel {
            ShootingProblem::calc_diff_parallel
        } else {
            ShootingProblem::calc_diff
        };
    }
}

impl<D: ControlledDynamics> BoxFddp<D> {
    /// Backtracking line search `α = 1, ½, …, 2⁻⁹` on the expected improvement of the last
    /// backward pass; takes the first acceptable step and returns its length (0: none).
    fn line_search(&mut self, opts: &FddpOptions) -> f64 {
        for alpha in (0..10).map(|i| 0.5f64.powi(i)) {
            let Ok((cost_try, dv)) = self.forward_pass(alpha) else {
                continue;
            };
            let d1 = self.dg + dv;
            let d2 = self.dq - 2.0 * dv;
            let expected = alpha * (d1 + 0.5 * alpha * d2);
            let actual = self.cost - cost_try;
            let small = d1.abs() < 1e-12;
            let ok = if expected >= 0.0 {
                small || actual > opts.accept_step * expected
            } else {
                small || actual > opts.accept_negative_step * expected
            };
            if ok {
                std::mem::swap(&mut self.xs, &mut self.xs_try);
                std::mem::swap(&mut self.us, &mut self.us_try);
                self.feasible = self.feasible || alpha == 1.0;
                self.cost = cost_try;
                return alpha;
            }
        }
        0.0
    }

    /// At most `iterations` iterations (derivatives, backward pass, line search) from the
    /// current trajectory, as a receding-horizon controller runs them (Crocoddyl's
    /// `solve(maxiter = n)`): no derivative pass after the last step, so the feedback gains
    /// ([`Self::gains`]) are those of the last backward pass, the one whose step was taken.
    /// Returns why it stopped (`MaxIterations` when it used them all) and the iterations.
    pub fn iterate(&mut self, iterations: usize) -> Result<(StopReason, usize)> {
        let opts = self.options.clone();
        let mut reg = opts.regularization_init;
        let mut recalc = true;
        for i in 0..iterations {
            if recalc {
                self.calc_diff()?;
            }
            while !self.backward_pass(reg) {
                reg = increase(reg, &opts);
                if reg >= opts.regularization_max {
                    return Ok((StopReason::RegularizationLimit, i));
                }
            }
            if self.feasible && (self.dg + 0.5 * self.dq).abs() < opts.tolerance {
                return Ok((StopReason::Converged, i));
            }
            let accepted = self.line_search(&opts);
            recalc = accepted > 0.0;
            reg = adapt(reg, accepted, &opts);
        }
        Ok((StopReason::MaxIterations, iterations))
    }

    /// Solves from the current trajectory (the initial guess, or the last solution: a warm
    /// start). Errors only when the dynamics or costs fail at an accepted trajectory.
    pub fn solve(&mut self) -> Result<SolveReport> {
        let start = Instant::now();
        let opts = self.options.clone();
        let mut reg = opts.regularization_init;
        self.history.clear();
        self.history.reserve(opts.max_iterations);
        let mut recalc = true;
        let mut iterations = 0;
        let stop_reason = loop {
            let t0 = Instant::now();
            if recalc {
                self.calc_diff()?;
            }
            // backward pass, raising μ until every Q_uu + μ I is positive definite
            let mut reached_limit = false;
            while !self.backward_pass(reg) {
                reg = increase(reg, &opts);
                if reg >= opts.regularization_max {
                    reached_limit = true;
                    break;
                }
            }
            if reached_limit {
                break StopReason::RegularizationLimit;
            }
            let expected = self.dg + 0.5 * self.dq;
            if self.feasible && expected.abs() < opts.tolerance {
                break StopReason::Converged;
            }
            if iterations >= opts.max_iterations {
                break StopReason::MaxIterations;
            }
            iterations += 1;
            let (gap, gradient, reg_used) = (self.gap, self.gradient, reg);
            let accepted = self.line_search(&opts);
            recalc = accepted > 0.0;
            reg = adapt(reg, accepted, &opts);
            self.history.push(Iteration {
                cost: self.cost,
                gradient,
                expected_improvement: expected,
                step: accepted,
                regularization: reg_used,
                gap,
                time_s: t0.elapsed().as_secs_f64(),
            });
            if reg >= opts.regularization_max {
                break StopReason::RegularizationLimit;
            }
        };
        Ok(SolveReport {
            stop_reason,
            iterations,
            cost: self.cost,
            expected_improvement: self.dg + 0.5 * self.dq,
            gradient: self.gradient,
            gap: if self.feasible { 0.0 } else { self.gap },
            solve_time_s: start.elapsed().as_secs_f64(),
        })
    }
}
