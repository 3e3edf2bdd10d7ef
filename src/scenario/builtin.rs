//! The built-in scenarios (docs/scenarios.md).

use super::{InitialState, Scenario, SolverSettings};
use crate::closed_loop::{
    ClosedLoopBuilder, ControllerOptions, DEFAULT_FORCE_INTEGRAL, EnvelopeLimits, ImpedanceMode,
    JointReferenceMode, MpcConfig, References, VehicleControl,
};
use crate::control::{Gains, Signal};
use crate::dynamics::{Workspace, frame_position, joint_transforms};
use crate::environment::surface::Cylinder;
use crate::environment::{
    ContactLaw, DEFAULT_FRICTION_VELOCITY, PAPER_WALL_STIFFNESS, Shape, Surface, Wall,
};
use crate::error::{Error, Result};
use crate::model::{Model, PaperParameters, UrdfOptions, load_urdf_arm};
use crate::optimal_control::{CostSpec, MpcSpec, OptimalControlSpec, ReferenceSpec, ValuesSpec};
use crate::spatial::Vec3;
use crate::vehicle::{DEFAULT_W_MAX, PAPER_ARM_LENGTH, PAPER_K_Q, PAPER_K_T, RotorSet};

/// Names and one-line descriptions of the built-in scenarios.
pub const BUILTIN: [(&str, &str); 13] = [
    (
        "trajectory-tracking",
        "paper 5.1: hover at (1,1,1), tip ramps to x_r = 0.1 m against a wall at 0.09 m (k_e = 100 N/m), impedance control, 20 s",
    ),
    (
        "force-tracking",
        "paper 5.2: as trajectory-tracking with force tracking, F_d = 1 N (eq. 25)",
    ),
    (
        "coupling",
        "paper Fig. 7: hover, no wall, a_d = 0.5 sin(2π·0.5 t); runs without and with Newton-Euler coupling compensation",
    ),
    (
        "lyapunov-hold",
        "paper Fig. 3: hover at (1,1,1), no wall, a_d = 0, no compensation",
    ),
    (
        "lyapunov-sine",
        "paper Fig. 4: hover at (1,1,1), no wall, a_d = sin(t) rad, no compensation",
    ),
    (
        "arm2-force",
        "two-joint planar arm (examples/models/arm2.urdf), hanging straight at the start: CLIK tip ramp to (0.15, 0, -0.15) m against a wall at x = 1.14 m, force tracking F_d = 2 N with integral action, 10 s",
    ),
    (
        "arm3-slide",
        "yaw-pitch-pitch arm (examples/models/arm3.urdf) against a tilted wall with friction mu = 0.3: holds F_d = 1 N, then slides 0.1 m along the wall from t = 6 s (2 s), 10 s",
    ),
    (
        "pipe-slide",
        "yaw-pitch-pitch arm (examples/models/arm3.urdf) on a horizontal pipe (radius 0.1 m, mu = 0.3): holds F_d = 1 N, then slides its tip 60 degrees up around the pipe from t = 6 s (2 s), 10 s",
    ),
    (
        "optimize-reach",
        "muav optimize: the paper's vehicle and arm at hover plan a 0.3 m tip move along x in 0.99 s (33 knots x 30 ms, semi-implicit Euler) with bounded thrusts",
    ),
    (
        "hexa-push",
        "fully actuated 2.5 kg hexarotor (rotors tilted +-30 deg about their arms), wrench controller: the paper's arm pushes the paper's wall with F_d = 5 N (force integral) while staying level, 20 s",
    ),
    (
        "mpc-force",
        "MPC (30 knots x 10 ms, 1 Box-FDDP iteration per step at 100 Hz): the paper's vehicle and arm hold F_d = 2 N on a stiff wall (k_e = 2000 N/m) where the paper's force law settles elsewhere, 20 s",
    ),
    (
        "mpc-hover",
        "lyapunov-hold's hover at (1,1,1) under mpc-force's MPC without the tip and force terms, with terminal weights on the state and the vehicle position: a stable fixed point of the sampled-data loop (muav linearize gives its Floquet multipliers), 10 s",
    ),
    (
        "mpc-slide",
        "arm3-slide under mpc-force's MPC (30 knots x 10 ms at 100 Hz), the tip held on its reference in all three axes, the force weighted 1000 with integral action (60 1/s), its knots stepping the contact force implicitly and its model's friction regularised at 0.08 m/s: holds F_d = 1 N, slides 0.1 m along the wall from t = 6 s, 10 s",
    ),
];

/// The names of the built-in scenarios.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

