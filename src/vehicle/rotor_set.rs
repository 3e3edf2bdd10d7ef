//! A multirotor's rotor layout, rotor constants and its precomputed allocation.

use nalgebra::{DMatrix, Matrix4, Vector3};

use super::rotor::{Aero, Rotor, Spin, non_negative, positive};
use crate::error::{Error, Result};

/// Most rotors a [`RotorSet`] may have: the allocation works in fixed arrays of this size so
/// that it allocates nothing on the hot path.
pub const MAX_ROTORS: usize = 8;

/// Paper Table 1: distance from the centre to a rotor axis, L (m).
pub const PAPER_ARM_LENGTH: f64 = 0.225;
/// Paper Table 1: thrust constant k_T (N·s²), Table 1's C_T read directly.
pub const PAPER_K_T: f64 = 1.0792e-5;
/// Paper Table 1: reaction-torque constant k_Q (N·m·s²), Table 1's C_Q read directly.
pub const PAPER_K_Q: f64 = 1.8992e-7;
/// Default rotor speed limit w_max (rad/s).
pub const DEFAULT_W_MAX: f64 = 1000.0;

/// The rotors of a multirotor with thrust `F_i = k_T w_i²` and reaction torque
/// `Q_i = k_Q w_i²`, and the allocation between rotor forces and the body wrench.
///
/// The body wrench is `[U1, tau_x, tau_y, tau_z]`: `U1` the total thrust along body z and
/// `tau` the body torque about the centre of mass,
/// `tau = Σ_i F_i (r_i × a_i + s_i (k_Q/k_T) a_i)` with `r_i` the rotor position, `a_i` its unit
/// axis and `s_i` its [`Spin::reaction_sign`]. The 4×n allocation matrix `B` and its inverse
/// (n = 4) or least-norm pseudo-inverse `Bᵀ (B Bᵀ)⁻¹` (n > 4) are computed once here, in f64,
/// and applied to any scalar type by [`RotorSet::allocate`](crate::vehicle::RotorSet::allocate).
///
/// Fields are private so that the precomputed matrices always match the geometry; build with
/// [`RotorSet::new`] or one of the layout constructors.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorSet {
    rotors: Vec<Rotor>,
    k_t: f64,
    k_q: f64,
    w_max: f64,
    motor_time_constant: Option<f64>,
    /// Body force per newton of rotor force: the unit axis `a_i`.
    pub(super) force_dir: [Vector3<f64>; MAX_ROTORS],
    /// Body torque per newton of rotor force: `r_i × a_i + s_i (k_Q/k_T) a_i`.
    pub(super) torque_arm: [Vector3<f64>; MAX_ROTORS],
    /// Allocation matrix B (4×n, columns beyond n are zero): wrench = B F.
    pub(super) b: [[f64; MAX_ROTORS]; 4],
    /// Inverse / least-norm pseudo-inverse of B (n×4, rows beyond n are zero): F = B⁺ wrench.
    pub(super) b_pinv: [[f64; 4]; MAX_ROTORS],
    /// Rows x and y of `D B⁺` (D the 3×n rotor axes): the lateral body force per unit wrench,
    /// `None` when it is exactly zero (all rotors upright).
    pub(super) lateral: Option<[[f64; 4]; 2]>,
    /// Least-norm right inverse of the 6×n allocation `A = [a_i; r_i × a_i + s_i (k_Q/k_T) a_i]`
    /// (n×6, rows beyond n zero): `F = A⁺ [force; torque]`; `None` when A has rank < 6.
    pub(super) a_pinv: Option<[[f64; 6]; MAX_ROTORS]>,
}

