//! Scenario files (TOML): every parameter of a run, the model included.
//!
//! A scenario file has the scenario's own keys (`name`, `t_end`, `output_rate`, `[solver]`,
//! `[initial]`, `[references]`, `[controller]`, `[gains]`, `[wall]`, `[envelope]`) and the model either
//! inline as a `[model]` table (a model file's content, `[model.base]`, `[[model.link]]`,
//! `[model.rotors]`, …) or by reference, `model_file = "vehicle.toml"` (relative to the
//! scenario file). Without either, the paper's model. `muav config default --scenario NAME`
//! prints a complete commented file for each built-in.
//!
//! Signals (references) are a number (constant) or a table with a `kind`:
//! `{ kind = "constant", value = 1.0 }`,
//! `{ kind = "quintic-ramp", from = 0.0, to = 0.1, start = 0.0, duration = 0.5 }`,
//! `{ kind = "sine", amplitude = 0.5, frequency = 0.5, phase = 0.0, offset = 0.0 }` (Hz),
//! `{ kind = "sum", terms = [ ... ] }` (the sum of signal tables).

use super::file_write::scenario_file;
use super::{DEFAULT_OUTPUT_RATE, InitialState, Scenario, SolverSettings};
use crate::closed_loop::{
    ClosedLoopBuilder, ControllerOptions, EnvelopeLimits, FrictionFeedforward, ImpedanceMode,
    JointReferenceMode, MpcConfig, References, VehicleControl,
};
use crate::control::{Gains, ImpedanceGains, JointGains, Pid, Signal};
use crate::environment::{ContactLaw, DEFAULT_FRICTION_VELOCITY, Shape, Surface, Wall};
use crate::error::{Error, Result};
use crate::model::{Model, ModelSpec, Warning, parse_toml};
use crate::optimal_control::{MpcSpec, OptimalControlSpec};
use crate::plant::{Environment, VehicleGeometry};
use crate::vehicle::{RotorSet, RotorsSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A signal given as a plain number (constant) or a signal table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SignalSpec {
    /// A constant.
    Value(f64),
    /// A signal table.
    Signal(Signal),
}

impl SignalSpec {
    fn signal(&self) -> Signal {
        match self {
            SignalSpec::Value(v) => Signal::constant(*v),
            SignalSpec::Signal(s) => s.clone(),
        }
    }
}

/// `[solver]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Relative tolerance.
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    pub atol: Option<f64>,
    /// Largest number of steps.
    pub max_steps: Option<usize>,
}

/// `[initial]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Vehicle position (m).
    pub position: [f64; 3],
    /// Euler angles φ, θ, ψ (rad), default level.
    pub attitude: Option<[f64; 3]>,
    /// Joint angles (rad), default zero.
    pub joints: Option<Vec<f64>>,
}

/// `[references]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferencesSpec {
    /// Position reference per world axis.
    pub position: [SignalSpec; 3],
    /// Yaw reference (rad).
    pub yaw: Option<f64>,
    /// Tip reference x_r along world x from the position reference, default 0 (shorthand
    /// for `tip = [tip_x, 0, 0]`).
    pub tip_x: Option<SignalSpec>,
    /// Tip reference per world axis, offsets from the position reference.
    pub tip: Option<[SignalSpec; 3]>,
}

/// The joint reference: `"inverse-kinematics"` or a list of signals (one per joint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointReferenceSpec {
    /// `"inverse-kinematics"`.
    Named(String),
    /// Direct references a_d(t).
    Signals(Vec<SignalSpec>),
}