fn hover(name: &str, joint: Signal) -> Scenario {
    let description = BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| d.to_string())
        .unwrap_or_default();
    Scenario {
        name: name.to_string(),
        description,
        system: ClosedLoopBuilder {
            model: Model::paper(),
            rotors: RotorSet::paper_default(),
            wall: None,
            environment: Default::default(),
            gains: Gains::default(),
            options: ControllerOptions {
                coupling_compensation: false,
                contact_feedforward: true,
                joint_reference: JointReferenceMode::Direct(vec![joint]),
                impedance: ImpedanceMode::Trajectory,
                ..ControllerOptions::default()
            },
            references: References {
                position: std::array::from_fn(|_| Signal::constant(1.0)),
                yaw: 0.0,
                tip: std::array::from_fn(|_| Signal::constant(0.0)),
            },
            envelope: EnvelopeLimits::default(),
        },
        initial: InitialState {
            position: [1.0, 1.0, 1.0],
            attitude: [0.0; 3],
            joints: vec![0.0],
        },
        t_end: 20.0,
        solver: SolverSettings::default(),
        output_rate: super::DEFAULT_OUTPUT_RATE,
        compare_compensation: false,
        optimal_control: None,
    }
}

/// The built-in scenario called `name`; an unknown name is an input error listing the known.
pub fn builtin(name: &str) -> Result<Scenario> {
    let contact = |name: &str, mode: ImpedanceMode| -> Result<Scenario> {
        let mut s = hover(name, Signal::constant(0.0));
        s.system.wall = Some(Wall::paper(1.09)?);
        s.system.options.joint_reference = JointReferenceMode::InverseKinematics;
        s.system.options.impedance = mode;
        s.system.references.tip[0] = Signal::QuinticRamp {
            from: 0.0,
            to: 0.1,
            start: 0.0,
            duration: 0.5,
        };
        Ok(s)
    };
    match name {
        "trajectory-tracking" => contact(name, ImpedanceMode::Trajectory),
        "force-tracking" => contact(name, ImpedanceMode::Force { f_d: 1.0 }),
        "coupling" => {
            let mut s = hover(
                name,
                Signal::Sine {
                    amplitude: 0.5,
                    frequency: 0.5,
                    phase: 0.0,
                    offset: 0.0,
                },
            );
            s.compare_compensation = true;
            s.system.options.coupling_compensation = true;
            Ok(s)
        }
        "lyapunov-hold" => Ok(hover(name, Signal::constant(0.0))),
        "arm2-force" => arm2_force(),
        "arm3-slide" => arm3_slide(),
        "pipe-slide" => pipe_slide(),
        "optimize-reach" => Ok(optimize_reach()),
        "hexa-push" => hexa_push(contact(name, ImpedanceMode::Force { f_d: 5.0 })?),
        "mpc-force" => mpc_force(contact(name, ImpedanceMode::Force { f_d: 2.0 })?),
        "mpc-hover" => Ok(mpc_hover(hover(name, Signal::constant(0.0)))),
        "mpc-slide" => mpc_slide(),
        "lyapunov-sine" => Ok(hover(
            name,
            Signal::Sine {
                amplitude: 1.0,
                frequency: 1.0 / std::f64::consts::TAU,
                phase: 0.0,
                offset: 0.0,
            },
        )),
        _ => Err(Error::input(
            "scenario",
            format!(
                "unknown scenario '{name}' (built-in: {})",
                builtin_names().join(", ")
            ),
        )),
    }
}

/// The paper's vehicle carrying the arm of a URDF shipped in `examples/models`.
fn urdf_model(text: &str, source: &str) -> Result<Model> {
    let arm = load_urdf_arm(text, source, &UrdfOptions::default())?;
    let paper = Model::paper();
    Ok(Model {
        base: arm.base(&paper.base),
        links: arm.links,
        frames: arm.frames,
        gravity: paper.gravity,
    })
}

/// The two-joint planar arm of `examples/models/arm2.urdf`.
pub fn arm2_model() -> Result<Model> {
    urdf_model(include_str!("../../examples/models/arm2.urdf"), "arm2.urdf")
}

/// The yaw-pitch-pitch arm of `examples/models/arm3.urdf`.
pub fn arm3_model() -> Result<Model> {
    urdf_model(include_str!("../../examples/models/arm3.urdf"), "arm3.urdf")
}

