//! Writing scenario and model files from the serde types that read them ([`ScenarioSpec`],
//! [`ModelSpec`], [`RotorsSpec`]), commented from one table of field docs per format.

use super::Scenario;
use super::file::{
    ClikSpec, ContactSpec, ControllerSpec, EnvelopeSpec, GainsSpec, InitialSpec,
    JointReferenceSpec, ReferencesSpec, ScenarioSpec, SignalSpec, SolverSpec, SurfaceSpec,
    WallSpec,
};
use crate::closed_loop::{
    ControllerOptions, FrictionFeedforward, ImpedanceMode, JointReferenceMode, VehicleControl,
};
use crate::control::Signal;
use crate::environment::{DEFAULT_FRICTION_VELOCITY, Surface, Wall};
use crate::model::{
    DEFAULT_MODEL_HEADER, DocTables, FieldDoc, MODEL_DOCS, Model, ModelSpec, commented_toml,
};
use crate::plant::VehicleGeometry;
use crate::vehicle::{ROTORS_DOCS, RotorSet, RotorsSpec};

/// The comment on every key of a scenario file that is not part of its model.
pub const SCENARIO_DOCS: &[FieldDoc] = &[
    FieldDoc::new("name", "names the default output folder"),
    FieldDoc::new("description", ""),
    FieldDoc::new("t_end", "duration (s)"),
    FieldDoc::new(
        "output_rate",
        "timeseries.csv sampling rate (Hz), from the dense output",
    ),
    FieldDoc::new(
        "compare_compensation",
        "run without and with coupling compensation (paper Fig. 7)",
    ),
    FieldDoc::section(
        "solver",
        "Dormand-Prince 5(4) with Hairer's step control (like ode45)",
    ),
    FieldDoc::new("solver.rtol", "relative tolerance"),
    FieldDoc::new("solver.atol", "absolute tolerance"),
    FieldDoc::new("solver.max_steps", "largest number of steps"),
    FieldDoc::section("initial", "the vehicle starts at rest"),
    FieldDoc::new("initial.position", "world (m), z up"),
    FieldDoc::new(
        "initial.attitude",
        "Euler angles phi, theta, psi (rad), ZYX",
    ),
    FieldDoc::new("initial.joints", "joint angles (rad)"),
    FieldDoc::section("references", "").above(
        "A signal is a number (constant) or a table: { kind = \"constant\", value = .. },\n\
         { kind = \"quintic-ramp\", from, to, start, duration }, { kind = \"sine\", amplitude, frequency (Hz), phase, offset },\n\
         { kind = \"sum\", terms = [signal tables] }",
    ),
    FieldDoc::new(
        "references.position",
        "vehicle position reference per world axis (m)",
    ),
    FieldDoc::new("references.yaw", "psi_r (rad)"),
    FieldDoc::new(
        "references.tip",
        "tip reference x_r per world axis from the position reference (m); tip_x = .. is short for [tip_x, 0, 0]",
    ),
    FieldDoc::section("controller", ""),
    FieldDoc::new(
        "controller.vehicle",
        "cascade (the paper's) or wrench: body force and torque, level attitude (fully actuated rotors only)",
    ),
    FieldDoc::new(
        "controller.coupling_compensation",
        "Newton-Euler coupling feed-forward (paper Fig. 7)",
    ),
    FieldDoc::new(
        "controller.contact_feedforward",
        "cancel the measured wall force and torque at the vehicle; false = the paper's plain controller",
    ),
    FieldDoc::new(
        "controller.joint_reference",
        "\"inverse-kinematics\" of the desired tip, or a list of signals a_d(t), one per joint",
    ),
    FieldDoc::new(
        "controller.arm_control",
        "\"analytic\": the paper's arm; \"clik\": closed-loop inverse kinematics (damped least squares), any arm",
    ),
    FieldDoc::new("controller.task_axes", "world axes the tip follows"),
    FieldDoc::new(
        "controller.force_reference",
        "F_d (N): force tracking, E = F_d - f (eq. 25) + K_fi z_f; absent = trajectory tracking, E = -f",
    )
    .absent("1.0"),
    FieldDoc::new(
        "controller.force_integral",
        "K_fi (1/s): integral action on F_d - f while in contact; 0 = the paper's eq. 25",
    ),
    FieldDoc::new(
        "controller.approach_speed",
        "approach speed (m/s): with F_d > 0 and no contact the desired tip advances along -n at this speed until it touches; 0 = off",
    ),
    FieldDoc::new(
        "controller.joint_feedforward",
        "gravity torque, desired force and friction mapped to the joints",
    ),
    FieldDoc::new(
        "controller.friction_feedforward",
        "friction cancelled by the feed-forwards: \"measured\", \"sliding\" (along a commanded slide only), \"off\"; default \"auto\": sliding for a redundant arm, else measured",
    ),
    FieldDoc::new(
        "controller.rate",
        "sampled-data rate (Hz): the command is held between samples; 0 is continuous",
    ),
    FieldDoc::new(
        "controller.kind",
        "cascade (the paper's loops, or the wrench controller) or mpc: Box-FDDP over the plant each sample",
    ),
    FieldDoc::section(
        "controller.mpc",
        "model predictive control: the horizon solved at each sample instant of its rate",
    ),
    FieldDoc::new("controller.mpc.knots", "knots N of the horizon"),
    FieldDoc::new("controller.mpc.dt", "knot length (s)"),
    FieldDoc::new(
        "controller.mpc.iterations",
        "Box-FDDP iterations per control step, warm-started from the last solution shifted by one knot",
    ),
    FieldDoc::new(
        "controller.mpc.rate",
        "control steps per second (Hz); absent: controller.rate",
    ),
    FieldDoc::new(
        "controller.mpc.integrator",
        "\"euler\" (semi-implicit) or \"rk4\"",
    ),
    FieldDoc::new(
        "controller.mpc.costs",
        "as optimal_control.costs; absent targets follow references.tip, references.position, force_reference",
    ),
    FieldDoc::new(
        "controller.mpc.friction_velocity",
        "friction regularisation speed (m/s) of the MPC's model; absent: the surfaces'",
    ),
    FieldDoc::new(
        "controller.mpc.model_file",
        "the MPC's own model (model mismatch); absent: the flown model",
    ),
    FieldDoc::new(
        "controller.mpc.force_integral",
        "K_fi (1/s): the force term's target F_d + K_fi z_f, z_f the integral of F_d - f in contact; absent: F_d",
    ),
    FieldDoc::new(
        "controller.clik",
        "tip-error gain (1/s), damping, its singular-value threshold, null-space gain (1/s)",
    ),
    FieldDoc::section(
        "gains",
        "the paper's defaults; a = Kp e + Ki ∫e + Kd ė per loop",
    ),
    FieldDoc::new("gains.position_xy", "world x and y"),
    FieldDoc::new("gains.position_z", "height z"),
    FieldDoc::new("gains.attitude", "phi, theta, psi"),
    FieldDoc::new(
        "gains.joint",
        "paper eq. (22): one triple, one per joint, or \"tip-rule\"",
    ),
    FieldDoc::new(
        "gains.impedance",
        "M_d c'' + B_d c' + K_d c = E (eqs. 17-21)",
    ),
    FieldDoc::section(
        "wall",
        "a plane fixed in the world: F = k_e depth n (+ damping, friction) while the tip is inside",
    )
    .absent("[wall]   # absent: free flight. point = [..], normal = [..], stiffness = 100.0"),
    FieldDoc::new("wall.point", "a point on the wall (world, m)"),
    FieldDoc::new("wall.normal", "out of the wall, into free space"),
    FieldDoc::new("wall.stiffness", "k_e (N/m)"),
    FieldDoc::new("wall.damping", "N s/m"),
    FieldDoc::new("wall.friction", "Coulomb friction coefficient mu"),
    FieldDoc::new(
        "wall.friction_velocity",
        "regularisation speed of the friction (m/s)",
    ),
    FieldDoc::section(
        "envelope",
        "the simulator stops (exit code 1) and a Lyapunov run counts control as lost beyond",
    ),
    FieldDoc::new(
        "envelope.max_tilt",
        "|roll| or |pitch| (rad), at most 1.5",
    ),
    FieldDoc::new(
        "envelope.max_position_error",
        "distance from the position reference (m)",
    ),
    FieldDoc::section(
        "optimal_control",
        "the trajectory optimization of muav optimize (Box-FDDP over the plant)",
    ),
    FieldDoc::new("optimal_control.knots", "number of knots N"),
    FieldDoc::new("optimal_control.dt", "knot length (s)"),
    FieldDoc::new(
        "optimal_control.integrator",
        "\"euler\" (semi-implicit) or \"rk4\"",
    ),
    FieldDoc::new("optimal_control.max_iterations", "largest number of iterations"),
    FieldDoc::new(
        "optimal_control.tolerance",
        "stop when the expected improvement is below",
    ),
    FieldDoc::new(
        "optimal_control.costs",
        "{ kind, weight, weights, terminal_weight, target, reference } each",
    ),
    FieldDoc::section("model", "").above(
        "The model (a model file's content under [model]; or model_file = \"vehicle.toml\")",
    ),
];

