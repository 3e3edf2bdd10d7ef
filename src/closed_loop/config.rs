//! The closed-loop system's description: plant, controller options, references.

use super::layout::OptionalStates;
use super::{EnvelopeLimits, StateLayout};
use crate::control::{Gains, JointGains, JointPids, Pid, Signal};
use crate::environment::Wall;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::plant::Plant;
use crate::vehicle::RotorSet;
use serde::{Deserialize, Serialize};

/// Where the joint references come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointReferenceMode {
    /// Analytic inverse kinematics of the desired tip position, using the measured position
    /// and pitch (the paper's one-joint arm only).
    InverseKinematics,
    /// Closed-loop inverse kinematics for any arm: the joint references are controller states
    /// driven by the damped-least-squares pseudo-inverse of the tip Jacobian
    /// ([`ClikSettings`]).
    Clik,
    /// Given directly, one signal per joint (a_d(t)).
    Direct(Vec<Signal>),
}

/// What drives the impedance filter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImpedanceMode {
    /// Trajectory tracking (paper §5.1): `E = −f`.
    Trajectory,
    /// Force tracking (paper eq. 25): `E = F_d − f`.
    Force {
        /// Desired contact force F_d (N).
        f_d: f64,
    },
}

/// Settings of the closed-loop inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClikSettings {
    /// Task axes S ⊆ {x, y, z} the tip follows (world axes).
    pub task_axes: [bool; 3],
    /// Gain K_ik on the tip error (1/s).
    pub k_ik: f64,
    /// Largest damping λ_max of the damped least squares.
    pub lambda_max: f64,
    /// Smallest singular value ε below which the damping sets in.
    pub epsilon: f64,
    /// Gain k_0 of the null-space pull toward the nominal posture (1/s).
    pub k_0: f64,
}

impl ClikSettings {
    /// The defaults for `n_joints` joints: task axes x (one joint), x and z (two), x, y and z
    /// (three or more); K_ik = 50 /s, λ_max = 0.02, ε = 0.03, k_0 = 1 /s.
    pub fn for_joints(n_joints: usize) -> Self {
        let task_axes = match n_joints {
            0 | 1 => [true, false, false],
            2 => [true, false, true],
            _ => [true, true, true],
        };
        Self {
            task_axes,
            k_ik: 50.0,
            lambda_max: 0.02,
            epsilon: 0.03,
            k_0: 1.0,
        }
    }
}

/// Switches of the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerOptions {
    /// Newton–Euler coupling feed-forward (paper Fig. 7).
    pub coupling_compensation: bool,
    /// Contact-wrench feed-forward; on by default.
    pub contact_feedforward: bool,
    /// Source of the joint reference.
    pub joint_reference: JointReferenceMode,
    /// Input of the impedance filter.
    pub impedance: ImpedanceMode,
    /// Gain K_fi of the force integral (1/s); 0 is the paper's law (eq. 25).
    pub force_integral: f64,
    /// The joint feed-forwards: the arm's gravity torque, the desired contact force and the
    /// measured friction mapped to the joints (on with CLIK, off for the paper's controller).
    pub joint_feedforward: bool,
    /// Settings of the closed-loop inverse kinematics.
    pub clik: ClikSettings,
}

/// Default gain K_fi of the force integral with CLIK force tracking (1/s).
pub const DEFAULT_FORCE_INTEGRAL: f64 = 30.0;

impl ControllerOptions {
    /// The defaults for an arm of `n_joints` joints with this joint reference and impedance
    /// input: with CLIK the joint feed-forwards on and, for force tracking, the force
    /// integral at [`DEFAULT_FORCE_INTEGRAL`]; otherwise the paper's controller.
    pub fn defaults_for(
        joint_reference: JointReferenceMode,
        impedance: ImpedanceMode,
        n_joints: usize,
    ) -> Self {
        let clik = joint_reference == JointReferenceMode::Clik;
        let force = matches!(impedance, ImpedanceMode::Force { .. });
        Self {
            coupling_compensation: false,
            contact_feedforward: true,
            joint_reference,
            impedance,
            force_integral: if clik && force {
                DEFAULT_FORCE_INTEGRAL
            } else {
                0.0
            },
            joint_feedforward: clik,
            clik: ClikSettings::for_joints(n_joints),
        }
    }
}

impl Default for ControllerOptions {
    fn default() -> Self {
        Self::defaults_for(
            JointReferenceMode::InverseKinematics,
            ImpedanceMode::Trajectory,
            1,
        )
    }
}

