//! The `[optimal_control]` section of a scenario and the shooting problem it describes over
//! the plant: knots, step, discretisation, solver limits and the cost terms (state, control,
//! acceleration, tip position and velocity, contact force, vehicle position), each with its
//! running weight, per-component weights and terminal weight.

use super::{
    AccelerationResidual, BoxFddp, ControlResidual, CostModel, CostTerm, FddpOptions, Integrator,
    ShootingProblem, StateResidual, Target, TaskQuantity, TaskResidual,
};
use crate::error::{Error, Result};
use crate::plant::Plant;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// `[optimal_control]`: the problem and the solver's limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalControlSpec {
    /// Number of running knots N.
    pub knots: usize,
    /// Knot length (s).
    pub dt: f64,
    /// `"euler"` (semi-implicit on the coordinates, the default), `"euler_se3"` (semi-implicit
    /// with the base stepped on SE(3)), `"euler_implicit_contact"` (semi-implicit with the
    /// contact force implicit in the tip velocity) or `"rk4"`.
    pub integrator: Option<String>,
    /// Largest number of solver iterations, default 200.
    pub max_iterations: Option<usize>,
    /// Stop when the expected improvement is below this, default 1e-9.
    pub tolerance: Option<f64>,
    /// The cost terms.
    pub costs: Vec<CostSpec>,
}

/// `[controller.mpc]`: the receding-horizon problem that the MPC controller solves at each
/// sample instant, with the cost terms of `[optimal_control]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MpcSpec {
    /// Number of running knots N of the horizon.
    pub knots: usize,
    /// Knot length (s).
    pub dt: f64,
    /// Box-FDDP iterations per control step, default 1.
    pub iterations: Option<usize>,
    /// Sampled-data rate (Hz); absent: `controller.rate`.
    pub rate: Option<f64>,
    /// `"euler"` (semi-implicit, the default), `"euler_se3"`, `"euler_implicit_contact"` or
    /// `"rk4"` (as in `[optimal_control]`).
    pub integrator: Option<String>,
    /// The cost terms.
    pub costs: Vec<CostSpec>,
    /// Regularisation speed (m/s) of the friction in the MPC's model; absent: the
    /// surfaces' own. Near sticking the friction acts as a damper of `μ f / v_eps`, which an
    /// explicit knot step longer than about twice the tip's time constant `m v_eps / (μ f)`
    /// turns unstable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_velocity: Option<f64>,
    /// The MPC's own model file (model mismatch), relative to the scenario file; absent: the
    /// flown model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_file: Option<String>,
    /// Integral gain K_fi (1/s) of offset-free force action: the contact-force term's target
    /// is F_d + K_fi z_f, with z_f the integral of F_d − f over the sample instants in
    /// contact, so that a model error that biases the force is integrated away; absent: F_d.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_integral: Option<f64>,
}

/// Targets of the task-space cost terms that give none: the tip, the vehicle position and
/// the contact force.
#[derive(Clone, Debug, Default)]
pub struct TargetDefaults {
    /// Of `tip_position` (world, m).
    pub tip: Option<Target>,
    /// Of `vehicle_position` (world, m).
    pub position: Option<Target>,
    /// Of `contact_force` (N).
    pub force: Option<Target>,
    /// Of `state`: writes the components that follow a reference (the joint angles and
    /// rates of a direct joint reference) at the knot's time over the initial state.
    pub state: Option<Target>,
}

impl MpcSpec {
    /// Default number of Box-FDDP iterations per control step.
    pub const DEFAULT_ITERATIONS: usize = 1;

    /// Iterations per control step.
    pub fn iterations(&self) -> usize {
        self.iterations.unwrap_or(Self::DEFAULT_ITERATIONS)
    }

    /// Checks the keys that do not need the plant; errors name `controller.mpc.<key>`.
    pub fn validate(&self) -> Result<()> {
        if self.knots == 0 {
            return Err(Error::input("controller.mpc.knots", "must be at least 1"));
        }
        crate::error::check_positive("controller.mpc.dt", self.dt)?;
        if self.iterations == Some(0) {
            return Err(Error::input(
                "controller.mpc.iterations",
                "must be at least 1",
            ));
        }
        if let Some(r) = self.rate {
            crate::error::check_positive("controller.mpc.rate", r)?;
        }
        if let Some(v) = self.friction_velocity {
            crate::error::check_positive("controller.mpc.friction_velocity", v)?;
        }
        if let Some(k) = self.force_integral {
            crate::error::check_non_negative("controller.mpc.force_integral", k)?;
        }
        Integrator::parse(self.integrator.as_deref().unwrap_or("euler"))
            .map_err(|e| field_error(e, "controller.mpc."))?;
        Ok(())
    }