/// Force tracking with CLIK and integral action on the arm `model` starting at `joints`,
/// hovering at (1, 1, 1): the tip reference ramps (quintic, 1 s) from the initial tip to
/// `tip` (offsets from the position reference).
fn clik_force_scenario(
    name: &str,
    model: Model,
    joints: Vec<f64>,
    tip: [f64; 3],
    f_d: f64,
) -> Result<Scenario> {
    let mut s = hover(name, Signal::constant(0.0));
    let n = model.n_joints();
    let start = tip_offset(&model, &joints);
    s.system.model = model;
    s.initial.joints = joints;
    s.system.options =
        ControllerOptions::defaults_for(JointReferenceMode::Clik, ImpedanceMode::Force { f_d }, n);
    s.system.gains = Gains::defaults_for(true);
    s.system.references.tip = std::array::from_fn(|k| Signal::QuinticRamp {
        from: start[k],
        to: tip[k],
        start: 0.0,
        duration: 1.0,
    });
    s.t_end = 10.0;
    Ok(s)
}

/// The tip's offset from the vehicle (level, at rest) with the joints at `joints`.
fn tip_offset(model: &Model, joints: &[f64]) -> [f64; 3] {
    let mut ws = Workspace::<f64>::new(model);
    let mut q = vec![0.0; model.nv()];
    q[6..].copy_from_slice(joints);
    joint_transforms(model, &mut ws, &q);
    let tip = model.end_effector().unwrap_or(0);
    let p = frame_position(model, &ws, &Vec3::zeros(), tip);
    [p[0], p[1], p[2]]
}

/// `arm2-force`: the two-joint arm, hanging straight (a singular start), pushes a wall at
/// x = 1.14 m with F_d = 2 N.
fn arm2_force() -> Result<Scenario> {
    let mut s = clik_force_scenario(
        "arm2-force",
        arm2_model()?,
        vec![0.0, 0.0],
        [0.15, 0.0, -0.15],
        2.0,
    )?;
    s.system.wall = Some(Wall::paper(1.14)?);
    Ok(s)
}

/// `arm3-slide`: the three-joint arm against a wall tilted 16.7° about z (outward normal
/// (−1, −0.3, 0) normalised) with friction μ = 0.3, 1 cm short of the tip target; holds
/// F_d = 1 N, then from t = 6 s slides 0.1 m along the wall's horizontal tangent in 2 s.
fn arm3_slide() -> Result<Scenario> {
    arm3_slide_named("arm3-slide")
}

/// [`arm3_slide`] under the name `name`.
fn arm3_slide_named(name: &str) -> Result<Scenario> {
    let tip = [0.12, 0.05, -0.15];
    let mut s = clik_force_scenario(name, arm3_model()?, vec![0.0, 0.2, 0.4], tip, 1.0)?;
    let k = (1.0f64 + 0.09).sqrt();
    let n = [-1.0 / k, -0.3 / k, 0.0];
    let point = std::array::from_fn(|i| 1.0 + tip[i] + 0.01 * n[i]);
    s.system.wall = Some(
        Wall::new(point, n, PAPER_WALL_STIFFNESS)?.with_friction(0.3, DEFAULT_FRICTION_VELOCITY)?,
    );
    // the horizontal tangent z × n
    let tangent = [-n[1], n[0], 0.0];
    for (i, r) in s.system.references.tip.iter_mut().enumerate() {
        let slide = Signal::QuinticRamp {
            from: 0.0,
            to: 0.1 * tangent[i],
            start: 6.0,
            duration: 2.0,
        };
        *r = Signal::Sum {
            terms: vec![r.clone(), slide],
        };
    }
    Ok(s)
}

/// Radius of `pipe-slide`'s pipe (m).
pub const PIPE_RADIUS: f64 = 0.1;

/// `pipe-slide`: the three-joint arm on a horizontal pipe along world y (radius 0.1 m,
/// μ = 0.3, tip-only), its tip target 1 cm inside the pipe's side facing the vehicle; holds
/// F_d = 1 N, then from t = 6 s slides the tip target 60° up around the pipe in 2 s, the
/// contact normal turning from −x toward +z.
fn pipe_slide() -> Result<Scenario> {
    let tip = [0.12, 0.05, -0.15];
    let mut s = clik_force_scenario("pipe-slide", arm3_model()?, vec![0.0, 0.2, 0.4], tip, 1.0)?;
    let inset = PIPE_RADIUS - 0.01;
    let centre = [1.0 + tip[0] + inset, 1.0 + tip[1], 1.0 + tip[2]];
    let law =
        ContactLaw::new(PAPER_WALL_STIFFNESS)?.with_friction(0.3, DEFAULT_FRICTION_VELOCITY)?;
    let pipe = Cylinder::new(centre, [0.0, 1.0, 0.0], PIPE_RADIUS)?;
    s.system.environment.surfaces =
        vec![Surface::new(Shape::Cylinder(pipe), law)?.with_tip_only(true)];
    // the target on the circle of radius `inset`: x = c_x − a cos α, z = c_z + a sin α
    let arc = |phase: f64, offset: f64| Signal::Arc {
        amplitude: inset,
        phase,
        offset,
        sweep: std::f64::consts::FRAC_PI_3,
        start: 6.0,
        duration: 2.0,
    };
    let slide = [
        arc(-std::f64::consts::FRAC_PI_2, inset),
        Signal::constant(0.0),
        arc(0.0, 0.0),
    ];
    for (r, slide) in s.system.references.tip.iter_mut().zip(slide) {
        *r = Signal::Sum {
            terms: vec![r.clone(), slide],
        };
    }
    Ok(s)
}