/// `[controller]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The vehicle's law: `"cascade"` (default) or `"wrench"` (fully actuated layouts).
    pub vehicle: Option<String>,
    /// Newton–Euler coupling feed-forward.
    pub coupling_compensation: Option<bool>,
    /// Contact-wrench feed-forward, default on.
    pub contact_feedforward: Option<bool>,
    /// Joint reference source, default `"inverse-kinematics"`.
    pub joint_reference: Option<JointReferenceSpec>,
    /// Inverse kinematics: `"analytic"` (the paper's arm, its default) or `"clik"` (any arm,
    /// the default for other arms).
    pub arm_control: Option<String>,
    /// CLIK task axes, a list of `"x"`, `"y"`, `"z"`.
    pub task_axes: Option<Vec<String>>,
    /// Desired contact force F_d (N): force tracking (eq. 25); absent: trajectory tracking.
    pub force_reference: Option<f64>,
    /// Gain K_fi of the force integral (1/s); default 30 with CLIK force tracking, else 0.
    pub force_integral: Option<f64>,
    /// Approach speed (m/s) of force tracking out of contact; default 0 (off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub approach_speed: Option<f64>,
    /// The joint feed-forwards (gravity, desired force, friction); default on with CLIK.
    pub joint_feedforward: Option<bool>,
    /// What the feed-forwards cancel of the friction: `"auto"` (default), `"measured"`,
    /// `"sliding"` or `"off"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_feedforward: Option<String>,
    /// CLIK gains.
    pub clik: Option<ClikSpec>,
    /// Sampled-data rate (Hz); 0 or absent: continuous control.
    pub rate: Option<f64>,
    /// The controller: `"cascade"` (the default: the paper's, or the wrench controller of
    /// `vehicle`) or `"mpc"` (model predictive control, `[controller.mpc]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// `[controller.mpc]`: the MPC's horizon, costs and rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcSpec>,
}

/// `[controller.clik]`: the gains of the closed-loop inverse kinematics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClikSpec {
    /// Tip-error gain K_ik (1/s), default 50.
    pub k_ik: Option<f64>,
    /// Largest damping λ_max, default 0.02.
    pub lambda_max: Option<f64>,
    /// Singular value ε below which the damping sets in, default 0.03.
    pub epsilon: Option<f64>,
    /// Null-space posture gain k_0 (1/s), default 1.
    pub k_0: Option<f64>,
}

/// `[gains]`: every entry optional (defaults: the paper's gains; joint gains by the tip rule
/// with CLIK).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Position loop, world x and y.
    pub position_xy: Option<Pid>,
    /// Position loop, height z.
    pub position_z: Option<Pid>,
    /// Attitude loop, φ, θ, ψ.
    pub attitude: Option<[Pid; 3]>,
    /// Joint loops: one triple, a list (one per joint) or `"tip-rule"`.
    pub joint: Option<JointGains>,
    /// Impedance filter.
    pub impedance: Option<ImpedanceGains>,
}

/// `[wall]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// A point on the wall (world, m).
    pub point: [f64; 3],
    /// Normal out of the wall into free space.
    pub normal: [f64; 3],
    /// Stiffness k_e (N/m).
    pub stiffness: f64,
    /// Damping (N·s/m), default 0.
    pub damping: Option<f64>,
    /// Coulomb friction coefficient, default 0.
    pub friction: Option<f64>,
    /// Regularisation speed of the friction (m/s).
    pub friction_velocity: Option<f64>,
}

/// `[[surfaces]]`: one surface of any kind (`kind = "plane" | "sphere" | "cylinder" |
/// "box"` with its geometry keys) and its contact law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceSpec {
    /// The kind and its geometry.
    #[serde(flatten)]
    pub shape: Shape,
    /// Stiffness k_e (N/m).
    pub stiffness: f64,
    /// Damping (N·s/m), default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Coulomb friction coefficient, default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Regularisation speed of the friction (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_velocity: Option<f64>,
    /// Only the arm's contact points touch it (no vehicle collision check); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_only: Option<bool>,
}

/// `[contact]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// The frames that touch the surfaces (default `["tip"]`); only the tip is
    /// force-controlled.
    pub points: Option<Vec<String>>,
}