/// Reference signals of the mission.
#[derive(Clone, Debug, PartialEq)]
pub struct References {
    /// Vehicle position reference per world axis.
    pub position: [Signal; 3],
    /// Yaw reference ψ_r (rad).
    pub yaw: f64,
    /// Tip reference x_r(t) per world axis, offsets from the vehicle's position reference.
    pub tip: [Signal; 3],
}

/// A complete closed-loop system: plant (multibody model, rotors, optional wall), gains,
/// options and references. Immutable during a run; per-evaluation buffers live in
/// [`super::ClosedLoopWorkspace`].
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The plant: model, rotors, wall.
    pub(crate) plant: Plant,
    /// Controller gains (the joint gains as specified; [`ClosedLoop::joint_gains`] holds
    /// them resolved).
    pub gains: Gains,
    /// The joint gains resolved per joint (the tip rule applied).
    pub(crate) joint_gains: JointPids,
    /// Controller switches.
    pub options: ControllerOptions,
    /// Reference signals.
    pub references: References,
    /// Where the flight envelope ends (default [`EnvelopeLimits::default`]): the simulator
    /// stops there, and a Lyapunov run counts the vehicle as having lost control.
    pub envelope_limits: EnvelopeLimits,
    pub(crate) layout: StateLayout,
    pub(crate) arm_length: f64,
    /// The nominal posture q_nom (CLIK: the inverse kinematics of the final tip reference;
    /// empty otherwise).
    pub(crate) posture: Vec<f64>,
}

impl References {
    /// Checks every signal and the yaw are finite; errors name the field.
    pub fn validate(&self) -> Result<()> {
        for (k, s) in self.position.iter().enumerate() {
            s.validate(&format!("references.position[{k}]"))?;
        }
        for (k, s) in self.tip.iter().enumerate() {
            s.validate(&format!("references.tip[{k}]"))?;
        }
        if !self.yaw.is_finite() {
            return Err(Error::input("references.yaw", "must be finite"));
        }
        Ok(())
    }
}