impl RotorSet {
    /// Builds a rotor set, checking every value (the message names the field) and that the
    /// layout can produce any wrench `[U1, tau]` (full-rank allocation matrix).
    ///
    /// Axes are normalised. `k_q` may be zero only if the layout still controls yaw (e.g. with
    /// tilted rotors). `motor_time_constant: Some(tau_m)` switches on the first-order motor
    /// lag (adds one state per rotor).
    pub fn new(
        rotors: Vec<Rotor>,
        k_t: f64,
        k_q: f64,
        w_max: f64,
        motor_time_constant: Option<f64>,
    ) -> Result<Self> {
        let n = rotors.len();
        if !(4..=MAX_ROTORS).contains(&n) {
            return Err(Error::input(
                "rotors",
                format!("need between 4 and {MAX_ROTORS} rotors, got {n}"),
            ));
        }
        positive("k_t", k_t)?;
        non_negative("k_q", k_q)?;
        positive("w_max", w_max)?;
        if let Some(tau_m) = motor_time_constant {
            positive("motor_time_constant", tau_m)?;
        }
        let kappa = k_q / k_t;
        let mut rotors = rotors;
        let mut force_dir = [Vector3::zeros(); MAX_ROTORS];
        let mut torque_arm = [Vector3::zeros(); MAX_ROTORS];
        let mut b = [[0.0; MAX_ROTORS]; 4];
        for (i, rotor) in rotors.iter_mut().enumerate() {
            let r = Vector3::from(rotor.position);
            if r.iter().any(|x| !x.is_finite()) {
                return Err(Error::input(
                    &format!("rotors[{i}].position"),
                    format!("must be finite, got {:?}", rotor.position),
                ));
            }
            let a = Vector3::from(rotor.axis);
            let norm = a.norm();
            if !norm.is_finite() || norm < 1e-12 {
                return Err(Error::input(
                    &format!("rotors[{i}].axis"),
                    format!("must be a finite non-zero vector, got {:?}", rotor.axis),
                ));
            }
            let a = a / norm;
            rotor.axis = a.into();
            force_dir[i] = a;
            torque_arm[i] = r.cross(&a) + a * (rotor.spin.reaction_sign() * kappa);
            b[0][i] = a.z;
            for k in 0..3 {
                b[k + 1][i] = torque_arm[i][k];
            }
        }
        let b_pinv = pseudo_inverse(&b, n)?;
        let lateral_row = |k: usize| -> [f64; 4] {
            std::array::from_fn(|c| (0..n).map(|i| force_dir[i][k] * b_pinv[i][c]).sum())
        };
        let gxy = [lateral_row(0), lateral_row(1)];
        let lateral = gxy.iter().flatten().any(|&g| g != 0.0).then_some(gxy);
        let a_pinv = super::wrench_allocation::full_pseudo_inverse(&force_dir, &torque_arm, n);
        Ok(RotorSet {
            rotors,
            k_t,
            k_q,
            w_max,
            motor_time_constant,
            force_dir,
            torque_arm,
            b,
            b_pinv,
            lateral,
            a_pinv,
        })
    }

    /// `n` upright rotors (thrust along +z) evenly spaced on a circle of radius `l`, rotor `i`
    /// (1-based) at angle `offset + 2π (i−1)/n` from +x towards +y; odd-numbered rotors turn
    /// [`Spin::Cw`] (reaction torque +z), even-numbered ones [`Spin::Ccw`]. `n` must be even.
    pub fn ring(n: usize, l: f64, offset: f64, k_t: f64, k_q: f64, w_max: f64) -> Result<Self> {
        if n < 4 || !n.is_multiple_of(2) {
            return Err(Error::input(
                "rotors",
                format!("a ring layout needs an even number >= 4 of rotors, got {n}"),
            ));
        }
        positive("arm_length", l)?;
        if !offset.is_finite() {
            return Err(Error::input("offset", "must be finite"));
        }
        let rotors = (0..n)
            .map(|i| {
                let angle = offset + std::f64::consts::TAU * i as f64 / n as f64;
                let spin = if i % 2 == 0 { Spin::Cw } else { Spin::Ccw };
                Rotor::upright([l * angle.cos(), l * angle.sin(), 0.0], spin)
            })
            .collect();
        RotorSet::new(rotors, k_t, k_q, w_max, None)
    }

    /// The paper's "+" quadrotor (eq. 4): rotor 1 at +x, 2 at +y, 3 at −x, 4 at −y, all at
    /// distance `l`; rotors 1 and 3 give +z reaction torque, so that
    /// `tau_z = (k_Q/k_T)(F1 − F2 + F3 − F4) = (k_Q/k_T) U4`.
    /// Positions are exact (no `cos(π/2)` round-off), so the allocation matrix equals
    /// eq. (4) composed with those torques entry for entry.
    pub fn paper_quad_plus(l: f64, k_t: f64, k_q: f64, w_max: f64) -> Result<Self> {
        positive("arm_length", l)?;
        let rotors = vec![
            Rotor::upright([l, 0.0, 0.0], Spin::Cw),
            Rotor::upright([0.0, l, 0.0], Spin::Ccw),
            Rotor::upright([-l, 0.0, 0.0], Spin::Cw),
            Rotor::upright([0.0, -l, 0.0], Spin::Ccw),
        ];
        RotorSet::new(rotors, k_t, k_q, w_max, None)
    }

