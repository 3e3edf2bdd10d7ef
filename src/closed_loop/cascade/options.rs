//! The cascade's settings: where the joint references come from, what drives the impedance
//! filter, the inverse-kinematics settings, the controller's switches and the references.

use crate::control::Signal;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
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

/// How the feed-forwards treat the friction F_t, the tangential part of the contact force: at
/// the joints (`− J_qᵀ F_t`, with `joint_feedforward`) and in the contact torque at the vehicle
/// (with `contact_feedforward`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FrictionFeedforward {
    /// `Sliding` for a redundant arm under CLIK (more joints than task axes), `Measured`
    /// otherwise: the measured friction fed forward destabilises the held contact of a
    /// redundant arm (docs/arm-control.md, "Friction contact").
    #[default]
    Auto,
    /// The measured friction, cancelled as it is. Near sticking it is a steep function of the
    /// tip velocity (`μ f / ε_v` per m/s), so cancelling it feeds that velocity back: the
    /// joints lose friction's damping while the vehicle keeps its force.
    Measured,
    /// The measured friction's part along the desired sliding direction, faded in with the
    /// desired tangential tip speed: `F̂_t = (F_t·w) w`, `w = v̂_t / sqrt(|v̂_t|² + ε_v²)` with
    /// `v̂_t` the desired tip rate's tangential part and ε_v = [`SLIDING_FADE_SPEED`]. It
    /// cancels the friction of a commanded slide and nothing at a held contact.
    Sliding,
    /// None: the friction acts on the arm and the vehicle as it is.
    Off,
}

impl FrictionFeedforward {
    /// The scenario file's name: `"auto"`, `"measured"`, `"sliding"` or `"off"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Measured => "measured",
            Self::Sliding => "sliding",
            Self::Off => "off",
        }
    }

    /// The law of a scenario file's name (`None` for an unknown name).
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Auto, Self::Measured, Self::Sliding, Self::Off]
            .into_iter()
            .find(|f| f.name() == name)
    }
}

/// The speed scale ε_v (m/s) of the `Sliding` friction feed-forward's fade-in: at this desired
/// tangential tip speed `|w| = 1/√2` (the plant's default regularisation speed of friction).
pub const SLIDING_FADE_SPEED: f64 = crate::environment::DEFAULT_FRICTION_VELOCITY;

/// Which law flies the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VehicleControl {
    /// The paper's cascade: thrust along body z, the attitude tilted to steer it.
    #[default]
    Cascade,
    /// The wrench controller of fully actuated layouts: a body force in three axes and a
    /// torque, the attitude held level.
    Wrench,
}

/// Switches of the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerOptions {
    /// The vehicle's control law (default the cascade).
    pub vehicle: VehicleControl,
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
    /// Approach speed (m/s) of force tracking: while F_d > 0 and the tip touches nothing,
    /// the desired tip advances along −n (towards the surface nearest the tip) at this speed;
    /// 0 (the default) is off, the paper's law.
    pub approach_speed: f64,
    /// The joint feed-forwards: the arm's gravity torque, the desired contact force and the
    /// measured friction mapped to the joints (on with CLIK, off for the paper's controller).
    pub joint_feedforward: bool,
    /// How the joint and vehicle feed-forwards treat the friction (the tangential part of the
    /// contact force); `Auto` by default.
    pub friction_feedforward: FrictionFeedforward,
    /// Settings of the closed-loop inverse kinematics.
    pub clik: ClikSettings,
    /// Sampled-data rate (Hz): the command is computed at `t_k = k / rate` from the state
    /// there and held until the next sample; 0 (the default) is continuous control, as the
    /// paper's Simulink model.
    pub rate: f64,
    /// Model predictive control instead of the cascade (`controller.kind = "mpc"`), with its
    /// horizon; `None`: the cascade (or the wrench controller).
    pub mpc: Option<crate::closed_loop::MpcConfig>,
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
            vehicle: VehicleControl::Cascade,
            coupling_compensation: false,
            contact_feedforward: true,
            joint_reference,
            impedance,
            force_integral: if clik && force {
                DEFAULT_FORCE_INTEGRAL
            } else {
                0.0
            },
            approach_speed: 0.0,
            joint_feedforward: clik,
            friction_feedforward: FrictionFeedforward::Auto,
            clik: ClikSettings::for_joints(n_joints),
            rate: 0.0,
            mpc: None,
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

impl References {
    /// Hover at `position` (constant references), yaw 0, the tip reference zero.
    pub fn hover_at(position: [f64; 3]) -> Self {
        Self {
            position: position.map(Signal::constant),
            yaw: 0.0,
            tip: std::array::from_fn(|_| Signal::constant(0.0)),
        }
    }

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
pub(super) fn analytic_arm_length(model: &Model, tip_frame: usize) -> Result<f64> {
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
pub(super) fn check_direct_references(sig: &[Signal], n_joints: usize) -> Result<()> {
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

/// F_d finite, K_fi and the sampled-data rate finite and non-negative, CLIK settings
/// positive.
pub(super) fn check_force_options(o: &ControllerOptions) -> Result<()> {
    if let ImpedanceMode::Force { f_d } = o.impedance
        && !f_d.is_finite()
    {
        return Err(Error::input("controller.force_reference", "must be finite"));
    }
    crate::error::check_non_negative("controller.force_integral", o.force_integral)?;
    crate::error::check_non_negative("controller.approach_speed", o.approach_speed)?;
    if o.approach_speed > 0.0 && !matches!(o.impedance, ImpedanceMode::Force { .. }) {
        return Err(Error::input(
            "controller.approach_speed",
            "needs force tracking (controller.force_reference)",
        ));
    }
    crate::error::check_non_negative("controller.rate", o.rate)?;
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