/// `hexa-push`: force tracking's wall and arm on a hexarotor with rotors tilted ±30° about
/// their arms, flown by the wrench controller; F_d = 5 N with the force integral (the paper's
/// law alone would settle at 1.55 N with this tip reference). The base weighs 2.5 kg (inertia
/// scaled with the mass): the paper's 0.875 kg vehicle, hovering on 1.85 N per rotor, could push
/// only about 2.7 N sideways before a rotor's thrust reaches zero.
fn hexa_push(mut s: Scenario) -> Result<Scenario> {
    let paper = PaperParameters::default();
    let m1 = 2.5;
    s.system.model = PaperParameters {
        m1,
        inertia: paper.inertia.map(|i| i * m1 / paper.m1),
        ..paper
    }
    .model();
    s.system.rotors = RotorSet::hexa_tilted(
        PAPER_ARM_LENGTH,
        30f64.to_radians(),
        PAPER_K_T,
        PAPER_K_Q,
        DEFAULT_W_MAX,
    )?;
    s.system.options.vehicle = VehicleControl::Wrench;
    s.system.options.force_integral = DEFAULT_FORCE_INTEGRAL;
    Ok(s)
}

/// `optimize-reach`: the paper's vehicle and arm hovering at (1, 1, 1) plan a tip move of
/// 0.3 m along world x, with the costs of Crocoddyl's aerial-manipulator example (state,
/// control and acceleration regularisation, a terminal tip target) and the thrusts within
/// their bounds.
fn optimize_reach() -> Scenario {
    let mut s = hover("optimize-reach", Signal::constant(0.0));
    s.t_end = 5.0;
    let off = tip_offset(&s.system.model, &s.initial.joints);
    let target: [f64; 3] =
        std::array::from_fn(|k| s.initial.position[k] + off[k] + [0.3, 0.0, 0.0][k]);
    // state order: angles, position, joint, then body rates, velocities, joint rate
    let weights = [10.0, 10.0, 10.0, 0.1, 0.1, 0.1, 10.0]
        .into_iter()
        .chain(std::iter::repeat_n(10.0, 7))
        .collect();
    let term = |kind: &str| CostSpec {
        kind: kind.into(),
        weight: None,
        weights: None,
        terminal_weight: None,
        target: None,
        reference: None,
    };
    s.optimal_control = Some(OptimalControlSpec {
        knots: 33,
        dt: 0.03,
        integrator: Some("euler".into()),
        max_iterations: Some(200),
        tolerance: Some(1e-9),
        costs: vec![
            CostSpec {
                weight: Some(1e-3),
                weights: Some(weights),
                ..term("state")
            },
            CostSpec {
                weight: Some(1e-3),
                reference: Some(ReferenceSpec::Named("hover".into())),
                ..term("control")
            },
            // smooth accelerations: without them the plan kicks the arm in the last knot,
            // which the continuous plant does not follow
            CostSpec {
                weight: Some(1e-2),
                ..term("acceleration")
            },
            CostSpec {
                terminal_weight: Some(1e4),
                target: Some(ValuesSpec::List(target.to_vec())),
                ..term("tip_position")
            },
        ],
    });
    s
}

/// Stiffness of `mpc-force`'s wall (N/m).
pub const MPC_FORCE_STIFFNESS: f64 = 2000.0;

/// A cost term of `kind` with its running weight and per-component weights.
fn cost(kind: &str, weight: f64, weights: Option<Vec<f64>>) -> CostSpec {
    CostSpec {
        kind: kind.into(),
        weight: Some(weight),
        weights,
        terminal_weight: None,
        target: None,
        reference: None,
    }
}