    /// The default rotor set: [`RotorSet::paper_quad_plus`] with Table 1's L, k_T, k_Q and
    /// w_max = 1000 rad/s, no motor lag.
    pub fn paper_default() -> Self {
        // The constants are valid, so construction cannot fail.
        match RotorSet::paper_quad_plus(PAPER_ARM_LENGTH, PAPER_K_T, PAPER_K_Q, DEFAULT_W_MAX) {
            Ok(set) => set,
            Err(e) => unreachable!("paper constants rejected: {e}"),
        }
    }

    /// An "×" quadrotor: rotor 1 front-left (45°), 2 rear-left (135°), 3 rear-right (225°),
    /// 4 front-right (315°), at distance `l`; rotors 1 and 3 give +z reaction torque.
    pub fn quad_x(l: f64, k_t: f64, k_q: f64, w_max: f64) -> Result<Self> {
        RotorSet::ring(4, l, std::f64::consts::FRAC_PI_4, k_t, k_q, w_max)
    }

    /// A hexarotor: rotor `i` at angle `60°·(i−1)` from +x, at distance `l`, alternating spin
    /// (rotors 1, 3, 5 give +z reaction torque). The allocation is the least-norm solution.
    pub fn hexa(l: f64, k_t: f64, k_q: f64, w_max: f64) -> Result<Self> {
        RotorSet::ring(6, l, 0.0, k_t, k_q, w_max)
    }

