//! The one closed-loop right-hand side, generic over the scalar: the plant observes, the
//! controller commands (continuously, or at sample instants with the command held between
//! them), the plant's right-hand side applies.

use super::config::LoopController;
use super::controller::{Controller, RotorCommand};
use super::mpc::{ControllerMemory, Feedback};
use super::{ClosedLoop, Signals};
use crate::error::Result;
use crate::model::Model;
use crate::plant::{Observation, Plant, PlantWorkspace, RotorInput};
use crate::scalar::Scalar;
use crate::spatial::Vec3;

/// Which control step the MPC takes at a sample instant ([`ClosedLoop::sample_command_with`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleStep {
    /// The run's step: warm start shifted, the configured iterations.
    Receding,
    /// The step run to convergence from the current warm start, unshifted (a linearization's).
    Converged,
    /// No new step: the feedback law of the last one, held from `x` (for a second pass of
    /// the same sample in another scalar type).
    Replay,
}

/// Per-evaluation buffers of [`ClosedLoop::rhs`] for one scalar type.
#[derive(Clone, Debug)]
pub struct ClosedLoopWorkspace<T: Scalar> {
    /// The plant's buffers (its multibody workspace holds the kinematics of the state); made
    /// for the flown plant, so made again after [`ClosedLoop::set_plant`].
    pub plant: PlantWorkspace<T>,
    /// The nominal plant's buffers, for the controller, once the flown plant differs.
    nominal: Option<PlantWorkspace<T>>,
    /// The controller's generalized force τ: its joint entries are the joint torques it
    /// commands (the vehicle entries are unused).
    pub(crate) tau: Vec<T>,
    /// Reference generalized acceleration for the coupling compensation (vehicle part zero).
    pub(crate) nudot_ref: Vec<T>,
    /// Joint references q_d and their rates q̇_d.
    pub(crate) q_d: Vec<T>,
    pub(crate) q_d_dot: Vec<T>,
    /// Scratch of the closed-loop inverse kinematics.
    pub(crate) clik: super::cascade::ClikWorkspace<T>,
    /// The controller's rotor command of the last evaluation.
    pub(crate) command: RotorCommand<T>,
    /// The signals of the last evaluation.
    pub signals: Signals,
    /// Whether an evaluation records every output signal (on by default). Off, it records
    /// only what a run watches at every evaluation (rotor forces and saturation), as an
    /// integrator's evaluations between output samples need no more.
    pub output_signals: bool,
}

impl<T: Scalar> ClosedLoopWorkspace<T> {
    /// Allocates the buffers for `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        let nv = sys.model().nv();
        let n = sys.model().n_joints();
        Self {
            plant: PlantWorkspace::new(&sys.plant),
            nominal: None,
            tau: vec![T::zero(); nv],
            nudot_ref: vec![T::zero(); nv],
            q_d: vec![T::zero(); n],
            q_d_dot: vec![T::zero(); n],
            clik: super::cascade::ClikWorkspace::new(sys.model()),
            command: RotorCommand::Thrusts([T::zero(); crate::vehicle::MAX_ROTORS]),
            signals: Signals::new(n),
            output_signals: true,
        }
    }
}

/// A controller's output held between two sample instants of a sampled-data loop (zero-order
/// hold): the rotor command, the joint torques, the controller states' rates and signals.
#[derive(Clone, Debug)]
pub struct HeldCommand<T: Scalar> {
    command: RotorCommand<T>,
    joint_torques: Vec<T>,
    /// Rates of the closed-loop state at the sample (the controller's entries are used).
    rates: Vec<T>,
    signals: Signals,
    /// The MPC's feedback law `u = clamp(u_0 + K_0 (x − x_0))`, evaluated at each state
    /// between samples instead of the held command.
    feedback: Option<Feedback>,
}

impl<T: Scalar> HeldCommand<T> {
    /// Room for the commands of `sys` (zero until the first [`ClosedLoop::sample_command`]).
    pub fn new(sys: &ClosedLoop) -> Self {
        let n = sys.model().n_joints();
        Self {
            command: RotorCommand::Thrusts([T::zero(); crate::vehicle::MAX_ROTORS]),
            joint_torques: vec![T::zero(); n],
            rates: vec![T::zero(); sys.dim()],
            signals: Signals::new(n),
            feedback: matches!(sys.controller, LoopController::Mpc(_)).then(Feedback::default),
        }
    }
}