/// Every doc table of a scenario file.
const SCENARIO_FILE_DOCS: DocTables<'static> = &[
    ("", SCENARIO_DOCS),
    ("model.", MODEL_DOCS),
    ("model.rotors.", ROTORS_DOCS),
];

/// Every doc table of a model file.
const MODEL_FILE_DOCS: DocTables<'static> = &[("", MODEL_DOCS), ("rotors.", ROTORS_DOCS)];

/// The model file's spec of `model` with `rotors` as its `[rotors]` table.
fn model_spec(model: &Model, rotors: &RotorSet) -> ModelSpec {
    ModelSpec {
        rotors: toml::Value::try_from(RotorsSpec::from_rotor_set(rotors)).ok(),
        ..ModelSpec::from_model(model)
    }
}

/// The default model file: the paper's multibody model and rotors, every field commented.
pub fn default_model_file() -> String {
    let spec = model_spec(&Model::paper(), &RotorSet::paper_default());
    let body = commented_toml(&spec, MODEL_FILE_DOCS).expect("a model spec is valid TOML");
    format!("{DEFAULT_MODEL_HEADER}\n{body}")
}

/// A complete, commented scenario file for `sc` that loads back to the same scenario.
pub fn scenario_file(sc: &Scenario) -> String {
    let spec = ScenarioSpec::from_scenario(sc);
    let body = commented_toml(&spec, SCENARIO_FILE_DOCS).expect("a scenario spec is valid TOML");
    format!(
        "# muav scenario file: {}\n# {}\n\n{body}",
        sc.name, sc.description
    )
}