    /// A fully actuated hexarotor: rotors at [`RotorSet::hexa`]'s positions, rotor `i`
    /// (1-based) tilted about its arm (the outward radial direction) by `+tilt` for odd `i`
    /// and `−tilt` for even `i`, so that equal thrusts still push straight up; odd rotors turn
    /// [`Spin::Ccw`], so that each rotor's reaction torque and the yaw torque of its tilt add.
    /// `tilt` (rad) within (0, π/2) makes the 6×n allocation rank 6.
    pub fn hexa_tilted(l: f64, tilt: f64, k_t: f64, k_q: f64, w_max: f64) -> Result<Self> {
        positive("arm_length", l)?;
        if !tilt.is_finite() || tilt.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::input(
                "tilt",
                format!("must be finite and within (-pi/2, pi/2) rad, got {tilt}"),
            ));
        }
        let (st, ct) = tilt.sin_cos();
        let rotors = (0..6)
            .map(|i| {
                let angle = std::f64::consts::TAU * i as f64 / 6.0;
                let (s, c) = angle.sin_cos();
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let spin = if i % 2 == 0 { Spin::Ccw } else { Spin::Cw };
                // e_z turned about the arm e_r = (c, s, 0): cos(tilt) e_z + sin(tilt) e_r × e_z
                let axis = [sign * st * s, -sign * st * c, ct];
                Rotor {
                    position: [l * c, l * s, 0.0],
                    axis,
                    spin,
                }
            })
            .collect();
        RotorSet::new(rotors, k_t, k_q, w_max, None)
    }

    /// A rotor set whose `k_T`, `k_Q` come from the paper's aerodynamic formula (see [`Aero`]).
    pub fn from_aero(
        rotors: Vec<Rotor>,
        aero: &Aero,
        w_max: f64,
        motor_time_constant: Option<f64>,
    ) -> Result<Self> {
        aero.validate()?;
        RotorSet::new(rotors, aero.k_t(), aero.k_q(), w_max, motor_time_constant)
    }

    /// The same rotor set with the first-order motor lag `tau_m` switched on (`Some`) or off.
    pub fn with_motor_lag(&self, motor_time_constant: Option<f64>) -> Result<Self> {
        RotorSet::new(
            self.rotors.clone(),
            self.k_t,
            self.k_q,
            self.w_max,
            motor_time_constant,
        )
    }

    /// The rotors (axes normalised).
    pub fn rotors(&self) -> &[Rotor] {
        &self.rotors
    }
    /// Number of rotors n.
    pub fn len(&self) -> usize {
        self.rotors.len()
    }
    /// Always false: a rotor set has at least four rotors.
    pub fn is_empty(&self) -> bool {
        self.rotors.is_empty()
    }
    /// Thrust constant k_T (N·s²).
    pub fn k_t(&self) -> f64 {
        self.k_t
    }
    /// Reaction-torque constant k_Q (N·m·s²).
    pub fn k_q(&self) -> f64 {
        self.k_q
    }
    /// Rotor speed limit w_max (rad/s).
    pub fn w_max(&self) -> f64 {
        self.w_max
    }
    /// Largest rotor force `k_T w_max²` (N).
    pub fn f_max(&self) -> f64 {
        self.k_t * self.w_max * self.w_max
    }
    /// Motor time constant tau_m (s), `None` when the lag is off.
    pub fn motor_time_constant(&self) -> Option<f64> {
        self.motor_time_constant
    }

    /// The 4×n allocation matrix B: `[U1, tau_x, tau_y, tau_z]ᵀ = B [F_1 … F_n]ᵀ`.
    pub fn allocation_matrix(&self) -> DMatrix<f64> {
        let n = self.len();
        DMatrix::from_fn(4, n, |r, c| self.b[r][c])
    }

    /// The n×4 inverse (n = 4) or least-norm pseudo-inverse of the allocation matrix.
    pub fn allocation_inverse(&self) -> DMatrix<f64> {
        let n = self.len();
        DMatrix::from_fn(n, 4, |r, c| self.b_pinv[r][c])
    }

    /// Per-rotor speeds that hold `total_mass` (kg) in hover under gravity `g` (m/s²):
    /// the allocation of the wrench `[m g, 0, 0, 0]`, `w_i = sqrt(F_i / k_T)`. Fails, naming
    /// `total_mass`, if some rotor would need to push negatively or exceed `w_max`.
    pub fn hover_speeds(&self, total_mass: f64, g: f64) -> Result<[f64; MAX_ROTORS]> {
        positive("total_mass", total_mass)?;
        positive("g", g)?;
        let weight = total_mass * g;
        let mut w = [0.0; MAX_ROTORS];
        for (i, wi) in w.iter_mut().enumerate().take(self.len()) {
            let f = self.b_pinv[i][0] * weight;
            if f < 0.0 || f > self.f_max() {
                return Err(Error::input(
                    "total_mass",
                    format!(
                        "hovering {total_mass} kg needs rotor {} force {f} N outside [0, {}] N",
                        i + 1,
                        self.f_max()
                    ),
                ));
            }
            *wi = (f / self.k_t).sqrt();
        }
        Ok(w)
    }

    /// The common hover speed of a symmetric layout (all rotors share the weight equally):
    /// `w = sqrt(m g / (n k_T))` for n upright rotors. Fails if the rotors' shares differ.
    pub fn hover_speed(&self, total_mass: f64, g: f64) -> Result<f64> {
        let w = self.hover_speeds(total_mass, g)?;
        let w = &w[..self.len()];
        let w0 = w[0];
        if w.iter().any(|wi| (wi - w0).abs() > 1e-9 * w0.max(1.0)) {
            return Err(Error::input(
                "rotors",
                format!("layout is not symmetric: hover speeds differ {w:?}; use hover_speeds"),
            ));
        }
        Ok(w0)
    }
}

/// Least-norm right inverse `Bᵀ (B Bᵀ)⁻¹` of the 4×n matrix `b` (for n = 4 the inverse).
fn pseudo_inverse(b: &[[f64; MAX_ROTORS]; 4], n: usize) -> Result<[[f64; 4]; MAX_ROTORS]> {
    let gram = Matrix4::from_fn(|r, c| (0..n).map(|i| b[r][i] * b[c][i]).sum::<f64>());
    // Scale-free rank test: the Gram matrix's eigenvalue spread.
    let eig = gram.symmetric_eigenvalues();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| {
        (lo.min(e), hi.max(e))
    });
    let inv = gram.try_inverse();
    match inv {
        Some(inv) if hi > 0.0 && lo > 1e-14 * hi => {
            let mut p = [[0.0; 4]; MAX_ROTORS];
            for (i, row) in p.iter_mut().enumerate().take(n) {
                for (c, pc) in row.iter_mut().enumerate() {
                    *pc = (0..4).map(|r| b[r][i] * inv[(r, c)]).sum();
                }
            }
            Ok(p)
        }
        _ => Err(Error::input(
            "rotors",
            "layout cannot produce every wrench [U1, tau_x, tau_y, tau_z] (allocation matrix rank < 4)",
        )),
    }
}