/// `[envelope]`: where the flight envelope ends (defaults 1.45 rad, 100 m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// Largest roll or pitch angle (rad).
    pub max_tilt: Option<f64>,
    /// Largest distance from the position reference (m).
    pub max_position_error: Option<f64>,
}

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name of the scenario (names the default output folder).
    pub name: String,
    /// One-line description.
    pub description: Option<String>,
    /// Duration (s).
    pub t_end: f64,
    /// Output sampling rate (Hz), default 1000.
    pub output_rate: Option<f64>,
    /// Run without and with coupling compensation and compare (paper Fig. 7).
    pub compare_compensation: Option<bool>,
    /// Integrator settings.
    pub solver: Option<SolverSpec>,
    /// Initial state.
    pub initial: InitialSpec,
    /// References.
    pub references: ReferencesSpec,
    /// Controller switches.
    pub controller: ControllerSpec,
    /// Gains (default: the paper's).
    pub gains: Option<GainsSpec>,
    /// The wall, if any.
    pub wall: Option<WallSpec>,
    /// Surfaces of any shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surfaces: Option<Vec<SurfaceSpec>>,
    /// Contact points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
    /// The flight envelope (default: [`EnvelopeLimits::default`]).
    pub envelope: Option<EnvelopeSpec>,
    /// The optimal control problem of `muav optimize`, if any.
    pub optimal_control: Option<OptimalControlSpec>,
    /// A model file, relative to the scenario file.
    pub model_file: Option<String>,
    /// The model inline.
    pub model: Option<toml::Value>,
}

fn prefixed(e: Error, prefix: &str) -> Error {
    match e {
        e @ Error::Input { .. } => Error::input_line(format!("{prefix}{e}")),
        e => e,
    }
}

/// Reads a model file's text: multibody model, rotors and warnings.
pub fn load_model_file(text: &str, path: &Path) -> Result<(Model, RotorSet, Vec<Warning>)> {
    let source = path.display().to_string();
    let (model, warnings, rotors) = crate::model::load_model_toml_in(text, &source, path.parent())?;
    let rotors = RotorsSpec::from_value(rotors)
        .and_then(|r| r.to_rotor_set())
        .map_err(|e| prefixed(e, &format!("{source}: ")))?;
    Ok((model, rotors, warnings))
}

/// Reads a scenario file's text (`path` names it in messages and anchors relative paths).
pub fn load_scenario(text: &str, path: &Path) -> Result<(Scenario, Vec<Warning>)> {
    let source = path.display().to_string();
    let spec: ScenarioSpec = parse_toml(text, &source)?;
    let pre = |e: Error| prefixed(e, &format!("{source}: "));
    let (model, rotors, warnings) = model_of(&spec, path, &source)?;
    let wall = spec.wall.as_ref().map(wall_of).transpose().map_err(pre)?;
    let mut sc = scenario_of(&spec, model, rotors, wall).map_err(pre)?;
    sc.system.options.mpc = mpc_of(&spec.controller, path).map_err(pre)?;
    sc.system.environment = environment_of(&spec, path).map_err(pre)?;
    sc.validate().map_err(pre)?;
    sc.closed_loop(None).map_err(pre)?;
    Ok((sc, warnings))
}

/// The MPC of `controller.kind = "mpc"` with `[controller.mpc]` (its `model_file` read
/// relative to the scenario file at `path`); `None` for the cascade.
fn mpc_of(c: &ControllerSpec, path: &Path) -> Result<Option<MpcConfig>> {
    let spec = match (c.kind.as_deref(), &c.mpc) {
        (None | Some("cascade"), None) => return Ok(None),
        (None | Some("cascade"), Some(_)) => {
            return Err(Error::input(
                "controller.mpc",
                "is the horizon of controller.kind = \"mpc\"; set that kind or remove the table",
            ));
        }
        (Some("mpc"), None) => {
            return Err(Error::input(
                "controller.mpc",
                "missing: controller.kind = \"mpc\" needs [controller.mpc] with knots, dt and costs",
            ));
        }
        (Some("mpc"), Some(spec)) => spec,
        (Some(other), _) => {
            return Err(Error::input(
                "controller.kind",
                format!("\"{other}\" is not \"cascade\" or \"mpc\""),
            ));
        }
    };
    spec.validate()?;
    let mut spec = spec.clone();
    let model = match &spec.model_file {
        None => None,
        Some(file) => {
            let field = "controller.mpc.model_file";
            let at = path.parent().unwrap_or(Path::new(".")).join(file);
            let at = std::fs::canonicalize(&at)
                .map_err(|e| Error::input(field, format!("{}: {e}", at.display())))?;
            let text = std::fs::read_to_string(&at)
                .map_err(|e| Error::input(field, format!("{}: {e}", at.display())))?;
            let (model, rotors, _) = load_model_file(&text, &at)
                .map_err(|e| Error::input_line(format!("{field}: {e}")))?;
            spec.model_file = Some(at.display().to_string());
            Some((model, rotors))
        }
    };
    Ok(Some(MpcConfig { spec, model }))
}

