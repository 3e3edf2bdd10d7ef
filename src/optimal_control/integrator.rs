//! Discretisation of the continuous dynamics over one knot: semi-implicit Euler on the
//! coordinates or on the configuration's Lie group (as Crocoddyl's
//! `IntegratedActionModelEuler`) and classical RK4, written once for any scalar so
//! that the step's Jacobians come exactly from dual numbers.

use crate::dynamics::ControlledDynamics;
use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// The one-step map `x⁺ = F(x, u)` of a knot of length `dt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: `ν⁺ = ν + dt ν̇`, `q⁺ = q + dt V(q) ν⁺`, further
    /// states explicit `z⁺ = z + dt ż`.
    #[default]
    Euler,
    /// Semi-implicit Euler on the configuration's Lie group, as Crocoddyl's
    /// `IntegratedActionModelEuler` over Pinocchio: `ν⁺ = ν + dt ν̇`, `q⁺ = q ⊕ dt ν⁺` (for the
    /// plant the base pose times the SE(3) exponential of the body twist `dt ν⁺`), further
    /// states explicit.
    EulerSe3,
    /// Semi-implicit Euler whose velocity increment is implicit in the contact forces'
    /// velocity dependence (friction and normal damping, by
    /// [`ControlledDynamics::implicit_contact_increment`]): stable for the stiff damping of a
    /// sticking friction at any knot length, the friction within its Coulomb bound; otherwise
    /// as [`Integrator::Euler`].
    EulerImplicitContact,
    /// Classical fourth-order Runge–Kutta on the whole state, the control held over the knot.
    Rk4,
}

impl Integrator {
    /// Parses `"euler"`, `"euler_se3"`, `"euler_implicit_contact"` or `"rk4"`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "euler" => Ok(Integrator::Euler),
            "euler_se3" => Ok(Integrator::EulerSe3),
            "euler_implicit_contact" => Ok(Integrator::EulerImplicitContact),
            "rk4" => Ok(Integrator::Rk4),
            other => Err(Error::input(
                "integrator",
                format!(
                    "expected \"euler\", \"euler_se3\", \"euler_implicit_contact\" or \"rk4\", got {other:?}"
                ),
            )),
        }
    }
}

/// Buffers of one discrete step in scalar `T`.
pub(crate) struct StepScratch<T> {
    /// `ẋ = f(t, x, u)` at the start of the knot (the first stage), kept for the residuals.
    pub(crate) xdot: Vec<T>,
    k: Vec<T>,
    acc: Vec<T>,
    xtmp: Vec<T>,
}

impl<T: Scalar> StepScratch<T> {
    pub(crate) fn new(nx: usize) -> Self {
        let z = vec![T::zero(); nx];
        StepScratch {
            xdot: z.clone(),
            k: z.clone(),
            acc: z.clone(),
            xtmp: z,
        }
    }
}

impl Integrator {
    /// Whether the step reads the right-hand side at the knot's start only, and not the
    /// workspace it left: then [`advance`] can take `ẋ` from elsewhere (its Jacobian in
    /// closed form).
    pub(crate) fn explicit_first_stage(self) -> bool {
        matches!(self, Integrator::Euler | Integrator::EulerSe3)
    }
}

#[allow(clippy::too_many_arguments)]
/// One step from `(x, u)` at time `t` into `xnext`; leaves `f(t, x, u)` in `s.xdot`.
pub(crate) fn step<D: ControlledDynamics, T: Scalar>(
    dynamics: &D,
    integrator: Integrator,
    t: f64,
    dt: f64,
    x: &[T],
    u: &[T],
    xnext: &mut [T],
    s: &mut StepScratch<T>,
    ws: &mut D::Workspace<T>,
) -> Result<()> {
    dynamics.rhs(t, x, u, &mut s.xdot, ws)?;
    advance(dynamics, integrator, t, dt, x, u, xnext, s, ws)
}

#[allow(clippy::too_many_arguments)]
/// The rest of [`step`] from `ẋ = f(t, x, u)` in `s.xdot` (and, for
/// [`Integrator::EulerImplicitContact`], `ws` holding that evaluation).
pub(crate) fn advance<D: ControlledDynamics, T: Scalar>(
    dynamics: &D,
    integrator: Integrator,
    t: f64,
    dt: f64,
    x: &[T],
    u: &[T],
    xnext: &mut [T],
    s: &mut StepScratch<T>,
    ws: &mut D::Workspace<T>,
) -> Result<()> {
    let (nq, nv) = (dynamics.nq(), dynamics.nv());
    let h = T::c(dt);
    match integrator {
        Integrator::Euler => {
            for i in nq..x.len() {
                xnext[i] = x[i] + h * s.xdot[i];
            }
            let (qn, rest) = xnext.split_at_mut(nq);
            dynamics.configuration_rate(&x[..nq], &rest[..nv], &mut s.k[..nq], ws);
            for i in 0..nq {
                qn[i] = x[i] + h * s.k[i];
            }
        }
        Integrator::EulerImplicitContact => {
            for i in nq + nv..x.len() {
                xnext[i] = x[i] + h * s.xdot[i];
            }
            let dv = &mut s.acc[..nv];
            for (d, &a) in dv.iter_mut().zip(&s.xdot[nq..nq + nv]) {
                *d = h * a;
            }
            dynamics.implicit_contact_increment(x, dt, dv, ws)?;
            for i in 0..nv {
                xnext[nq + i] = x[nq + i] + s.acc[i];
            }
            let (qn, rest) = xnext.split_at_mut(nq);
            dynamics.configuration_rate(&x[..nq], &rest[..nv], &mut s.k[..nq], ws);
            for i in 0..nq {
                qn[i] = x[i] + h * s.k[i];
            }
        }
        Integrator::EulerSe3 => {
            for i in nq..x.len() {
                xnext[i] = x[i] + h * s.xdot[i];
            }
            let (qn, rest) = xnext.split_at_mut(nq);
            dynamics.integrate_configuration(&x[..nq], &rest[..nv], dt, qn, ws);
        }
        Integrator::Rk4 => {
            let half = T::c(0.5 * dt);
            s.acc.copy_from_slice(&s.xdot);
            for (i, xt) in s.xtmp.iter_mut().enumerate() {
                *xt = x[i] + half * s.xdot[i];
            }
            let stages = [(0.5, 0.5, 2.0), (0.5, 1.0, 2.0), (1.0, 0.0, 1.0)];
            for (c, next, weight) in stages {
                dynamics.rhs(t + c * dt, &s.xtmp, u, &mut s.k, ws)?;
                let (w, a) = (T::c(weight), T::c(next * dt));
                for (i, &xi) in x.iter().enumerate() {
                    s.acc[i] += w * s.k[i];
                    s.xtmp[i] = xi + a * s.k[i];
                }
            }
            let sixth = T::c(dt / 6.0);
            for i in 0..x.len() {
                xnext[i] = x[i] + sixth * s.acc[i];
            }
        }
    }
    Ok(())
}
