//! The paper's controller as one [`Controller`]: the cascade of position loop → thrust and
//! attitude loop → rotor allocation, with the joint loops (paper eq. 22) fed by analytic
//! inverse kinematics, closed-loop inverse kinematics or direct references, and the
//! position-based impedance filter with force control (eqs. 17–21, 25).
//!
//! Its stages, each a short function testable alone: references, impedance filter
//! (`stages.rs`), joint references and joint loops with their feed-forwards (`arm.rs`,
//! `clik.rs`), force integral, position and attitude loops, vehicle feed-forwards and
//! allocation (`stages.rs`).

mod arm;
mod bounded;
mod clik;
mod options;
mod stages;

pub(crate) use clik::ClikWorkspace;
pub use clik::{REACH_TOLERANCE, tip_rule_gains};
pub use options::{
    ClikSettings, ControllerOptions, DEFAULT_FORCE_INTEGRAL, FrictionFeedforward, ImpedanceMode,
    JointReferenceMode, References, SLIDING_FADE_SPEED, VehicleControl,
};

use super::controller::Controller;
use super::layout::OptionalStates;
use super::{ClosedLoopWorkspace, Signals, StateLayout};
use crate::control::{Gains, JointGains, JointPids, Pid, Signal};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::plant::{Observation, Plant};
use crate::scalar::Scalar;
use arm::ArmReference;
use options::{analytic_arm_length, check_direct_references, check_force_options};
use stages::Correction;
pub use stages::FORCE_INTEGRAL_BLEED_TIME;
pub(crate) use stages::{ReferencePoint, minus_offset};

/// The cascade: gains, switches and references, with what they fix once the plant is known
/// (the state layout, the resolved joint gains, the nominal posture). Fields are private so
/// that these stay consistent; build with [`Cascade::new`].
#[derive(Clone, Debug)]
pub struct Cascade {
    gains: Gains,
    joint_gains: JointPids,
    options: ControllerOptions,
    references: References,
    layout: StateLayout,
    arm_length: f64,
    /// The nominal posture q_nom (CLIK: the inverse kinematics of the final tip reference;
    /// empty otherwise).
    posture: Vec<f64>,
    /// The friction feed-forward in force (`Auto` resolved).
    friction: FrictionFeedforward,
}

impl Cascade {
    /// The cascade with these gains, switches and references for `plant`. Analytic inverse
    /// kinematics requires the paper's arm shape (one revolute joint at the body origin about
    /// body −y with the tip straight down the link); closed-loop inverse kinematics or direct
    /// joint references work for any arm.
    pub fn new(
        plant: &Plant,
        gains: Gains,
        options: ControllerOptions,
        references: References,
    ) -> Result<Self> {
        let (model, tip_frame) = (plant.model(), plant.tip_frame());
        let n_joints = model.n_joints();
        gains.validate()?;
        gains.joint.validate_len(n_joints)?;
        references.validate()?;
        let arm_length = match &options.joint_reference {
            JointReferenceMode::InverseKinematics => analytic_arm_length(model, tip_frame)?,
            JointReferenceMode::Clik => 0.0,
            JointReferenceMode::Direct(sig) => {
                check_direct_references(sig, n_joints)?;
                0.0
            }
        };
        check_force_options(&options)?;
        let clik = matches!(options.joint_reference, JointReferenceMode::Clik);
        let n_task = options.clik.task_axes.iter().filter(|&&on| on).count();
        let friction = match options.friction_feedforward {
            FrictionFeedforward::Auto if clik && n_joints > n_task => FrictionFeedforward::Sliding,
            FrictionFeedforward::Auto => FrictionFeedforward::Measured,
            law => law,
        };
        let force_mode = matches!(options.impedance, ImpedanceMode::Force { .. });
        let extra = OptionalStates {
            force_integral: options.force_integral > 0.0,
            joint_references: clik,
            contact_presence: options.joint_feedforward && force_mode,
            approach: options.approach_speed > 0.0 && force_mode,
        };
        let layout = StateLayout::new(n_joints, extra, plant.rotors().n_states());
        let mut c = Self {
            gains,
            joint_gains: JointGains::All(Pid::new(0.0, 0.0, 0.0)).resolve(n_joints, Vec::new),
            options,
            references,
            layout,
            arm_length,
            posture: Vec::new(),
            friction,
        };
        c.prepare_arm_control(plant)?;
        Ok(c)
    }

