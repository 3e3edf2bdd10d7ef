//! The contact law (paper eq. 18 with damping and regularised friction) shared by every
//! surface, and its force on a point, generic over the scalar type.

use std::ops::Mul;

use nalgebra::Vector3;

use super::wall::Wall;
use crate::error::{Error, Result, check_non_negative as non_negative};
use crate::scalar::Scalar;

/// Default regularisation speed of the Coulomb friction (m/s): below about this tangential
/// speed the friction force grows linearly instead of jumping.
pub const DEFAULT_FRICTION_VELOCITY: f64 = 0.01;

/// A surface's action on a contact point at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<T: Scalar> {
    /// Force of the surface on the point (N, world axes): normal push plus friction.
    pub force: Vector3<T>,
    /// Force-sensor reading f ≥ 0 (N): the magnitude of the normal force, which is what the
    /// point pushes on the surface with.
    pub normal_force: T,
    /// Penetration depth (m): minus the signed distance, negative outside the surface.
    pub depth: T,
    /// Whether the point is inside the surface (depth > 0).
    pub in_contact: bool,
}

/// Stiffness `k_e`, normal damping `d` and regularised Coulomb friction `mu`, `v_eps`: how
/// a surface pushes back on a point inside it, whatever the surface's shape.
///
/// Fields are private so that a law always holds validated values; build with
/// [`ContactLaw::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    stiffness: f64,
    damping: f64,
    friction: f64,
    friction_velocity: f64,
}

impl ContactLaw {
    /// A frictionless, undamped law of stiffness `k_e ≥ 0` (N/m); errors name `stiffness`.
    pub fn new(stiffness: f64) -> Result<Self> {
        non_negative("stiffness", stiffness)?;
        Ok(Self {
            stiffness,
            damping: 0.0,
            friction: 0.0,
            friction_velocity: DEFAULT_FRICTION_VELOCITY,
        })
    }

    /// The same law (damping and friction kept) with stiffness `k_e ≥ 0` (N/m).
    pub fn with_stiffness(mut self, stiffness: f64) -> Result<Self> {
        non_negative("stiffness", stiffness)?;
        self.stiffness = stiffness;
        Ok(self)
    }

    /// The same law with normal damping `d ≥ 0` (N·s/m).
    pub fn with_damping(mut self, damping: f64) -> Result<Self> {
        non_negative("damping", damping)?;
        self.damping = damping;
        Ok(self)
    }

    /// The same law with Coulomb friction coefficient `mu ≥ 0`, regularised below the
    /// tangential speed `v_eps > 0` (m/s; [`DEFAULT_FRICTION_VELOCITY`] is a sensible choice).
    pub fn with_friction(mut self, mu: f64, v_eps: f64) -> Result<Self> {
        non_negative("friction", mu)?;
        if !(v_eps.is_finite() && v_eps > 0.0) {
            return Err(Error::input(
                "friction_velocity",
                format!("must be finite and > 0, got {v_eps}"),
            ));
        }
        self.friction = mu;
        self.friction_velocity = v_eps;
        Ok(self)
    }

    /// Stiffness k_e (N/m).
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }
    /// Normal damping d (N·s/m).
    pub fn damping(&self) -> f64 {
        self.damping
    }
    /// Coulomb friction coefficient mu.
    pub fn friction(&self) -> f64 {
        self.friction
    }
    /// Friction regularisation speed v_eps (m/s).
    pub fn friction_velocity(&self) -> f64 {
        self.friction_velocity
    }

    /// The force on a point at penetration `depth` behind a surface whose outward unit
    /// normal there is `n`, moving with the velocity `velocity()` (called only when the
    /// force depends on it: in contact, with damping or friction).
    ///
    /// While `depth > 0` the normal force is `f = max(0, k_e·depth − d·(v·n))` along n
    /// (paper eq. 18 plus damping that may slow the point but never pulls it in), and
    /// friction opposes the tangential velocity `v_t = v − (v·n) n` with
    /// `−mu f v_t / sqrt(|v_t|² + v_eps²)`: magnitude `mu f` when sliding fast, smooth (so the
    /// right-hand side stays Lipschitz and differentiable) near sticking. Zero outside.
    /// Comparisons use the real part; a clamped force is a constant zero. The normal's entries
    /// are `f64` for a constant normal (cheaper products) or `T` for one that varies.
    #[inline(always)]
    pub fn force<T, N>(
        &self,
        depth: T,
        n: &[N; 3],
        velocity: impl FnOnce() -> Vector3<T>,
    ) -> Contact<T>
    where
        T: Scalar + Mul<N, Output = T>,
        N: Copy,
    {
        let zero = Contact {
            force: Vector3::zeros(),
            normal_force: T::zero(),
            depth,
            in_contact: false,
        };
        if depth.val() <= 0.0 {
            return zero;
        }
        let mut f_n = depth * self.stiffness;
        let along = |s: T| Vector3::new(s * n[0], s * n[1], s * n[2]);
        let uses_velocity = self.damping > 0.0 || self.friction > 0.0;
        if !uses_velocity && f_n.val() > 0.0 {
            // the paper's spring alone: f = k_e δ along the normal
            return Contact {
                force: along(f_n),
                normal_force: f_n,
                depth,
                in_contact: true,
            };
        }
        let v = if uses_velocity {
            velocity()
        } else {
            Vector3::zeros()
        };
        let v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        if self.damping > 0.0 {
            f_n -= v_n * self.damping;
        }
        if f_n.val() <= 0.0 {
            return Contact {
                in_contact: true,
                ..zero
            };
        }
        let mut force = along(f_n);
        if self.friction > 0.0 {
            let v_t = v - along(v_n);
            let eps = self.friction_velocity;
            let scale = (v_t.dot(&v_t) + T::c(eps * eps)).sqrt();
            force -= v_t * (f_n * self.friction / scale);
        }
        Contact {
            force,
            normal_force: f_n,
            depth,
            in_contact: true,
        }
    }
}