/// The model and rotors of a scenario file: from `model_file`, the `[model]` table, or the
/// paper's.
fn model_of(
    spec: &ScenarioSpec,
    path: &Path,
    source: &str,
) -> Result<(Model, RotorSet, Vec<Warning>)> {
    match (&spec.model_file, &spec.model) {
        (Some(_), Some(_)) => Err(Error::input_line(format!(
            "{source}: model_file: give either model_file or a [model] table, not both"
        ))),
        (Some(f), None) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(f);
            let t = std::fs::read_to_string(&p).map_err(|e| Error::Io {
                path: p.display().to_string(),
                source: e,
            })?;
            load_model_file(&t, &p)
        }
        (None, Some(v)) => {
            let m: ModelSpec = v.clone().try_into().map_err(|e: toml::de::Error| {
                Error::input_line(format!("{source}: model: {}", e.message().trim()))
            })?;
            let (model, w) = m.build(path.parent(), &format!("{source}: model"))?;
            let r = RotorsSpec::from_value(m.rotors.clone())
                .and_then(|r| r.to_rotor_set())
                .map_err(|e| prefixed(e, &format!("{source}: model.")))?;
            Ok((model, r, w))
        }
        (None, None) => Ok((Model::paper(), RotorSet::paper_default(), Vec::new())),
    }
}

/// The wall of `[wall]`; errors name the field (`wall.…`).
fn wall_of(w: &WallSpec) -> Result<Wall> {
    let pre = |e: Error| prefixed(e, "wall.");
    let mut wall = Wall::new(w.point, w.normal, w.stiffness).map_err(pre)?;
    if let Some(d) = w.damping {
        wall = wall.with_damping(d).map_err(pre)?;
    }
    if let Some(mu) = w.friction {
        let v = w
            .friction_velocity
            .unwrap_or(crate::environment::DEFAULT_FRICTION_VELOCITY);
        wall = wall.with_friction(mu, v).map_err(pre)?;
    }
    Ok(wall)
}

/// The surface of a `[[surfaces]]` entry; errors name the field without the entry's prefix.
fn surface_of(s: &SurfaceSpec) -> Result<Surface> {
    let mut law = ContactLaw::new(s.stiffness)?;
    if let Some(d) = s.damping {
        law = law.with_damping(d)?;
    }
    if s.friction.is_some() || s.friction_velocity.is_some() {
        let v = s.friction_velocity.unwrap_or(DEFAULT_FRICTION_VELOCITY);
        law = law.with_friction(s.friction.unwrap_or(0.0), v)?;
    }
    let surface = Surface::new(s.shape.clone(), law)?;
    Ok(surface.with_tip_only(s.tip_only.unwrap_or(false)))
}