    /// The solver of the horizon over `plant` (the MPC's model) from `x0`, its targets from
    /// `defaults` where a term gives none, started from the hover guess; errors name the
    /// field (`controller.mpc.costs.<i>.<key>`).
    pub fn solver(
        &self,
        plant: &Plant,
        x0: &[f64],
        defaults: &TargetDefaults,
    ) -> Result<BoxFddp<Plant>> {
        self.validate()?;
        let costs = cost_model(plant, &self.costs, x0, defaults, "controller.mpc.costs")?;
        let integrator = Integrator::parse(self.integrator.as_deref().unwrap_or("euler"))?;
        let problem = ShootingProblem::new(
            plant.clone(),
            x0.to_vec(),
            self.knots,
            self.dt,
            integrator,
            costs,
        )?;
        let options = FddpOptions {
            max_iterations: self.iterations(),
            ..FddpOptions::default()
        };
        let mut solver = BoxFddp::new(problem, options);
        let u = DVector::from_vec(plant.hover_controls()?);
        let xs = vec![DVector::from_row_slice(x0); self.knots + 1];
        solver.set_initial_guess(&xs, &vec![u; self.knots])?;
        Ok(solver)
    }
}

/// The cost model of the terms `specs` over `plant`; errors name `<prefix>.<i>.<key>`.
fn cost_model(
    plant: &Plant,
    specs: &[CostSpec],
    x0: &[f64],
    defaults: &TargetDefaults,
    prefix: &str,
) -> Result<CostModel<Plant>> {
    if specs.is_empty() {
        return Err(Error::input(prefix, "needs at least one cost term"));
    }
    let terms = specs
        .iter()
        .enumerate()
        .map(|(i, c)| {
            cost_term(plant, c, x0, defaults).map_err(|e| field_error(e, &format!("{prefix}.{i}.")))
        })
        .collect::<Result<Vec<_>>>()?;
    CostModel::new(terms)
}

/// A vector given as a list or, for one component, a plain number.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ValuesSpec {
    /// One value.
    Number(f64),
    /// A list of values.
    List(Vec<f64>),
}

impl ValuesSpec {
    fn to_vec(&self) -> Vec<f64> {
        match self {
            ValuesSpec::Number(v) => vec![*v],
            ValuesSpec::List(v) => v.clone(),
        }
    }
}

/// A reference: a name (`"hover"`, `"zero"`) or a vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ReferenceSpec {
    /// A named reference.
    Named(String),
    /// Explicit values.
    Values(Vec<f64>),
}

/// One cost term, `{ kind, weight, weights, terminal_weight, target, reference }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// `"state"`, `"control"`, `"acceleration"`, `"tip_position"`, `"tip_velocity"`,
    /// `"contact_force"` or `"vehicle_position"`.
    pub kind: String,
    /// Running weight; default 1, or 0 when only a terminal weight is given.
    pub weight: Option<f64>,
    /// Per-component weights, default all 1.
    pub weights: Option<Vec<f64>>,
    /// Weight at the final knot, default 0.
    pub terminal_weight: Option<f64>,
    /// Target of a task-space term: tip or vehicle position (m), tip velocity (m/s, default
    /// zero), the normal contact force F_d (N).
    pub target: Option<ValuesSpec>,
    /// Reference of `state` (a vector, default the initial state) or `control` (`"hover"`,
    /// the default, `"zero"` or a vector).
    pub reference: Option<ReferenceSpec>,
}

impl OptimalControlSpec {
    /// The discretisation.
    pub fn integrator(&self) -> Result<Integrator> {
        Integrator::parse(self.integrator.as_deref().unwrap_or("euler"))
            .map_err(|e| field_error(e, "optimal_control."))
    }

    /// The solver settings: Crocoddyl's defaults with this section's limits.
    pub fn solver_options(&self) -> Result<FddpOptions> {
        let d = FddpOptions::default();
        let tolerance = self.tolerance.unwrap_or(d.tolerance);
        crate::error::check_positive("optimal_control.tolerance", tolerance)?;
        Ok(FddpOptions {
            max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
            tolerance,
            ..d
        })
    }

    /// The shooting problem over `plant` from `x0`; errors name the field
    /// (`optimal_control.costs.<i>.<key>`).
    pub fn problem(&self, plant: &Plant, x0: &[f64]) -> Result<ShootingProblem<Plant>> {
        if self.knots == 0 {
            return Err(Error::input("optimal_control.knots", "must be at least 1"));
        }
        crate::error::check_positive("optimal_control.dt", self.dt)?;
        let defaults = TargetDefaults {
            position: Some(Target::Fixed(x0[3..6].to_vec())),
            ..TargetDefaults::default()
        };
        let costs = cost_model(plant, &self.costs, x0, &defaults, "optimal_control.costs")?;
        ShootingProblem::new(
            plant.clone(),
            x0.to_vec(),
            self.knots,
            self.dt,
            self.integrator()?,
            costs,
        )
    }

    /// The solver of this problem, started from the hover guess (hover thrusts, zero joint
    /// torques, every state `x0`).
    pub fn solver(&self, plant: &Plant, x0: &[f64]) -> Result<BoxFddp<Plant>> {
        let mut solver = BoxFddp::new(self.problem(plant, x0)?, self.solver_options()?);
        let u = DVector::from_vec(plant.hover_controls()?);
        let xs = vec![DVector::from_row_slice(x0); self.knots + 1];
        solver.set_initial_guess(&xs, &vec![u; self.knots])?;
        Ok(solver)
    }
}

