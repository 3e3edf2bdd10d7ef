//! The manipulating UAV as a system for the Lyapunov engine: the closed loop
//! (plant + controller states) and the open-loop plant (constant hover thrust, the joint
//! driven by its own loop only), both differentiated exactly through [`AdSystem`](crate::lyapunov::AdSystem).

use crate::closed_loop::{ClosedLoop, ClosedLoopWorkspace, Envelope};
use crate::control::joint::joint_torque;
use crate::control::{JointPids, Signal};
use crate::lyapunov::{EnvelopeTest, GenericRhs, LyapunovOptions, TangentScheme};
use crate::model::Model;
use crate::plant::{Plant, PlantWorkspace, RotorInput};
use crate::scalar::Scalar;
use crate::spatial::Vec3;

impl GenericRhs for ClosedLoop {
    type Workspace<T: Scalar> = ClosedLoopWorkspace<T>;

    fn workspace<T: Scalar>(&self) -> ClosedLoopWorkspace<T> {
        ClosedLoopWorkspace::new(self)
    }

    fn dim(&self) -> usize {
        ClosedLoop::dim(self)
    }

    fn state_names(&self) -> Vec<String> {
        ClosedLoop::state_names(self)
    }

    /// The flight envelope of the simulator ([`Envelope`]): tilt or position error too large.
    fn envelope(&self) -> Option<EnvelopeTest> {
        let envelope = Envelope::of(self);
        Some(Box::new(move |t, x| envelope.violation(t, x)))
    }

    fn eval<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> std::result::Result<(), String> {
        self.rhs(t, x, dx, ws).map_err(|e| e.to_string())
    }
}

/// The open-loop plant: the vehicle held by a constant hover thrust `(m1 + m2) g` along body
/// z and no body torque, the joint(s) driven by their own PID loop (paper eq. 22) towards
/// `a_d(t)`, through the plant's right-hand side (with the wall's contact, if the plant has a
/// wall). State: the plant state of paper eq. (8), then the joint-error integrals.
#[derive(Clone, Debug)]
pub struct OpenLoop {
    /// The plant (its rotors give no thrust of their own here: the hover wrench replaces them).
    pub plant: Plant,
    /// Joint gains, resolved per joint.
    pub joint_gains: JointPids,
    /// Joint references, one per joint.
    pub joint_reference: Vec<Signal>,
}

/// Workspace of [`OpenLoop`].
#[derive(Clone, Debug)]
pub struct OpenLoopWorkspace<T: Scalar> {
    plant: PlantWorkspace<T>,
    torques: Vec<T>,
}

impl OpenLoop {
    /// The state names: plant, then the joint-error integrals (`int_a`, or `int_<joint>`).
    pub fn names(&self) -> Vec<String> {
        let m = self.plant.model();
        let n = m.n_joints();
        let mut v = m.state_names();
        v.extend((0..n).map(|k| m.joint_label(k, "int_a", "int")));
        v
    }
}

impl GenericRhs for OpenLoop {
    type Workspace<T: Scalar> = OpenLoopWorkspace<T>;

    fn workspace<T: Scalar>(&self) -> OpenLoopWorkspace<T> {
        OpenLoopWorkspace {
            plant: PlantWorkspace::new(&self.plant),
            torques: vec![T::zero(); self.plant.model().n_joints()],
        }
    }

    fn dim(&self) -> usize {
        let m = self.plant.model();
        m.n_state() + m.n_joints()
    }

    fn state_names(&self) -> Vec<String> {
        self.names()
    }

    fn eval<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut OpenLoopWorkspace<T>,
    ) -> std::result::Result<(), String> {
        let m = self.plant.model();
        let (n, nv, np) = (m.n_joints(), m.nv(), m.n_state());
        for k in 0..n {
            let [a, ad, _] = self.joint_reference[k].eval(t);
            let e = T::c(a) - x[Model::joint_index(k)];
            ws.torques[k] = joint_torque(
                &self.joint_gains.of(k),
                e,
                x[np + k],
                T::c(ad) - x[nv + Model::joint_index(k)],
            );
            dx[np + k] = e;
        }
        let hover = RotorInput::Wrench {
            force: Vec3::new(T::zero(), T::zero(), T::c(m.total_mass() * m.gravity)),
            torque: Vec3::zeros(),
        };
        let (x, dx) = (&x[..np], &mut dx[..np]);
        let mut step = || -> crate::error::Result<()> {
            let obs = self.plant.observe(x, &mut ws.plant)?;
            let torques = &ws.torques;
            self.plant
                .derivative(x, &[], &obs, hover, torques, &mut ws.plant, dx, &mut [])?;
            Ok(())
        };
        step().map_err(|e| e.to_string())
    }
}

/// The default settings of every vehicle spectrum: 20 s from t = 0 with no transient (the
/// paper's Figs. 3–6 start at hover), QR every 0.02 s, all exponents, covariant vectors on,
/// the state at `rtol = atol = 1e-6`, and the tangent vectors by the Magnus scheme
/// ([`TangentScheme::Magnus`]) at a tangent tolerance of 1e-2.
///
/// The stiff closed loop makes `J` at every stage of the augmented scheme the whole cost;
/// the Magnus scheme needs `J` only at its own, longer steps, and its tolerance bounds a
/// conservative commutator term, so 1e-2 gives every exponent to about 1e-4 (method and
/// figures: `docs/performance.md`).
pub fn default_vehicle_options() -> LyapunovOptions {
    LyapunovOptions {
        t_end: 20.0,
        transient: 0.0,
        dt_qr: 0.02,
        rtol: 1e-6,
        atol: 1e-6,
        tangent_rtol: Some(1e-2),
        tangent_atol: Some(1e-2),
        tangent_scheme: TangentScheme::Magnus,
        ..LyapunovOptions::default()
    }
}