impl ContactLaw {
    /// `∂F/∂v`: the derivative of [`ContactLaw::force`] with respect to the point's velocity
    /// `v` at penetration `depth` behind a surface of constant outward normal `n` (row-major
    /// 3 × 3; zero outside or when the normal force is clamped): the normal damping
    /// `−d n nᵀ` and the regularised friction's
    /// `μ d (v_t / s) nᵀ − μ f (P − v_t v_tᵀ / s²) / s`, with `P = I − n nᵀ` and
    /// `s = √(|v_t|² + v_eps²)`. A stiff damper while the point sticks (`μ f / v_eps`), which
    /// a linearly implicit step needs.
    pub fn velocity_derivative<T: Scalar>(
        &self,
        depth: T,
        n: &[f64; 3],
        v: &Vector3<T>,
    ) -> [[T; 3]; 3] {
        let mut out = [[T::zero(); 3]; 3];
        if depth.val() <= 0.0 {
            return out;
        }
        let v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        let f_n = depth * self.stiffness - v_n * self.damping;
        if f_n.val() <= 0.0 {
            return out;
        }
        let d = self.damping;
        for (i, row) in out.iter_mut().enumerate() {
            for (j, o) in row.iter_mut().enumerate() {
                *o = T::c(-d * n[i] * n[j]);
            }
        }
        if self.friction > 0.0 {
            let mu = self.friction;
            let v_t: [T; 3] = std::array::from_fn(|i| v[i] - v_n * n[i]);
            let eps = self.friction_velocity;
            let s2 = v_t[0] * v_t[0] + v_t[1] * v_t[1] + v_t[2] * v_t[2] + T::c(eps * eps);
            let s = s2.sqrt();
            let g = f_n * mu / s;
            for (i, row) in out.iter_mut().enumerate() {
                for (j, o) in row.iter_mut().enumerate() {
                    let p = if i == j { 1.0 } else { 0.0 } - n[i] * n[j];
                    *o += v_t[i] * (T::c(mu * d * n[j]) / s) - g * (T::c(p) - v_t[i] * v_t[j] / s2);
                }
            }
        }
        out
    }
}

impl Wall {
    /// Contact force on a tip at world position `tip` moving with world velocity
    /// `tip_velocity`: [`ContactLaw::force`] at the wall's penetration, along its normal.
    pub fn contact<T: Scalar>(&self, tip: &Vector3<T>, tip_velocity: &Vector3<T>) -> Contact<T> {
        self.contact_by(tip, || *tip_velocity)
    }

    /// [`Wall::contact`] with the tip velocity computed by `tip_velocity` only when the force
    /// depends on it (in contact, with damping or friction): the closed loop's right-hand side
    /// then skips the velocity kinematics for the paper's wall.
    #[inline(always)]
    pub fn contact_by<T: Scalar>(
        &self,
        tip: &Vector3<T>,
        tip_velocity: impl FnOnce() -> Vector3<T>,
    ) -> Contact<T> {
        // the normal stays f64: f64 × dual products are cheaper than dual × dual
        self.law()
            .force(self.penetration(tip), &self.normal(), tip_velocity)
    }
}
