//! Small test systems for the optimal-control tests and benchmark: a planar quadrotor with
//! optional first-order motor lag (nonlinear, body-frame velocities, so `q̇ = V(q) ν` depends
//! on `q`), a linear second-order system, and a tip-position residual of the quadrotor.
#![allow(dead_code)]

use muav::error::Result;
use muav::optimal_control::{ControlledDynamics, Point, Residual};
use muav::scalar::Scalar;

/// A planar quadrotor: `q = (y, z, θ)`, `ν = (v_x, v_z, ω)` in the body frame, two thrusts
/// `u` along body z at `∓arm`; with `lag = Some(τ)` the thrusts are states `T` with
/// `Ṫ = (u − T)/τ`.
#[derive(Debug, Clone)]
pub struct PlanarQuadrotor {
    pub mass: f64,
    pub inertia: f64,
    pub arm: f64,
    pub gravity: f64,
    pub lag: Option<f64>,
    pub max_thrust: f64,
}

impl PlanarQuadrotor {
    pub fn new(lag: Option<f64>) -> Self {
        PlanarQuadrotor {
            mass: 1.0,
            inertia: 0.02,
            arm: 0.2,
            gravity: 9.81,
            lag,
            max_thrust: 10.0,
        }
    }
    pub fn hover_thrust(&self) -> f64 {
        0.5 * self.mass * self.gravity
    }
    /// The hover state at `(y, z)`.
    pub fn hover(&self, y: f64, z: f64) -> Vec<f64> {
        let mut x = vec![0.0; self.nx()];
        x[0] = y;
        x[1] = z;
        if self.lag.is_some() {
            x[6] = self.hover_thrust();
            x[7] = self.hover_thrust();
        }
        x
    }
}

impl ControlledDynamics for PlanarQuadrotor {
    type Workspace<T: Scalar> = ();
    fn nx(&self) -> usize {
        if self.lag.is_some() { 8 } else { 6 }
    }
    fn nu(&self) -> usize {
        2
    }
    fn nq(&self) -> usize {
        3
    }
    fn nv(&self) -> usize {
        3
    }
    fn workspace<T: Scalar>(&self) {}
    fn rhs<T: Scalar>(&self, _t: f64, x: &[T], u: &[T], dx: &mut [T], ws: &mut ()) -> Result<()> {
        self.configuration_rate(&x[..3], &x[3..6], &mut dx[..3], ws);
        let (s, c) = (x[2].sin(), x[2].cos());
        let (vx, vz, w) = (x[3], x[4], x[5]);
        let (f1, f2) = match self.lag {
            Some(tau) => {
                dx[6] = (u[0] - x[6]) / tau;
                dx[7] = (u[1] - x[7]) / tau;
                (x[6], x[7])
            }
            None => (u[0], u[1]),
        };
        let g = T::c(self.gravity);
        dx[3] = -g * s + w * vz;
        dx[4] = (f1 + f2) / self.mass - g * c - w * vx;
        dx[5] = (f2 - f1) * (self.arm / self.inertia);
        Ok(())
    }
    fn configuration_rate<T: Scalar>(&self, q: &[T], nu: &[T], qdot: &mut [T], _: &mut ()) {
        let (s, c) = (q[2].sin(), q[2].cos());
        qdot[0] = c * nu[0] - s * nu[1];
        qdot[1] = s * nu[0] + c * nu[1];
        qdot[2] = nu[2];
    }
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![self.max_thrust; 2])
    }
}

/// The world position of a point `length` below the quadrotor's centre, against a target.
#[derive(Debug, Clone)]
pub struct TipPosition {
    pub length: f64,
    pub target: [f64; 2],
}