    /// The gains as given (the joint gains possibly as a rule; see [`Cascade::joint_gains`]).
    pub fn gains(&self) -> &Gains {
        &self.gains
    }
    /// The joint gains resolved per joint, as the joint loops use them.
    pub fn joint_gains(&self) -> &JointPids {
        &self.joint_gains
    }
    /// The switches.
    pub fn options(&self) -> &ControllerOptions {
        &self.options
    }
    /// The reference signals.
    pub fn references(&self) -> &References {
        &self.references
    }
    /// The closed-loop state layout this controller's states fix.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }
    /// The nominal joint posture (CLIK; empty otherwise).
    pub fn posture(&self) -> &[f64] {
        &self.posture
    }
    /// The friction feed-forward in force: the option, `Auto` resolved to `Sliding` for a
    /// redundant arm under CLIK (more joints than task axes) and to `Measured` otherwise.
    pub fn friction_feedforward(&self) -> FrictionFeedforward {
        self.friction
    }

    /// Replaces the tip reference x_r(t) (finite signals; errors name the field).
    pub fn set_tip_reference(&mut self, tip: [Signal; 3]) -> Result<()> {
        for (k, s) in tip.iter().enumerate() {
            s.validate(&format!("references.tip[{k}]"))?;
        }
        self.references.tip = tip;
        Ok(())
    }

    /// Replaces the desired contact force F_d of force tracking; fails (naming the field) in
    /// trajectory tracking, whose states differ.
    pub fn set_force_reference(&mut self, f_d: f64) -> Result<()> {
        if !f_d.is_finite() {
            return Err(Error::input("controller.force_reference", "must be finite"));
        }
        match &mut self.options.impedance {
            ImpedanceMode::Force { f_d: old } => {
                *old = f_d;
                Ok(())
            }
            ImpedanceMode::Trajectory => Err(Error::input(
                "controller.force_reference",
                "the controller tracks a trajectory, not a force",
            )),
        }
    }
}

/// What the cascade's stages of one evaluation hand to its signals stage (borrowed: the
/// stages' results stay where they were computed).
pub(crate) struct Evaluation<'a, T: Scalar> {
    pub(crate) refs: &'a ReferencePoint,
    pub(crate) corr: &'a Correction<T>,
    pub(crate) arm: &'a ArmReference,
    pub(crate) cmd: &'a crate::control::position::PositionCommand<T>,
}

impl Controller for Cascade {
    /// Stage by stage: references, impedance filter, joint references (analytic IK, CLIK or
    /// direct), joint loops (eq. 22) with the joint feed-forwards, force integral, position
    /// loop with eq. (24), attitude loop, coupling and contact feed-forwards, rotor
    /// allocation with saturation; the joint torques go to `ws.tau`'s joint entries.
    #[inline(always)]
    fn command<T: Scalar>(
        &self,
        plant: &Plant,
        t: f64,
        x: &[T],
        obs: &Observation<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        let Observation { kin, contact } = obs;
        let refs = self.references_stage(t);
        let corr = self.impedance_stage(x, contact, dx);
        let arm = self.joint_reference_stage(plant, x, kin, &refs, &corr, ws, dx)?;
        let rot = &ws.plant.dynamics.rot;
        let ff = self.friction_feedforward_stage(kin, rot, contact, &refs, &corr);
        self.joint_loop_stage(plant, x, kin, contact, &ff.friction, ws, dx);
        self.force_integral_stage(x, contact, arm.reachable, dx);
        self.approach_stage(contact, arm.reachable, dx);
        let tilt = ws.plant.dynamics.tilt();
        let cmd = self.position_stage(plant, x, kin, contact, &refs, tilt, dx);
        let tau_b = self.attitude_stage(plant, x, kin, &cmd, refs.yaw, dx);
        let s = &mut ws.signals;
        let (u1, tau_b) = self.vehicle_feedforward_stage(
            plant,
            x,
            &mut ws.plant.dynamics,
            &ws.nudot_ref,
            &cmd,
            contact,
            &ff,
            tau_b,
            s,
        );
        ws.command = self.allocation_stage(plant, u1, &tau_b, s);
        let ev = Evaluation {
            refs: &refs,
            corr: &corr,
            arm: &arm,
            cmd: &cmd,
        };
        if ws.output_signals {
            self.record_signals(x, obs, &ev, ws);
        }
        Ok(())
    }
}