/// The surfaces (errors name `surfaces[i].…`), contact points and vehicle geometry of a
/// scenario file.
fn environment_of(spec: &ScenarioSpec, path: &Path) -> Result<Environment> {
    let surfaces = spec.surfaces.as_deref().unwrap_or_default();
    let surfaces = surfaces
        .iter()
        .enumerate()
        .map(|(i, s)| surface_of(s).map_err(|e| prefixed(e, &format!("surfaces[{i}]."))))
        .collect::<Result<Vec<_>>>()?;
    let contact_points = spec
        .contact
        .as_ref()
        .and_then(|c| c.points.clone())
        .unwrap_or_default();
    let vehicle = vehicle_geometry_of(spec, path)?;
    Ok(Environment {
        surfaces,
        contact_points,
        vehicle,
    })
}

/// The vehicle's collision geometry from the model's `rotors.radius` and `base.size` (inline
/// or in the model file), each absent key from its default; errors name `model.…`.
fn vehicle_geometry_of(spec: &ScenarioSpec, path: &Path) -> Result<VehicleGeometry> {
    let file_model = match &spec.model_file {
        Some(f) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(f);
            let text = std::fs::read_to_string(&p).map_err(|e| Error::Io {
                path: p.display().to_string(),
                source: e,
            })?;
            toml::from_str::<toml::Value>(&text).ok()
        }
        None => None,
    };
    let mut g = VehicleGeometry::default();
    let Some(model) = spec.model.as_ref().or(file_model.as_ref()) else {
        return Ok(g);
    };
    if let Some(r) = model.get("rotors").and_then(|r| r.get("radius")) {
        g.rotor_radius = r
            .as_float()
            .or_else(|| r.as_integer().map(|i| i as f64))
            .ok_or_else(|| Error::input("model.rotors.radius", "must be a number"))?;
    }
    if let Some(s) = model.get("base").and_then(|b| b.get("size")) {
        g.base_size = s
            .clone()
            .try_into()
            .map_err(|_| Error::input("model.base.size", "must be three numbers [x, y, z] (m)"))?;
    }
    g.validate().map_err(|e| prefixed(e, "model."))?;
    Ok(g)
}

/// The scenario of a file's keys, every absent key from its default.
fn scenario_of(
    spec: &ScenarioSpec,
    model: Model,
    rotors: RotorSet,
    wall: Option<Wall>,
) -> Result<Scenario> {
    let n = model.n_joints();
    let options = controller_options(&spec.controller, &model)?;
    let clik = options.joint_reference == JointReferenceMode::Clik;
    let solver = spec.solver.as_ref();
    let solver_default = SolverSettings::default();
    let envelope = spec.envelope.as_ref();
    let envelope_default = EnvelopeLimits::default();
    Ok(Scenario {
        name: spec.name.clone(),
        description: spec.description.clone().unwrap_or_default(),
        system: ClosedLoopBuilder {
            model,
            rotors,
            wall,
            environment: Environment::default(),
            gains: gains_of(spec.gains.as_ref(), clik),
            options,
            references: references_of(&spec.references)?,
            envelope: EnvelopeLimits {
                max_tilt: envelope
                    .and_then(|e| e.max_tilt)
                    .unwrap_or(envelope_default.max_tilt),
                max_position_error: envelope
                    .and_then(|e| e.max_position_error)
                    .unwrap_or(envelope_default.max_position_error),
            },
        },
        initial: InitialState {
            position: spec.initial.position,
            attitude: spec.initial.attitude.unwrap_or([0.0; 3]),
            joints: spec.initial.joints.clone().unwrap_or_else(|| vec![0.0; n]),
        },
        t_end: spec.t_end,
        solver: SolverSettings {
            rtol: solver.and_then(|s| s.rtol).unwrap_or(solver_default.rtol),
            atol: solver.and_then(|s| s.atol).unwrap_or(solver_default.atol),
            max_steps: solver
                .and_then(|s| s.max_steps)
                .unwrap_or(solver_default.max_steps),
        },
        output_rate: spec.output_rate.unwrap_or(DEFAULT_OUTPUT_RATE),
        compare_compensation: spec.compare_compensation.unwrap_or(false),
        optimal_control: spec.optimal_control.clone(),
    })
}

