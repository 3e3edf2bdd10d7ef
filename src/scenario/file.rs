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

use super::{InitialState, Scenario, SolverSettings};
use crate::closed_loop::{
    ClikSettings, ControllerOptions, EnvelopeLimits, ImpedanceMode, JointReferenceMode, References,
};
use crate::control::{GainRule, Gains, ImpedanceGains, JointGains, Pid, Signal};
use crate::environment::Wall;
use crate::error::{Error, Result};
use crate::model::{Model, ModelSpec, Warning, default_model_toml, parse_toml};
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
    /// The joint feed-forwards (gravity, desired force, friction); default on with CLIK.
    pub joint_feedforward: Option<bool>,
    /// CLIK gains.
    pub clik: Option<ClikSpec>,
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
    /// The flight envelope (default: [`EnvelopeLimits::default`]).
    pub envelope: Option<EnvelopeSpec>,
    /// A model file, relative to the scenario file.
    pub model_file: Option<String>,
    /// The model inline.
    pub model: Option<toml::Value>,
}

fn prefixed(e: Error, prefix: &str) -> Error {
    match e {
        Error::Input(m) => Error::Input(format!("{prefix}{m}")),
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
    let (model, rotors, warnings) = match (&spec.model_file, &spec.model) {
        (Some(_), Some(_)) => {
            return Err(Error::Input(format!(
                "{source}: model_file: give either model_file or a [model] table, not both"
            )));
        }
        (Some(f), None) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(f);
            let t = std::fs::read_to_string(&p).map_err(|e| Error::Io {
                path: p.display().to_string(),
                source: e,
            })?;
            load_model_file(&t, &p)?
        }
        (None, Some(v)) => {
            let m: ModelSpec = v.clone().try_into().map_err(|e: toml::de::Error| {
                Error::Input(format!("{source}: model: {}", e.message().trim()))
            })?;
            let (model, w) = m.build(path.parent(), &format!("{source}: model"))?;
            let r = RotorsSpec::from_value(m.rotors.clone())
                .and_then(|r| r.to_rotor_set())
                .map_err(|e| prefixed(e, &format!("{source}: model.")))?;
            (model, r, w)
        }
        (None, None) => (Model::paper(), RotorSet::paper_default(), Vec::new()),
    };
    let wall = match &spec.wall {
        None => None,
        Some(w) => {
            let mut wall = Wall::new(w.point, w.normal, w.stiffness)
                .map_err(|e| prefixed(e, &format!("{source}: wall.")))?;
            if let Some(d) = w.damping {
                wall = wall
                    .with_damping(d)
                    .map_err(|e| prefixed(e, &format!("{source}: wall.")))?;
            }
            if let Some(mu) = w.friction {
                let v = w
                    .friction_velocity
                    .unwrap_or(crate::environment::DEFAULT_FRICTION_VELOCITY);
                wall = wall
                    .with_friction(mu, v)
                    .map_err(|e| prefixed(e, &format!("{source}: wall.")))?;
            }
            Some(wall)
        }
    };
    let n = model.n_joints();
    let options = controller_options(&spec.controller, &model).map_err(pre)?;
    let clik = options.joint_reference == JointReferenceMode::Clik;
    let gains = gains_of(spec.gains.as_ref(), clik);
    let solver = spec.solver.clone().unwrap_or(SolverSpec {
        rtol: None,
        atol: None,
        max_steps: None,
    });
    let defaults = SolverSettings::default();
    let sc = Scenario {
        name: spec.name.clone(),
        description: spec.description.clone().unwrap_or_default(),
        model,
        rotors,
        wall,
        gains,
        options,
        references: references_of(&spec.references).map_err(pre)?,
        initial: InitialState {
            position: spec.initial.position,
            attitude: spec.initial.attitude.unwrap_or([0.0; 3]),
            joints: spec.initial.joints.clone().unwrap_or_else(|| vec![0.0; n]),
        },
        t_end: spec.t_end,
        solver: SolverSettings {
            rtol: solver.rtol.unwrap_or(defaults.rtol),
            atol: solver.atol.unwrap_or(defaults.atol),
            max_steps: solver.max_steps.unwrap_or(defaults.max_steps),
        },
        output_rate: spec.output_rate.unwrap_or(1000.0),
        compare_compensation: spec.compare_compensation.unwrap_or(false),
        envelope: {
            let d = EnvelopeLimits::default();
            let e = spec.envelope.as_ref();
            EnvelopeLimits {
                max_tilt: e.and_then(|e| e.max_tilt).unwrap_or(d.max_tilt),
                max_position_error: e
                    .and_then(|e| e.max_position_error)
                    .unwrap_or(d.max_position_error),
            }
        },
    };
    sc.validate().map_err(pre)?;
    sc.closed_loop(None).map_err(pre)?;
    Ok((sc, warnings))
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
        .map_err(|e| Error::Input(format!("{key}: {}", e.message().trim())))?;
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

/// The controller options of `[controller]` for `model`.
fn controller_options(c: &ControllerSpec, model: &Model) -> Result<ControllerOptions> {
    let joint_reference = joint_reference_of(c, model)?;
    let is_clik = joint_reference == JointReferenceMode::Clik;
    let impedance = match c.force_reference {
        Some(f_d) => ImpedanceMode::Force { f_d },
        None => ImpedanceMode::Trajectory,
    };
    let mut clik = ClikSettings::for_joints(model.n_joints());
    if let Some(axes) = &c.task_axes {
        clik.task_axes = task_axes_of(axes)?;
    }
    if let Some(k) = &c.clik {
        clik.k_ik = k.k_ik.unwrap_or(clik.k_ik);
        clik.lambda_max = k.lambda_max.unwrap_or(clik.lambda_max);
        clik.epsilon = k.epsilon.unwrap_or(clik.epsilon);
        clik.k_0 = k.k_0.unwrap_or(clik.k_0);
    }
    let default_integral = if is_clik && c.force_reference.is_some() {
        DEFAULT_FORCE_INTEGRAL
    } else {
        0.0
    };
    Ok(ControllerOptions {
        coupling_compensation: c.coupling_compensation.unwrap_or(false),
        contact_feedforward: c.contact_feedforward.unwrap_or(true),
        joint_reference,
        impedance,
        force_integral: c.force_integral.unwrap_or(default_integral),
        joint_feedforward: c.joint_feedforward.unwrap_or(is_clik),
        clik,
    })
}

/// Default gain K_fi of the force integral with CLIK force tracking (1/s).
pub const DEFAULT_FORCE_INTEGRAL: f64 = 30.0;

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

/// The gains of `[gains]`, missing entries from the defaults (joint gains by the tip rule
/// with CLIK).
fn gains_of(g: Option<&GainsSpec>, clik: bool) -> Gains {
    let mut gains = Gains::default();
    if clik {
        gains.joint = JointGains::TipRule(GainRule::TipRule);
    }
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

/// The default model file: the paper's multibody model and rotors, every field commented.
pub fn default_model_file() -> String {
    format!(
        "{}\n{}",
        default_model_toml(),
        crate::vehicle::default_rotors_toml()
    )
}

/// Moves a model file's tables under `[model]` (headers and commented-out headers alike).
fn nest_model(text: &str) -> String {
    let mut out = String::from("[model]\n");
    for line in text.lines() {
        let (lead, rest) = match line.strip_prefix("# ") {
            Some(r) if r.starts_with('[') => ("# ", r),
            _ => ("", line),
        };
        let nested = if let Some(r) = rest.strip_prefix("[[") {
            format!("{lead}[[model.{r}")
        } else if rest.starts_with('[') && !rest.starts_with("[0") && rest.ends_with(']')
            || rest.starts_with('[')
                && rest.contains("] ")
                && rest.find(']') == rest.rfind(']')
                && !rest.contains(',')
        {
            format!("{lead}[model.{}", &rest[1..])
        } else {
            line.to_string()
        };
        out.push_str(&nested);
        out.push('\n');
    }
    out
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn signal_toml(s: &Signal) -> String {
    match *s {
        Signal::Sum { ref terms } => format!(
            "{{ kind = \"sum\", terms = [{}] }}",
            terms
                .iter()
                .map(|t| match t {
                    Signal::Constant { value } =>
                        format!("{{ kind = \"constant\", value = {} }}", num(*value)),
                    t => signal_toml(t),
                })
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Signal::Constant { value } => num(value),
        Signal::QuinticRamp {
            from,
            to,
            start,
            duration,
        } => format!(
            "{{ kind = \"quintic-ramp\", from = {}, to = {}, start = {}, duration = {} }}",
            num(from),
            num(to),
            num(start),
            num(duration)
        ),
        Signal::Sine {
            amplitude,
            frequency,
            phase,
            offset,
        } => format!(
            "{{ kind = \"sine\", amplitude = {}, frequency = {}, phase = {}, offset = {} }}",
            num(amplitude),
            num(frequency),
            num(phase),
            num(offset)
        ),
    }
}

fn pid(p: &crate::control::Pid) -> String {
    format!(
        "{{ kp = {}, ki = {}, kd = {} }}",
        num(p.kp),
        num(p.ki),
        num(p.kd)
    )
}

/// A complete, commented scenario file for `sc` that loads back to the same scenario.
pub fn scenario_file(sc: &Scenario) -> String {
    let mut s = String::new();
    let r = &sc.references;
    s += &format!(
        "# muav scenario file: {}\n# {}\n\n",
        sc.name, sc.description
    );
    s += &format!("name = {}\n", toml::Value::String(sc.name.clone()));
    s += &format!(
        "description = {}\n",
        toml::Value::String(sc.description.clone())
    );
    s += &format!("t_end = {}              # duration (s)\n", num(sc.t_end));
    s += &format!(
        "output_rate = {}      # timeseries.csv sampling rate (Hz), from the dense output\n",
        num(sc.output_rate)
    );
    s += &format!(
        "compare_compensation = {} # run without and with coupling compensation (paper Fig. 7)\n\n",
        sc.compare_compensation
    );
    s += "[solver]                   # Dormand-Prince 5(4) with Hairer's step control (like ode45)\n";
    s += &format!(
        "rtol = {}\natol = {}\nmax_steps = {}\n\n",
        num(sc.solver.rtol),
        num(sc.solver.atol),
        sc.solver.max_steps
    );
    s += "[initial]                  # the vehicle starts at rest\n";
    let i = &sc.initial;
    s += &format!(
        "position = [{}, {}, {}]   # world (m), z up\n",
        num(i.position[0]),
        num(i.position[1]),
        num(i.position[2])
    );
    s += &format!(
        "attitude = [{}, {}, {}]   # Euler angles phi, theta, psi (rad), ZYX\n",
        num(i.attitude[0]),
        num(i.attitude[1]),
        num(i.attitude[2])
    );
    s += &format!(
        "joints = [{}]            # joint angles (rad)\n\n",
        i.joints
            .iter()
            .map(|v| num(*v))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += "# A signal is a number (constant) or a table: { kind = \"constant\", value = .. },\n";
    s += "# { kind = \"quintic-ramp\", from, to, start, duration }, { kind = \"sine\", amplitude, frequency (Hz), phase, offset },\n# { kind = \"sum\", terms = [signal tables] }\n";
    s += "[references]\n";
    s += &format!(
        "position = [{}, {}, {}]   # vehicle position reference per world axis (m)\n",
        signal_toml(&r.position[0]),
        signal_toml(&r.position[1]),
        signal_toml(&r.position[2])
    );
    s += &format!("yaw = {}                  # psi_r (rad)\n", num(r.yaw));
    s += &format!(
        "tip = [{}, {}, {}]   # tip reference x_r per world axis from the position reference (m); tip_x = .. is short for [tip_x, 0, 0]\n\n",
        signal_toml(&r.tip[0]),
        signal_toml(&r.tip[1]),
        signal_toml(&r.tip[2])
    );
    s += "[controller]\n";
    s += &format!(
        "coupling_compensation = {}   # Newton-Euler coupling feed-forward (paper Fig. 7)\n",
        sc.options.coupling_compensation
    );
    s += &format!(
        "contact_feedforward = {}     # cancel the measured wall force and torque at the vehicle; false = the paper's plain controller\n",
        sc.options.contact_feedforward
    );
    let o = &sc.options;
    match &o.joint_reference {
        JointReferenceMode::InverseKinematics => {
            s += "joint_reference = \"inverse-kinematics\"   # IK of the desired tip, or a list of signals a_d(t), one per joint\n";
            s += "arm_control = \"analytic\"   # the paper's arm; \"clik\": closed-loop inverse kinematics for any arm\n";
        }
        JointReferenceMode::Clik => {
            s += "joint_reference = \"inverse-kinematics\"   # IK of the desired tip, or a list of signals a_d(t), one per joint\n";
            s += "arm_control = \"clik\"   # closed-loop inverse kinematics (damped least squares); \"analytic\": the paper's arm only\n";
            let axes: Vec<String> = ["x", "y", "z"]
                .iter()
                .zip(o.clik.task_axes)
                .filter(|(_, on)| *on)
                .map(|(a, _)| format!("\"{a}\""))
                .collect();
            s += &format!(
                "task_axes = [{}]   # world axes the tip follows\n",
                axes.join(", ")
            );
            let c = &o.clik;
            s += &format!(
                "clik = {{ k_ik = {}, lambda_max = {}, epsilon = {}, k_0 = {} }}   # tip-error gain (1/s), damping, its singular-value threshold, null-space gain (1/s)\n",
                num(c.k_ik),
                num(c.lambda_max),
                num(c.epsilon),
                num(c.k_0)
            );
        }
        JointReferenceMode::Direct(v) => {
            s += &format!(
                "joint_reference = [{}]   # a_d(t) per joint, or \"inverse-kinematics\"\n",
                v.iter().map(signal_toml).collect::<Vec<_>>().join(", ")
            )
        }
    }
    match sc.options.impedance {
        ImpedanceMode::Force { f_d } => {
            s += &format!(
                "force_reference = {}   # F_d (N): force tracking, E = F_d - f (eq. 25) + K_fi z_f\n",
                num(f_d)
            )
        }
        ImpedanceMode::Trajectory => {
            s += "# force_reference = 1.0   # F_d (N): force tracking (eq. 25); absent = trajectory tracking, E = -f\n"
        }
    }
    s += &format!(
        "force_integral = {}   # K_fi (1/s): integral action on F_d - f while in contact; 0 = the paper's eq. 25\n",
        num(o.force_integral)
    );
    s += &format!(
        "joint_feedforward = {}   # gravity torque, desired force and friction mapped to the joints\n\n",
        o.joint_feedforward
    );
    let g = &sc.gains;
    s += "[gains]                    # the paper's defaults; a = Kp e + Ki ∫e + Kd ė per loop\n";
    s += &format!(
        "position_xy = {}\nposition_z = {}\n",
        pid(&g.position_xy),
        pid(&g.position_z)
    );
    s += &format!(
        "attitude = [{}, {}, {}]   # phi, theta, psi\n",
        pid(&g.attitude[0]),
        pid(&g.attitude[1]),
        pid(&g.attitude[2])
    );
    let joint = match &g.joint {
        JointGains::All(p) => pid(p),
        JointGains::Each(v) => format!("[{}]", v.iter().map(pid).collect::<Vec<_>>().join(", ")),
        JointGains::TipRule(_) => "\"tip-rule\"".to_string(),
    };
    s += &format!(
        "joint = {joint}   # paper eq. (22): one triple, one per joint, or \"tip-rule\"\n"
    );
    s += &format!(
        "impedance = {{ m_d = {}, b_d = {}, k_d = {} }}   # M_d c'' + B_d c' + K_d c = E (eqs. 17-21)\n\n",
        num(g.impedance.m_d),
        num(g.impedance.b_d),
        num(g.impedance.k_d)
    );
    match &sc.wall {
        Some(w) => {
            let (p, n) = (w.point(), w.normal());
            s += "[wall]                     # a plane fixed in the world: F = k_e depth n (+ damping, friction) while the tip is inside\n";
            s += &format!(
                "point = [{}, {}, {}]\nnormal = [{}, {}, {}]   # out of the wall, into free space\n",
                num(p[0]),
                num(p[1]),
                num(p[2]),
                num(n[0]),
                num(n[1]),
                num(n[2])
            );
            s += &format!(
                "stiffness = {}   # k_e (N/m)\ndamping = {}\nfriction = {}\n",
                num(w.stiffness()),
                num(w.damping()),
                num(w.friction())
            );
            if w.friction() > 0.0 {
                s += &format!("friction_velocity = {}\n", num(w.friction_velocity()));
            }
            s += "\n";
        }
        None => {
            s += "# [wall]   # absent: free flight. point = [..], normal = [..], stiffness = 100.0\n\n"
        }
    }
    s += "[envelope]                 # the simulator stops (exit code 1) and a Lyapunov run counts control as lost beyond\n";
    s += &format!(
        "max_tilt = {}            # |roll| or |pitch| (rad), at most 1.5\nmax_position_error = {}   # distance from the position reference (m)\n\n",
        num(sc.envelope.max_tilt),
        num(sc.envelope.max_position_error)
    );
    s += "# The model (a model file's content under [model]; or model_file = \"vehicle.toml\")\n";
    let model_text = if sc.model == Model::paper() {
        default_model_toml()
    } else {
        ModelSpec::from_model(&sc.model).to_toml_commented()
    };
    s += &nest_model(&format!(
        "{}\n{}",
        model_text,
        RotorsSpec::from_rotor_set(&sc.rotors).to_toml()
    ));
    s
}