impl ClosedLoop {
    /// The closed-loop state derivative `ẋ = F(t, x)`: the plant observes the state
    /// (kinematics and contact, once), the controller computes its command and its states'
    /// rates, and the plant's right-hand side applies the command. Fills `ws.signals`.
    /// Allocation-free. This is the continuous loop; a sampled-data loop holds the command
    /// ([`ClosedLoop::rhs_held`]).
    pub fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let x_plant = &x[..self.layout().n_plant];
        self.plant
            .prepare_observation(x_plant, &mut ws.plant.dynamics)?;
        let obs = self.plant.observation(x_plant, &mut ws.plant);
        self.controller_command(t, x, &obs, ws, dx)?;
        self.apply(x, &obs, dx, ws)
    }

    /// The closed-loop state derivative under the command held since the last sample
    /// instant (zero-order hold): the plant moves, the controller's states change at the
    /// rates of the sample, and `ws.signals` holds the sample's controller signals.
    pub fn rhs_held<T: Scalar>(
        &self,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
        held: &HeldCommand<T>,
    ) -> Result<()> {
        let obs = self
            .plant
            .observe(&x[..self.layout().n_plant], &mut ws.plant)?;
        // the plant's entries are overwritten by its right-hand side below
        dx.copy_from_slice(&held.rates);
        ws.signals.clone_from(&held.signals);
        if let Some(fb) = &held.feedback {
            ws.command = self.feedback_command(fb, x, ws);
            return self.apply(x, &obs, dx, ws);
        }
        ws.tau[Model::joint_index(0)..].copy_from_slice(&held.joint_torques);
        ws.command = held.command;
        self.apply(x, &obs, dx, ws)
    }

    /// The MPC's held feedback law at `x`: thrusts and joint torques (into `ws.tau`) clamped
    /// to their bounds, with the saturation, thrust and torque signals.
    fn feedback_command<T: Scalar>(
        &self,
        fb: &Feedback,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> RotorCommand<T> {
        let m = self.plant.rotors().len();
        let torques = &mut ws.tau[Model::joint_index(0)..];
        let (thrusts, saturated) = fb.command(self.layout(), x, m, torques);
        let s = &mut ws.signals;
        s.saturated = saturated;
        for (o, t) in s.joint_torque.iter_mut().zip(torques.iter()) {
            *o = t.val();
        }
        for (o, f) in s.rotor_forces.iter_mut().zip(&thrusts[..m]) {
            *o = f.val();
        }
        RotorCommand::Thrusts(thrusts)
    }

    /// Computes the controller's command at the sample instant `t` from the state `x` into
    /// `held`, to be held until the next sample.
    pub fn sample_command<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
        held: &mut HeldCommand<T>,
        memory: &mut ControllerMemory,
    ) -> Result<()> {
        self.sample_command_with(t, x, ws, held, memory, SampleStep::Receding)
    }

    /// [`sample_command`](Self::sample_command) with the MPC's control step chosen by `step`
    /// (the other controllers compute their command from `x` whatever `step` says).
    pub fn sample_command_with<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
        held: &mut HeldCommand<T>,
        memory: &mut ControllerMemory,
        step: SampleStep,
    ) -> Result<()> {
        let obs = self
            .plant
            .observe(&x[..self.layout().n_plant], &mut ws.plant)?;
        if let LoopController::Mpc(mpc) = &self.controller {
            return self.sample_mpc(mpc, t, x, &obs, ws, held, memory, step);
        }
        self.controller_command(t, x, &obs, ws, &mut held.rates)?;
        held.command = ws.command;
        held.joint_torques
            .copy_from_slice(&ws.tau[Model::joint_index(0)..]);
        held.signals.clone_from(&ws.signals);
        Ok(())
    }

    /// The MPC's control step at the sample instant `t` from `x` (observed as `obs`): the
    /// feedback law to hold into `held`, with the sample's reference and tip signals.
    #[allow(clippy::too_many_arguments)]
    fn sample_mpc<T: Scalar>(
        &self,
        mpc: &super::mpc::Mpc,
        t: f64,
        x: &[T],
        obs: &Observation<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        held: &mut HeldCommand<T>,
        memory: &mut ControllerMemory,
        step: SampleStep,
    ) -> Result<()> {
        let mem = memory.mpc.as_mut().ok_or_else(|| {
            crate::error::Error::input("controller.kind", "the MPC's run memory is missing")
        })?;
        match step {
            SampleStep::Receding => mpc.step(t, x, self.layout(), mem)?,
            SampleStep::Converged => mpc.converged_step(t, x, self.layout(), mem)?,
            SampleStep::Replay => {}
        }
        let fb = held.feedback.get_or_insert_with(Feedback::default);
        fb.clone_from(&mem.feedback);
        let s = &mut held.signals;
        let refs = mpc.cascade().references();
        for k in 0..3 {
            s.position_ref[k] = refs.position[k].eval(t)[0];
            s.tip_ref[k] = refs.tip[k].eval(t)[0];
            s.tip_desired[k] = s.tip_ref[k];
            s.tip[k] = obs.kin.tip[k].val() - s.position_ref[k];
        }
        s.attitude_ref = [0.0, 0.0, refs.yaw];
        s.reachable = true;
        ws.signals.clone_from(&held.signals);
        let command = self.feedback_command(&mem.feedback, x, ws);
        held.signals.saturated = ws.signals.saturated;
        held.command = command;
        held.joint_torques
            .copy_from_slice(&ws.tau[Model::joint_index(0)..]);
        Ok(())
    }

    /// The controller's command (into `ws.command` and `ws.tau`) and its states' rates at
    /// `(t, x)` observed as `obs`, with the nominal plant's model when the flown plant differs
    /// ([`ClosedLoop::set_plant`]).
    #[inline(always)]
    fn controller_command<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        obs: &Observation<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        match &self.nominal {
            None => self.controller.command(&self.plant, t, x, obs, ws, dx),
            Some(nominal) => self.nominal_command(nominal, t, x, ws, dx),
        }
    }

    /// The controller's command when the flown plant is not the nominal one
    /// ([`ClosedLoop::set_plant`]): computed in the nominal plant's own multibody buffers
    /// (made at the first call), so that its model-based terms use the nominal masses and
    /// inertias; the kinematics and the contact are the same in both (masses do not enter
    /// them).
    fn nominal_command<T: Scalar>(
        &self,
        nominal: &Plant,
        t: f64,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        let n_model = self.controller.layout().n_plant;
        let mut own = ws
            .nominal
            .take()
            .unwrap_or_else(|| PlantWorkspace::new(nominal));
        std::mem::swap(&mut ws.plant, &mut own);
        let command = nominal
            .observe(&x[..n_model], &mut ws.plant)
            .and_then(|obs| self.controller.command(nominal, t, x, &obs, ws, dx));
        std::mem::swap(&mut ws.plant, &mut own);
        ws.nominal = Some(own);
        command
    }

    /// The plant's right-hand side under the controller's command `ws.command`: the model's
    /// and the rotor speeds' rates into `dx`, the plant's signals into `ws.signals`.
    #[inline(always)]
    fn apply<T: Scalar>(
        &self,
        x: &[T],
        obs: &Observation<T>,
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let lay = self.layout();
        let n_model = lay.n_plant;
        let input = match &ws.command {
            RotorCommand::Wrench(force, torque) => RotorInput::Wrench {
                force: *force,
                torque: *torque,
            },
            RotorCommand::Thrusts(f) => RotorInput::Thrusts(&f[..self.plant.rotors().len()]),
        };
        let (x_model, rest) = x.split_at(n_model);
        let w = &rest[lay.rotor_speeds - n_model..];
        let (dx_model, dx_rest) = dx.split_at_mut(n_model);
        let dw = &mut dx_rest[lay.rotor_speeds - n_model..];
        let joint_torques = &ws.tau[Model::joint_index(0)..];
        let wrench = self.plant.derivative(
            x_model,
            w,
            obs,
            input,
            joint_torques,
            &mut ws.plant,
            dx_model,
            dw,
        )?;
        self.record_rotor_forces(w, &mut ws.signals);
        if ws.output_signals {
            self.record_plant_signals(obs, &wrench, &mut ws.signals);
        }
        Ok(())
    }

    /// The rotor forces of the speed states `w` with the motor lag (without it the
    /// allocation recorded the commanded ones).
    #[inline(always)]
    fn record_rotor_forces<T: Scalar>(&self, w: &[T], s: &mut Signals) {
        let rotors = self.plant.rotors();
        s.thrust_constant = rotors.k_t();
        s.n_rotors = rotors.len();
        if rotors.n_states() > 0 {
            for (f, wi) in s.rotor_forces.iter_mut().zip(&w[..rotors.len()]) {
                *f = rotors.k_t() * wi.val() * wi.val();
            }
        }
    }

    /// The plant's output signals of the evaluation: the produced wrench, the tip, the
    /// contact.
    fn record_plant_signals<T: Scalar>(
        &self,
        obs: &Observation<T>,
        wrench: &(Vec3<T>, Vec3<T>),
        s: &mut Signals,
    ) {
        let (force, torque) = wrench;
        s.wrench = [
            force[2].val(),
            torque[0].val(),
            torque[1].val(),
            torque[2].val(),
        ];
        let (kin, c) = (&obs.kin, &obs.contact);
        for k in 0..3 {
            s.tip_world[k] = kin.tip[k].val();
        }
        s.contact_force = c.f.val();
        s.friction_force = if c.in_contact {
            let n = c.normal.map(|v| v.val());
            let f = c.f.val();
            let t = [0, 1, 2].map(|k| c.force[k].val() - f * n[k]);
            (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()
        } else {
            0.0
        };
        s.depth = c.depth;
    }
}