impl Cascade {
    /// Signals stage: the controller's values at hand for output (references, the joint
    /// references and torques, the force integral, reachability).
    #[inline(always)]
    pub(crate) fn record_signals<T: Scalar>(
        &self,
        x: &[T],
        obs: &Observation<T>,
        ev: &Evaluation<'_, T>,
        ws: &mut ClosedLoopWorkspace<T>,
    ) {
        let s: &mut Signals = &mut ws.signals;
        let (refs, kin, c) = (&ev.refs, &obs.kin, &obs.contact);
        let p_ref = refs.p_ref;
        s.position_ref = [p_ref[0], p_ref[1], p_ref[2]];
        s.attitude_ref = [ev.cmd.phi_r.val(), ev.cmd.theta_r.val(), refs.yaw];
        for (r, q_d) in s.joint_ref.iter_mut().zip(&ws.q_d) {
            *r = q_d.val();
        }
        for (t, tau) in s
            .joint_torque
            .iter_mut()
            .zip(&ws.tau[Model::joint_index(0)..])
        {
            *t = tau.val();
        }
        let corr = ev.corr.c.val();
        for k in 0..3 {
            s.tip_ref[k] = refs.tip[k][0];
            // the correction acts along the inward normal −n (along +x for the paper's wall)
            s.tip_desired[k] = refs.tip[k][0] - corr * c.normal[k].val();
            s.tip[k] = kin.tip[k].val() - p_ref[k];
        }
        s.force_integral = self.layout.force_integral.map_or(0.0, |i| x[i].val());
        // a target reached only by drawing the desired tip back beyond the force integral's
        // bound is a tip reference out of reach
        s.reachable = ev.arm.reachable && !self.drawn_back(x);
    }

    /// The contact force at which the controller settles against the wall of `plant` with
    /// the tip reference of time `t`: F_d with integral action, otherwise the impedance law's
    /// `f = k_e (K_d d + F_d) / (K_d + k_e)`, d the desired tip's depth behind the wall
    /// (paper §5: 0.862 N in trajectory tracking, 1 N in force tracking only because there
    /// `d = F_d / k_e`). `None` without a wall.
    pub fn force_law_prediction(&self, plant: &Plant, t: f64) -> Option<ForceLawPrediction> {
        let w = plant.wall()?;
        let desired = match self.options.impedance {
            ImpedanceMode::Force { f_d } => Some(f_d),
            ImpedanceMode::Trajectory => None,
        };
        let integral = desired.is_some() && self.options.force_integral > 0.0;
        let force = if integral {
            desired.unwrap_or(0.0)
        } else {
            let (p, n) = (w.point(), w.normal());
            let p_ref = self.references.position.each_ref().map(|s| s.eval(t)[0]);
            // the wall's distance from the position reference and the tip reference's
            // offset, both along the inward normal −n
            let dist =
                -((p[0] - p_ref[0]) * n[0] + (p[1] - p_ref[1]) * n[1] + (p[2] - p_ref[2]) * n[2]);
            let reach: f64 = (0..3)
                .map(|k| self.references.tip[k].eval(t)[0] * -n[k])
                .sum();
            let depth = reach - dist;
            let g = &self.gains.impedance;
            crate::control::impedance::steady_contact_force(
                g,
                w.stiffness(),
                depth,
                desired.unwrap_or(0.0),
            )
            .max(0.0)
        };
        Some(ForceLawPrediction {
            force,
            desired,
            integral,
        })
    }
}

/// What the force law predicts at the contact equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceLawPrediction {
    /// The settled contact force (N).
    pub force: f64,
    /// The desired force F_d, in force tracking.
    pub desired: Option<f64>,
    /// Whether integral action drives the force to F_d.
    pub integral: bool,
}