/// The MPC of the built-ins for an arm of `n` joints: 30 knots of 10 ms (one per sample at
/// 100 Hz), one Box-FDDP iteration per step; the costs hold the vehicle at its position
/// reference, the tip on its reference and the contact force at F_d, with small state and
/// control regularisation (the targets follow the scenario's references).
fn mpc_config(n: usize, tip_weights: [f64; 3]) -> MpcConfig {
    // state order: angles, position, joints, then body rates, velocities, joint rates
    let mut state = vec![1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
    state.extend(std::iter::repeat_n(0.1, n));
    state.extend([1.0; 6]);
    state.extend(std::iter::repeat_n(0.1, n));
    MpcConfig {
        spec: MpcSpec {
            knots: 30,
            dt: 0.01,
            iterations: Some(1),
            rate: Some(100.0),
            integrator: Some("euler".into()),
            costs: vec![
                cost("state", 1.0, Some(state)),
                cost("control", 1e-2, None),
                cost("vehicle_position", 100.0, None),
                cost("tip_position", 100.0, Some(tip_weights.to_vec())),
                cost("contact_force", 10.0, None),
            ],
            friction_velocity: None,
            model_file: None,
            force_integral: None,
        },
        model: None,
    }
}

/// `mpc-hover`: the hover of `lyapunov-hold` under the MPC of the built-ins, its costs the
/// state, control and vehicle-position terms (the hanging tip has no reference to hold, so
/// the hover is a fixed point of the sampled-data loop) with terminal weights; 10 s.
fn mpc_hover(mut s: Scenario) -> Scenario {
    let mut config = mpc_config(1, [0.0; 3]);
    let costs = &mut config.spec.costs;
    costs.retain(|c| c.kind != "tip_position" && c.kind != "contact_force");
    // terminal weights: without them this short horizon lets the hover drift (|μ| ≈ 1.004)
    for c in costs.iter_mut() {
        c.terminal_weight = match c.kind.as_str() {
            "state" => Some(100.0),
            "vehicle_position" => Some(1000.0),
            _ => None,
        };
    }
    s.system.options.mpc = Some(config);
    s.system.options.rate = 100.0;
    s.t_end = 10.0;
    s
}

/// `mpc-force`: force tracking's vehicle, arm and tip reference against a stiffer wall
/// (k_e = 2000 N/m), F_d = 2 N, under MPC at 100 Hz.
fn mpc_force(mut s: Scenario) -> Result<Scenario> {
    s.system.wall = Some(Wall::paper(1.09)?.with_stiffness(MPC_FORCE_STIFFNESS)?);
    s.system.options.mpc = Some(mpc_config(1, [1.0, 0.0, 0.0]));
    s.system.options.rate = 100.0;
    Ok(s)
}

/// Friction regularisation speed of `mpc-slide`'s MPC model (m/s), near the slide's peak tip
/// speed (0.094 m/s): the model's friction a smooth damper over the tip speeds of the task, so
/// that one Box-FDDP iteration per step converges through the switches between sticking and
/// sliding (at 0.03 m/s the plan jumps at each switch and the loop chatters after the slide).
pub const MPC_SLIDE_FRICTION_VELOCITY: f64 = 0.08;

/// Integral gain K_fi (1/s) of `mpc-slide`'s offset-free force action: twice the cascade's,
/// its time constant 17 ms within two samples (the loop diverges near 160 1/s).
pub const MPC_SLIDE_FORCE_INTEGRAL: f64 = 60.0;

/// `mpc-slide`: `arm3-slide` under the MPC of the built-ins, the tip target (1 cm inside the
/// wall, where k_e · 1 cm = F_d) held in all three axes and the force weighted 1000; its
/// knots step the contact force implicitly in the tip velocity (no knot-step multiplier
/// below −1 at any regularisation), its model regularises the friction at
/// [`MPC_SLIDE_FRICTION_VELOCITY`] and its force target carries the integral of F_d − f,
/// which removes the bias of that smoothed friction.
fn mpc_slide() -> Result<Scenario> {
    let mut s = arm3_slide_named("mpc-slide")?;
    let mut config = mpc_config(3, [1.0; 3]);
    for c in &mut config.spec.costs {
        if c.kind == "contact_force" {
            c.weight = Some(1000.0);
        }
    }
    config.spec.friction_velocity = Some(MPC_SLIDE_FRICTION_VELOCITY);
    config.spec.integrator = Some("euler_implicit_contact".into());
    config.spec.force_integral = Some(MPC_SLIDE_FORCE_INTEGRAL);
    s.system.options.mpc = Some(config);
    s.system.options.rate = 100.0;
    Ok(s)
}