impl From<&Signal> for SignalSpec {
    fn from(s: &Signal) -> Self {
        match s {
            Signal::Constant { value } => SignalSpec::Value(*value),
            s => SignalSpec::Signal(s.clone()),
        }
    }
}

impl ScenarioSpec {
    /// The spec of `sc` with every key given: written out, it loads back to `sc`.
    pub fn from_scenario(sc: &Scenario) -> Self {
        let r = &sc.system.references;
        let g = &sc.system.gains;
        let env = &sc.system.environment;
        Self {
            name: sc.name.clone(),
            description: Some(sc.description.clone()),
            t_end: sc.t_end,
            output_rate: Some(sc.output_rate),
            compare_compensation: Some(sc.compare_compensation),
            solver: Some(SolverSpec {
                rtol: Some(sc.solver.rtol),
                atol: Some(sc.solver.atol),
                max_steps: Some(sc.solver.max_steps),
            }),
            initial: InitialSpec {
                position: sc.initial.position,
                attitude: Some(sc.initial.attitude),
                joints: Some(sc.initial.joints.clone()),
            },
            references: ReferencesSpec {
                position: r.position.each_ref().map(SignalSpec::from),
                yaw: Some(r.yaw),
                tip_x: None,
                tip: Some(r.tip.each_ref().map(SignalSpec::from)),
            },
            controller: ControllerSpec::from_options(&sc.system.options),
            gains: Some(GainsSpec {
                position_xy: Some(g.position_xy),
                position_z: Some(g.position_z),
                attitude: Some(g.attitude),
                joint: Some(g.joint.clone()),
                impedance: Some(g.impedance),
            }),
            wall: sc.system.wall.as_ref().map(WallSpec::from_wall),
            surfaces: (!env.surfaces.is_empty())
                .then(|| env.surfaces.iter().map(SurfaceSpec::from_surface).collect()),
            contact: (!env.contact_points.is_empty()).then(|| ContactSpec {
                points: Some(env.contact_points.clone()),
            }),
            envelope: Some(EnvelopeSpec {
                max_tilt: Some(sc.system.envelope.max_tilt),
                max_position_error: Some(sc.system.envelope.max_position_error),
            }),
            optimal_control: sc.optimal_control.clone(),
            model_file: None,
            model: toml::Value::try_from(model_spec(&sc.system.model, &sc.system.rotors))
                .ok()
                .map(|m| with_geometry(m, &env.vehicle)),
        }
    }
}