/// The references of `[references]`: `tip` or its shorthand `tip_x`.
fn references_of(r: &ReferencesSpec) -> Result<References> {
    let tip = match (&r.tip, &r.tip_x) {
        (Some(_), Some(_)) => {
            return Err(Error::input(
                "references.tip_x",
                "give either tip = [x, y, z] or its shorthand tip_x, not both",
            ));
        }
        (Some(t), None) => t.each_ref().map(SignalSpec::signal),
        (None, x) => [
            x.as_ref().map_or(Signal::constant(0.0), SignalSpec::signal),
            Signal::constant(0.0),
            Signal::constant(0.0),
        ],
    };
    Ok(References {
        position: r.position.each_ref().map(SignalSpec::signal),
        yaw: r.yaw.unwrap_or(0.0),
        tip,
    })
}

/// The joint-reference source of `[controller]`: direct signals, or inverse kinematics,
/// analytic (the paper's arm's default) or CLIK (every other arm's default).
fn joint_reference_of(c: &ControllerSpec, model: &Model) -> Result<JointReferenceMode> {
    match &c.joint_reference {
        Some(JointReferenceSpec::Signals(v)) => {
            return Ok(JointReferenceMode::Direct(
                v.iter().map(SignalSpec::signal).collect(),
            ));
        }
        Some(JointReferenceSpec::Named(s)) if s != "inverse-kinematics" => {
            return Err(Error::input(
                "controller.joint_reference",
                format!("\"{s}\" is neither \"inverse-kinematics\" nor a list of signals"),
            ));
        }
        _ => {}
    }
    match c.arm_control.as_deref() {
        Some("analytic") => Ok(JointReferenceMode::InverseKinematics),
        Some("clik") => Ok(JointReferenceMode::Clik),
        None if model.n_joints() == 1 => Ok(JointReferenceMode::InverseKinematics),
        None => Ok(JointReferenceMode::Clik),
        Some(other) => Err(Error::input(
            "controller.arm_control",
            format!("\"{other}\" is neither \"analytic\" nor \"clik\""),
        )),
    }
}

/// The value of the scenario-file field at the dotted `key` (`"wall.stiffness"`,
/// `"gains.joint.kp"`, `"initial.position.2"` for an array entry) of `sc`'s file, `None` if
/// the file has no such field.
pub fn get_field(sc: &Scenario, key: &str) -> Option<toml::Value> {
    let doc: toml::Value = toml::from_str(&scenario_file(sc)).ok()?;
    key.split('.').try_fold(doc, |v, part| match v {
        toml::Value::Table(mut t) => t.remove(part),
        toml::Value::Array(mut a) => {
            let i: usize = part.parse().ok()?;
            (i < a.len()).then(|| a.swap_remove(i))
        }
        _ => None,
    })
}

/// `sc` with the scenario-file field at the dotted `key` set to `value`, loaded again through
/// [`load_scenario`] so that the value meets the checks (and messages) of a file; `path`
/// names the source in messages and anchors relative paths (an arm's URDF file). Tables on
/// the way are created when missing.
pub fn set_field(sc: &Scenario, key: &str, value: toml::Value, path: &Path) -> Result<Scenario> {
    let mut doc: toml::Value = toml::from_str(&scenario_file(sc))
        .map_err(|e| Error::input_line(format!("{key}: {}", e.message().trim())))?;
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(Error::input(
            key,
            "is not a dotted key (e.g. wall.stiffness)",
        ));
    }
    let (last, ways) = parts.split_last().unwrap_or((&"", &[]));
    let mut at = &mut doc;
    for (k, part) in ways.iter().enumerate() {
        let here = parts[..=k].join(".");
        at = match at {
            toml::Value::Table(t) => t
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            toml::Value::Array(a) => {
                let i = index(part, a.len(), &here)?;
                &mut a[i]
            }
            _ => return Err(Error::input(&here, "is a value, not a table")),
        };
    }
    match at {
        toml::Value::Table(t) => {
            t.insert(last.to_string(), value);
        }
        toml::Value::Array(a) => {
            let i = index(last, a.len(), key)?;
            a[i] = value;
        }
        _ => return Err(Error::input(&ways.join("."), "is a value, not a table")),
    }
    let text = toml::to_string(&doc).map_err(|e| Error::input(key, e))?;
    load_scenario(&text, path).map(|(sc, _)| sc)
}