/// The arm length S of the paper's arm shape, which analytic inverse kinematics requires.
fn analytic_arm_length(model: &Model, tip_frame: usize) -> Result<f64> {
    let tip = &model.frames[tip_frame];
    let ok = model.links.len() == 1 && {
        let j = &model.links[0].joint;
        j.kind == JointKind::Revolute
            && (j.axis - crate::spatial::Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-12
            && j.placement.trans.norm() < 1e-12
            && (j.placement.rot - crate::spatial::Mat3::identity()).norm() < 1e-12
            && tip.body == 1
            && tip.position.x.abs() < 1e-12
            && tip.position.y.abs() < 1e-12
            && tip.position.z < 0.0
    };
    if !ok {
        return Err(Error::input(
            "controller.arm_control",
            "analytic inverse kinematics supports the paper's one-joint arm (revolute about body -y at the origin, tip along -z of the link); use arm_control = \"clik\" or direct joint references for other arms",
        ));
    }
    Ok(-tip.position.z)
}

/// Direct joint references: one finite signal per joint.
fn check_direct_references(sig: &[Signal], n_joints: usize) -> Result<()> {
    if sig.len() != n_joints {
        return Err(Error::input(
            "controller.joint_reference",
            format!(
                "needs one signal per joint ({n_joints} joints, {} signals)",
                sig.len()
            ),
        ));
    }
    for (k, s) in sig.iter().enumerate() {
        s.validate(&format!("controller.joint_reference[{k}]"))?;
    }
    Ok(())
}

/// F_d finite, K_fi finite and non-negative, CLIK settings positive.
fn check_force_options(o: &ControllerOptions) -> Result<()> {
    if let ImpedanceMode::Force { f_d } = o.impedance
        && !f_d.is_finite()
    {
        return Err(Error::input("controller.force_reference", "must be finite"));
    }
    crate::error::check_non_negative("controller.force_integral", o.force_integral)?;
    let c = &o.clik;
    for (name, v) in [
        ("controller.clik.k_ik", c.k_ik),
        ("controller.clik.lambda_max", c.lambda_max),
        ("controller.clik.epsilon", c.epsilon),
        ("controller.clik.k_0", c.k_0),
    ] {
        crate::error::check_non_negative(name, v)?;
    }
    if !c.task_axes.iter().any(|&a| a) {
        return Err(Error::input(
            "controller.task_axes",
            "needs at least one of \"x\", \"y\", \"z\"",
        ));
    }
    Ok(())
}

impl ClosedLoop {
    /// Assembles and checks a closed loop. Analytic inverse kinematics requires the paper's
    /// arm shape (one revolute joint at the body origin about body −y with the tip straight
    /// down the link); closed-loop inverse kinematics or direct joint references work for any
    /// arm.
    pub fn new(
        model: Model,
        rotors: RotorSet,
        wall: Option<Wall>,
        gains: Gains,
        options: ControllerOptions,
        references: References,
    ) -> Result<Self> {
        gains.validate()?;
        gains.joint.validate_len(model.n_joints())?;
        references.validate()?;
        let plant = Plant::new(model, rotors, wall)?;
        let (model, tip_frame) = (plant.model(), plant.tip_frame());
        let arm_length = match &options.joint_reference {
            JointReferenceMode::InverseKinematics => analytic_arm_length(model, tip_frame)?,
            JointReferenceMode::Clik => 0.0,
            JointReferenceMode::Direct(sig) => {
                check_direct_references(sig, model.n_joints())?;
                0.0
            }
        };
        check_force_options(&options)?;
        let clik = matches!(options.joint_reference, JointReferenceMode::Clik);
        let force_mode = matches!(options.impedance, ImpedanceMode::Force { .. });
        let extra = OptionalStates {
            force_integral: options.force_integral > 0.0,
            joint_references: clik,
            contact_presence: options.joint_feedforward && force_mode,
        };
        let n_joints = model.n_joints();
        let layout = StateLayout::new(n_joints, extra, plant.rotors().n_states());
        let mut sys = Self {
            plant,
            gains,
            options,
            references,
            envelope_limits: EnvelopeLimits::default(),
            layout,
            arm_length,
            posture: Vec::new(),
            joint_gains: JointGains::All(Pid::new(0.0, 0.0, 0.0)).resolve(n_joints, Vec::new),
        };
        sys.prepare_arm_control()?;
        Ok(sys)
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// The nominal joint posture (see the field's docs; empty before arm control is set up).
    pub fn posture(&self) -> &[f64] {
        &self.posture
    }

    /// Length of the closed-loop state.
    pub fn dim(&self) -> usize {
        self.layout.len
    }

    /// Names of the closed-loop state entries.
    pub fn state_names(&self) -> Vec<String> {
        self.layout.names(&self.plant.model())
    }

    /// The joint gains resolved per joint, as the joint loops use them.
    pub fn joint_gains(&self) -> &JointPids {
        &self.joint_gains
    }

    /// The plant: model, rotors, wall.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The same closed loop against another wall (or none): the wall enters no cached
    /// invariant of the loop.
    pub fn set_wall(&mut self, wall: Option<Wall>) {
        self.plant.set_wall(wall);
    }

    /// The multibody model.
    pub fn model(&self) -> &Model {
        self.plant.model()
    }

    /// Index of the tip frame.
    pub fn tip_frame(&self) -> usize {
        self.plant.tip_frame()
    }

    /// The initial closed-loop state for a plant state `plant` (controller states zero, CLIK
    /// joint references at the initial joints, rotor speeds at hover when motor lag is on).
    pub fn initial_state(&self, plant: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.dim()];
        x[..plant.len()].copy_from_slice(plant);
        if let Some(o) = self.layout.joint_references {
            let n = self.layout.n_joints;
            x[o..o + n].copy_from_slice(&plant[Model::joint_index(0)..Model::joint_index(n)]);
        }
        if self.layout.n_rotor_states > 0
            && let Ok(w) = self
                .plant
                .rotors()
                .hover_speeds(self.plant.model().total_mass(), self.plant.model().gravity)
        {
            let o = self.layout.rotor_speeds;
            x[o..o + self.layout.n_rotor_states].copy_from_slice(&w[..self.layout.n_rotor_states]);
        }
        x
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

impl ClosedLoop {
    /// The contact force at which the controller settles against the wall with the tip
    /// reference of time `t`: F_d with integral action, otherwise the impedance law's
    /// `f = k_e (K_d d + F_d) / (K_d + k_e)`, d the desired tip's depth behind the wall
    /// (paper §5: 0.862 N in trajectory tracking, 1 N in force tracking only because there
    /// `d = F_d / k_e`). `None` without a wall.
    pub fn force_law_prediction(&self, t: f64) -> Option<ForceLawPrediction> {
        let w = self.plant.wall()?;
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

    /// A one-line warning when force tracking without integral action settles away from
    /// F_d (by more than 0.1 %), naming the force it settles at.
    pub fn force_law_warning(&self, t: f64) -> Option<String> {
        let p = self.force_law_prediction(t)?;
        let f_d = p.desired?;
        if p.integral || (p.force - f_d).abs() <= 1e-3 * f_d.abs().max(1e-9) {
            return None;
        }
        Some(format!(
            "warning: force tracking without integral action settles at f = k_e (K_d (x_r - x_wall) + F_d) / (K_d + k_e) = {:.4} N, not F_d = {} N; set controller.force_integral (e.g. 30) to track F_d",
            p.force, f_d
        ))
    }
}