impl ControllerSpec {
    /// The `[controller]` table of `o`; the CLIK keys only where CLIK is on.
    fn from_options(o: &ControllerOptions) -> Self {
        let clik = o.joint_reference == JointReferenceMode::Clik;
        let (joint_reference, arm_control) = match &o.joint_reference {
            JointReferenceMode::Direct(v) => (
                JointReferenceSpec::Signals(v.iter().map(SignalSpec::from).collect()),
                None,
            ),
            JointReferenceMode::InverseKinematics => (ik(), Some("analytic".to_string())),
            JointReferenceMode::Clik => (ik(), Some("clik".to_string())),
        };
        let axes = ["x", "y", "z"].iter().zip(o.clik.task_axes);
        Self {
            vehicle: (o.vehicle == VehicleControl::Wrench).then(|| "wrench".to_string()),
            coupling_compensation: Some(o.coupling_compensation),
            contact_feedforward: Some(o.contact_feedforward),
            joint_reference: Some(joint_reference),
            arm_control,
            task_axes: clik.then(|| {
                axes.filter(|(_, on)| *on)
                    .map(|(a, _)| a.to_string())
                    .collect()
            }),
            force_reference: match o.impedance {
                ImpedanceMode::Force { f_d } => Some(f_d),
                ImpedanceMode::Trajectory => None,
            },
            force_integral: Some(o.force_integral),
            approach_speed: (o.approach_speed > 0.0).then_some(o.approach_speed),
            joint_feedforward: Some(o.joint_feedforward),
            friction_feedforward: (o.friction_feedforward != FrictionFeedforward::Auto)
                .then(|| o.friction_feedforward.name().to_string()),
            clik: clik.then_some(ClikSpec {
                k_ik: Some(o.clik.k_ik),
                lambda_max: Some(o.clik.lambda_max),
                epsilon: Some(o.clik.epsilon),
                k_0: Some(o.clik.k_0),
            }),
            rate: Some(o.rate),
            kind: o.mpc.is_some().then(|| "mpc".to_string()),
            mpc: o.mpc.as_ref().map(|m| m.spec.clone()),
        }
    }
}

/// `joint_reference = "inverse-kinematics"`.
fn ik() -> JointReferenceSpec {
    JointReferenceSpec::Named("inverse-kinematics".into())
}

/// The model table `m` with the vehicle's collision geometry where it is not the default
/// (`rotors.radius`, `base.size`).
fn with_geometry(mut m: toml::Value, g: &VehicleGeometry) -> toml::Value {
    let d = VehicleGeometry::default();
    let Some(t) = m.as_table_mut() else { return m };
    if g.rotor_radius != d.rotor_radius
        && let Some(r) = t.get_mut("rotors").and_then(|r| r.as_table_mut())
    {
        r.insert("radius".into(), toml::Value::Float(g.rotor_radius));
    }
    if g.base_size != d.base_size
        && let Some(b) = t.get_mut("base").and_then(|b| b.as_table_mut())
    {
        let size = g.base_size.iter().map(|s| toml::Value::Float(*s)).collect();
        b.insert("size".into(), toml::Value::Array(size));
    }
    m
}

impl SurfaceSpec {
    /// The `[[surfaces]]` entry of `s` (the friction's regularisation speed only where it
    /// matters or differs from the default).
    fn from_surface(s: &Surface) -> Self {
        let law = s.law();
        let v = law.friction_velocity();
        Self {
            shape: s.shape().clone(),
            stiffness: law.stiffness(),
            damping: Some(law.damping()),
            friction: Some(law.friction()),
            friction_velocity: (law.friction() > 0.0 || v != DEFAULT_FRICTION_VELOCITY)
                .then_some(v),
            tip_only: Some(s.tip_only()),
        }
    }
}

impl WallSpec {
    /// The `[wall]` table of `w` (the friction's regularisation speed only with friction).
    fn from_wall(w: &Wall) -> Self {
        Self {
            point: w.point(),
            normal: w.normal(),
            stiffness: w.stiffness(),
            damping: Some(w.damping()),
            friction: Some(w.friction()),
            friction_velocity: (w.friction() > 0.0).then(|| w.friction_velocity()),
        }
    }
}