fn index(part: &str, len: usize, key: &str) -> Result<usize> {
    match part.parse::<usize>() {
        Ok(i) if i < len => Ok(i),
        _ => Err(Error::input(
            key,
            format!("'{part}' is not an index of this array of {len} entries"),
        )),
    }
}

/// The controller options of `[controller]` for `model`, absent keys from
/// [`ControllerOptions::defaults_for`].
fn controller_options(c: &ControllerSpec, model: &Model) -> Result<ControllerOptions> {
    let impedance = match c.force_reference {
        Some(f_d) => ImpedanceMode::Force { f_d },
        None => ImpedanceMode::Trajectory,
    };
    let d =
        ControllerOptions::defaults_for(joint_reference_of(c, model)?, impedance, model.n_joints());
    let mut clik = d.clik;
    if let Some(axes) = &c.task_axes {
        clik.task_axes = task_axes_of(axes)?;
    }
    if let Some(k) = &c.clik {
        clik.k_ik = k.k_ik.unwrap_or(clik.k_ik);
        clik.lambda_max = k.lambda_max.unwrap_or(clik.lambda_max);
        clik.epsilon = k.epsilon.unwrap_or(clik.epsilon);
        clik.k_0 = k.k_0.unwrap_or(clik.k_0);
    }
    let vehicle = match c.vehicle.as_deref() {
        None | Some("cascade") => VehicleControl::Cascade,
        Some("wrench") => VehicleControl::Wrench,
        Some(other) => {
            return Err(Error::input(
                "controller.vehicle",
                format!("\"{other}\" is not \"cascade\" or \"wrench\""),
            ));
        }
    };
    let friction_feedforward = match c.friction_feedforward.as_deref() {
        None => d.friction_feedforward,
        Some(name) => FrictionFeedforward::from_name(name).ok_or_else(|| {
            Error::input(
                "controller.friction_feedforward",
                format!("\"{name}\" is not \"auto\", \"measured\", \"sliding\" or \"off\""),
            )
        })?,
    };
    Ok(ControllerOptions {
        vehicle,
        friction_feedforward,
        coupling_compensation: c.coupling_compensation.unwrap_or(d.coupling_compensation),
        contact_feedforward: c.contact_feedforward.unwrap_or(d.contact_feedforward),
        force_integral: c.force_integral.unwrap_or(d.force_integral),
        approach_speed: c.approach_speed.unwrap_or(d.approach_speed),
        joint_feedforward: c.joint_feedforward.unwrap_or(d.joint_feedforward),
        clik,
        rate: c.rate.unwrap_or(d.rate),
        ..d
    })
}

/// `["x", "z"]` → `[true, false, true]`.
fn task_axes_of(axes: &[String]) -> Result<[bool; 3]> {
    let mut on = [false; 3];
    for a in axes {
        let k = match a.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(Error::input(
                    "controller.task_axes",
                    format!("\"{a}\" is not one of \"x\", \"y\", \"z\""),
                ));
            }
        };
        on[k] = true;
    }
    Ok(on)
}

/// The gains of `[gains]`, missing entries from [`Gains::defaults_for`].
fn gains_of(g: Option<&GainsSpec>, clik: bool) -> Gains {
    let mut gains = Gains::defaults_for(clik);
    let Some(g) = g else { return gains };
    gains.position_xy = g.position_xy.unwrap_or(gains.position_xy);
    gains.position_z = g.position_z.unwrap_or(gains.position_z);
    gains.attitude = g.attitude.unwrap_or(gains.attitude);
    gains.impedance = g.impedance.unwrap_or(gains.impedance);
    if let Some(j) = &g.joint {
        gains.joint = j.clone();
    }
    gains
}