/// `e` with its field prefixed (`prefix` ends in `.` or `: `).
fn field_error(e: Error, prefix: &str) -> Error {
    match e {
        Error::Input { field, message, .. } => Error::input(&format!("{prefix}{field}"), message),
        e => e,
    }
}

/// The cost term of `c` over `plant` (the state reference defaulting to `x0`, the targets
/// to `defaults`).
fn cost_term(
    plant: &Plant,
    c: &CostSpec,
    x0: &[f64],
    defaults: &TargetDefaults,
) -> Result<CostTerm<Plant>> {
    let task = |q: TaskQuantity, default: Option<&Target>| -> Result<TaskResidual> {
        match (&c.target, default) {
            (Some(t), _) => TaskResidual::new(q, t.to_vec()),
            (None, Some(Target::Fixed(d))) => TaskResidual::new(q, d.clone()),
            (None, Some(Target::Moving(f))) => Ok(TaskResidual::moving(q, f.clone())),
            (None, None) => Err(Error::input("target", "missing (required for this kind)")),
        }
        .map_err(|e| field_error(e, ""))
    };
    let zero = Target::Fixed(vec![0.0; 3]);
    let mut term = match c.kind.as_str() {
        "state" => CostTerm::new(state_residual(plant, c, x0, defaults)?, 1.0),
        "control" => CostTerm::new(
            ControlResidual::new(plant, control_reference(plant, c)?)?,
            1.0,
        ),
        "acceleration" => CostTerm::new(AccelerationResidual::new(plant), 1.0),
        "tip_position" => {
            CostTerm::new(task(TaskQuantity::TipPosition, defaults.tip.as_ref())?, 1.0)
        }
        "tip_velocity" => CostTerm::new(task(TaskQuantity::TipVelocity, Some(&zero))?, 1.0),
        "vehicle_position" => CostTerm::new(
            task(TaskQuantity::VehiclePosition, defaults.position.as_ref())?,
            1.0,
        ),
        "contact_force" => CostTerm::new(
            task(TaskQuantity::ContactForce, defaults.force.as_ref())?,
            1.0,
        ),
        other => {
            return Err(Error::input(
                "kind",
                format!(
                    "\"{other}\" is not one of \"state\", \"control\", \"acceleration\", \
                     \"tip_position\", \"tip_velocity\", \"contact_force\", \"vehicle_position\""
                ),
            ));
        }
    };
    if c.kind != "state" && c.kind != "control" && c.reference.is_some() {
        return Err(Error::input(
            "reference",
            "only state and control terms have one (tip, vehicle and force terms have a target)",
        ));
    }
    let terminal = c.terminal_weight.unwrap_or(0.0);
    let weight = c.weight.unwrap_or(if c.terminal_weight.is_some() {
        0.0
    } else {
        1.0
    });
    term = CostTerm { weight, ..term }.terminal(terminal);
    if let Some(w) = &c.weights {
        term = term.weights(w.clone());
    }
    // the term's own checks name `<kind>.<key>`; here the key alone, under the term's index
    term.check().map_err(|e| match e {
        Error::Input { field, message, .. } => {
            let key = field.rsplit('.').next().unwrap_or(&field).to_string();
            Error::input(&key, message)
        }
        e => e,
    })?;
    Ok(term)
}

/// The state term's residual: against its `reference`, or the initial state with the
/// components that `defaults.state` writes at each knot's time, or the initial state.
fn state_residual(
    plant: &Plant,
    c: &CostSpec,
    x0: &[f64],
    defaults: &TargetDefaults,
) -> Result<StateResidual> {
    match (&defaults.state, &c.reference) {
        (Some(Target::Moving(f)), None) => StateResidual::moving(plant, x0.to_vec(), f.clone()),
        (Some(Target::Fixed(v)), None) => StateResidual::new(plant, v.clone()),
        _ => StateResidual::new(plant, state_reference(c, x0)?),
    }
}

fn state_reference(c: &CostSpec, x0: &[f64]) -> Result<Vec<f64>> {
    match &c.reference {
        None => Ok(x0.to_vec()),
        Some(ReferenceSpec::Values(v)) => Ok(v.clone()),
        Some(ReferenceSpec::Named(s)) => Err(Error::input(
            "reference",
            format!("\"{s}\": a state reference is a vector (default: the initial state)"),
        )),
    }
}

fn control_reference(plant: &Plant, c: &CostSpec) -> Result<Vec<f64>> {
    match &c.reference {
        None => plant.hover_controls(),
        Some(ReferenceSpec::Named(s)) if s == "hover" => plant.hover_controls(),
        Some(ReferenceSpec::Named(s)) if s == "zero" => Ok(vec![0.0; plant.n_controls()]),
        Some(ReferenceSpec::Values(v)) => Ok(v.clone()),
        Some(ReferenceSpec::Named(s)) => Err(Error::input(
            "reference",
            format!("\"{s}\" is neither \"hover\", \"zero\" nor a vector"),
        )),
    }
}