impl Residual<PlanarQuadrotor> for TipPosition {
    fn dim(&self) -> usize {
        2
    }
    fn name(&self) -> &str {
        "tip_position"
    }
    fn uses_control(&self) -> bool {
        false
    }
    fn eval<T: Scalar>(
        &self,
        _: &PlanarQuadrotor,
        p: &Point<'_, T>,
        r: &mut [T],
        _: &mut (),
    ) -> Result<()> {
        let (s, c) = (p.x[2].sin(), p.x[2].cos());
        r[0] = p.x[0] + s * self.length - T::c(self.target[0]);
        r[1] = p.x[1] - c * self.length - T::c(self.target[1]);
        Ok(())
    }
}

/// `q̈ = A_q q + A_v q̇ + B u + c` with `q̇ = ν`: linear, so semi-implicit Euler is a linear
/// map, known in closed form (`discrete`).
#[derive(Debug, Clone)]
pub struct LinearSystem {
    pub n: usize,
    pub aq: Vec<f64>,
    pub av: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub nu: usize,
    pub lb: Vec<f64>,
    pub ub: Vec<f64>,
}

impl LinearSystem {
    /// A lightly damped, coupled 2-DoF oscillator with 2 unbounded inputs.
    pub fn oscillator() -> Self {
        LinearSystem {
            n: 2,
            aq: vec![-2.0, 0.5, 0.3, -1.0],
            av: vec![-0.1, 0.05, 0.0, -0.2],
            b: vec![1.0, 0.2, -0.3, 0.8],
            c: vec![0.1, -0.05],
            nu: 2,
            lb: vec![f64::NEG_INFINITY; 2],
            ub: vec![f64::INFINITY; 2],
        }
    }
    /// The semi-implicit Euler map `x⁺ = A x + B u + d` (row-major A: 2n × 2n, B: 2n × nu).
    pub fn discrete(&self, dt: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (n, nu) = (self.n, self.nu);
        let nx = 2 * n;
        let mut a = vec![0.0; nx * nx];
        let mut bd = vec![0.0; nx * nu];
        let mut d = vec![0.0; nx];
        for i in 0..n {
            // ν⁺_i = ν_i + dt (A_q q + A_v ν + B u + c)_i; q⁺_i = q_i + dt ν⁺_i
            for j in 0..n {
                let vq = dt * self.aq[i * n + j];
                let vv = dt * self.av[i * n + j] + if i == j { 1.0 } else { 0.0 };
                a[(n + i) * nx + j] = vq;
                a[(n + i) * nx + n + j] = vv;
                a[i * nx + j] = if i == j { 1.0 } else { 0.0 } + dt * vq;
                a[i * nx + n + j] = dt * vv;
            }
            for j in 0..nu {
                bd[(n + i) * nu + j] = dt * self.b[i * nu + j];
                bd[i * nu + j] = dt * dt * self.b[i * nu + j];
            }
            d[n + i] = dt * self.c[i];
            d[i] = dt * dt * self.c[i];
        }
        (a, bd, d)
    }
}

impl ControlledDynamics for LinearSystem {
    type Workspace<T: Scalar> = ();
    fn nx(&self) -> usize {
        2 * self.n
    }
    fn nu(&self) -> usize {
        self.nu
    }
    fn nq(&self) -> usize {
        self.n
    }
    fn nv(&self) -> usize {
        self.n
    }
    fn workspace<T: Scalar>(&self) {}
    fn rhs<T: Scalar>(&self, _t: f64, x: &[T], u: &[T], dx: &mut [T], _: &mut ()) -> Result<()> {
        let n = self.n;
        for i in 0..n {
            dx[i] = x[n + i];
            let mut a = T::c(self.c[i]);
            for j in 0..n {
                a += x[j] * self.aq[i * n + j] + x[n + j] * self.av[i * n + j];
            }
            for (j, &uj) in u.iter().enumerate() {
                a += uj * self.b[i * self.nu + j];
            }
            dx[n + i] = a;
        }
        Ok(())
    }
    fn configuration_rate<T: Scalar>(&self, _q: &[T], nu: &[T], qdot: &mut [T], _: &mut ()) {
        qdot.copy_from_slice(nu);
    }
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (self.lb.clone(), self.ub.clone())
    }
}
