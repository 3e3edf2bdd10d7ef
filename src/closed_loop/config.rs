//! The closed-loop system's description: plant, controller options, references.

use super::{EnvelopeLimits, StateLayout};
use crate::control::{Gains, Signal};
use crate::environment::Wall;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::vehicle::RotorSet;
use serde::{Deserialize, Serialize};

/// Where the joint reference comes from (SPEC §4.4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointReferenceMode {
    /// Inverse kinematics of the desired tip position, using the measured position and pitch
    /// (the default arm only).
    InverseKinematics,
    /// Given directly, one signal per joint (a_d(t)).
    Direct(Vec<Signal>),
}

/// What drives the impedance filter (SPEC §4.5).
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

/// Switches of the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerOptions {
    /// Newton–Euler coupling feed-forward (SPEC §4.3, paper Fig. 7).
    pub coupling_compensation: bool,
    /// Contact-wrench feed-forward (SPEC §4.6); on by default.
    pub contact_feedforward: bool,
    /// Source of the joint reference.
    pub joint_reference: JointReferenceMode,
    /// Input of the impedance filter.
    pub impedance: ImpedanceMode,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        Self {
            coupling_compensation: false,
            contact_feedforward: true,
            joint_reference: JointReferenceMode::InverseKinematics,
            impedance: ImpedanceMode::Trajectory,
        }
    }
}

/// Reference signals of the mission.
#[derive(Clone, Debug, PartialEq)]
pub struct References {
    /// Vehicle position reference per world axis.
    pub position: [Signal; 3],
    /// Yaw reference ψ_r (rad).
    pub yaw: f64,
    /// Tip reference x_r(t): along world x, measured from the vehicle's position reference.
    pub tip_x: Signal,
}

/// A complete closed-loop system: plant (multibody model, rotors, optional wall), gains,
/// options and references. Immutable during a run; per-evaluation buffers live in
/// [`super::ClosedLoopWorkspace`].
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The multibody model.
    pub model: Model,
    /// The rotors.
    pub rotors: RotorSet,
    /// The wall, if any.
    pub wall: Option<Wall>,
    /// Controller gains.
    pub gains: Gains,
    /// Controller switches.
    pub options: ControllerOptions,
    /// Reference signals.
    pub references: References,
    /// Where the flight envelope ends (default [`EnvelopeLimits::default`]): the simulator
    /// stops there, and a Lyapunov run counts the vehicle as having lost control.
    pub envelope_limits: EnvelopeLimits,
    pub(crate) layout: StateLayout,
    pub(crate) tip_frame: usize,
    pub(crate) arm_length: f64,
}

impl ClosedLoop {
    /// Assembles and checks a closed loop. Inverse kinematics requires the paper's arm shape
    /// (one revolute joint at the body origin about body −y with the tip straight down the link);
    /// other arms need direct joint references.
    pub fn new(
        model: Model,
        rotors: RotorSet,
        wall: Option<Wall>,
        gains: Gains,
        options: ControllerOptions,
        references: References,
    ) -> Result<Self> {
        gains.validate()?;
        for (k, s) in references.position.iter().enumerate() {
            s.validate(&format!("references.position[{k}]"))?;
        }
        references.tip_x.validate("references.tip_x")?;
        if !references.yaw.is_finite() {
            return Err(Error::input("references.yaw", "must be finite"));
        }
        let tip_frame = model.frame_index("tip").unwrap_or(0);
        if model.frames.is_empty() {
            return Err(Error::input(
                "model.frames",
                "needs a frame named \"tip\" (the end effector)",
            ));
        }
        let mut arm_length = 0.0;
        match &options.joint_reference {
            JointReferenceMode::InverseKinematics => {
                let ok = model.links.len() == 1
                    && model.links[0].joint.kind == JointKind::Revolute
                    && (model.links[0].joint.axis - crate::spatial::Vec3::new(0.0, -1.0, 0.0))
                        .norm()
                        < 1e-12
                    && model.links[0].joint.placement.trans.norm() < 1e-12
                    && (model.links[0].joint.placement.rot - crate::spatial::Mat3::identity())
                        .norm()
                        < 1e-12
                    && model.frames[tip_frame].body == 1
                    && model.frames[tip_frame].position.x.abs() < 1e-12
                    && model.frames[tip_frame].position.y.abs() < 1e-12
                    && model.frames[tip_frame].position.z < 0.0;
                if !ok {
                    return Err(Error::input(
                        "controller.joint_reference",
                        "inverse kinematics supports the paper's one-joint arm (revolute about body -y at the origin, tip along -z of the link); give direct joint references for other arms",
                    ));
                }
                arm_length = -model.frames[tip_frame].position.z;
            }
            JointReferenceMode::Direct(sig) => {
                if sig.len() != model.n_joints() {
                    return Err(Error::input(
                        "controller.joint_reference",
                        format!(
                            "needs one signal per joint ({} joints, {} signals)",
                            model.n_joints(),
                            sig.len()
                        ),
                    ));
                }
                for (k, s) in sig.iter().enumerate() {
                    s.validate(&format!("controller.joint_reference[{k}]"))?;
                }
            }
        }
        if let ImpedanceMode::Force { f_d } = options.impedance
            && !f_d.is_finite()
        {
            return Err(Error::input("controller.force_reference", "must be finite"));
        }
        let layout = StateLayout::new(model.n_joints(), rotors.n_states());
        Ok(Self {
            model,
            rotors,
            wall,
            gains,
            options,
            references,
            envelope_limits: EnvelopeLimits::default(),
            layout,
            tip_frame,
            arm_length,
        })
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// Length of the closed-loop state.
    pub fn dim(&self) -> usize {
        self.layout.len
    }

    /// Names of the closed-loop state entries.
    pub fn state_names(&self) -> Vec<String> {
        self.layout.names(&self.model.state_names())
    }

    /// Index of the tip frame.
    pub fn tip_frame(&self) -> usize {
        self.tip_frame
    }

    /// The initial closed-loop state for a plant state `plant` (controller states zero,
    /// rotor speeds at hover when motor lag is on).
    pub fn initial_state(&self, plant: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.dim()];
        x[..plant.len()].copy_from_slice(plant);
        if self.layout.n_rotor_states > 0
            && let Ok(w) = self
                .rotors
                .hover_speeds(self.model.total_mass(), self.model.gravity)
        {
            let o = self.layout.rotor_speeds;
            x[o..o + self.layout.n_rotor_states].copy_from_slice(&w[..self.layout.n_rotor_states]);
        }
        x
    }
}
