//! `muav optimize`: the scenario's `[optimal_control]` problem solved by Box-FDDP over the
//! plant, and the plan re-simulated in the continuous plant (Dormand–Prince) under its
//! feedback law `u(t) = u_k + K_k (x(t) − x_k)` over each knot, with the largest deviation
//! of the flown states from the planned ones.

use super::Scenario;
use crate::dynamics::{ControlledDynamics, TaskSpace};
use crate::error::{Error, Result};
use crate::ode::{Dopri5, Options, Tolerance};
use crate::optimal_control::{BoxFddp, Iteration, OptimalControlSpec, SolveReport};
use crate::plant::{Plant, PlantWorkspace};
use nalgebra::{DMatrix, DVector};

/// A solved plan and its re-simulation.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Knot length (s).
    pub dt: f64,
    /// Planned states `x_0 … x_N`.
    pub xs: Vec<DVector<f64>>,
    /// Planned controls `u_0 … u_{N−1}` (rotor thrusts, then joint torques).
    pub us: Vec<DVector<f64>>,
    /// Feedback gains `K_k`.
    pub gains: Vec<DMatrix<f64>>,
    /// How the solver ended.
    pub report: SolveReport,
    /// One entry per iteration.
    pub history: Vec<Iteration>,
    /// Each cost term's share of the total cost, by name (in the order of the problem).
    pub cost_terms: Vec<(String, f64)>,
    /// Tip position (world) at each knot.
    pub tips: Vec<[f64; 3]>,
    /// Normal contact force at each knot (N).
    pub contact_forces: Vec<f64>,
    /// The states the continuous plant reaches at the knot times under the feedback law.
    pub flown: Vec<DVector<f64>>,
    /// Tip position (world) of the flown plan at each knot.
    pub flown_tips: Vec<[f64; 3]>,
    /// Largest state deviation `max_k |x(t_k) − x_k|_∞` of the flown plan.
    pub max_deviation: f64,
    /// Largest tip-position deviation of the flown plan (m).
    pub max_tip_deviation: f64,
}

/// The plant of a scenario: its model, rotors and wall.
pub fn plant_of(sc: &Scenario) -> Result<Plant> {
    sc.system.plant()
}

/// The scenario's initial plant state; with the motor lag on, the rotors spin at hover.
pub fn initial_plant_state(sc: &Scenario, plant: &Plant) -> Result<Vec<f64>> {
    let mut x = sc.initial_plant_state();
    if plant.rotors().n_states() > 0 {
        let k_t = plant.rotors().k_t();
        let u = plant.hover_controls()?;
        x.extend(u[..plant.rotors().len()].iter().map(|f| (f / k_t).sqrt()));
    }
    Ok(x)
}

/// Solves the scenario's `[optimal_control]` problem from the hover guess and re-simulates
/// the plan; errors name the field when the scenario has no such section or it is invalid.
pub fn optimize(sc: &Scenario) -> Result<Plan> {
    optimize_from(sc, None)
}

/// A warm start: the states `x_0 … x_N` and controls `u_0 … u_{N−1}` to start from.
pub type Guess = (Vec<DVector<f64>>, Vec<DVector<f64>>);

/// The warm start in the text of a `trajectory.csv` (as `muav optimize` writes it: one row
/// per knot, the state and control columns by name; other columns ignored) for `knots`
/// knots; `origin` names the file in errors.
pub fn guess_from_csv(plant: &Plant, text: &str, origin: &str, knots: usize) -> Result<Guess> {
    let bad = |m: String| Error::input_line(format!("{origin}: {m}"));
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let names = &super::trajectory_columns(plant)[1..1 + plant.n_state() + plant.n_controls()];
    let index = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .ok_or_else(|| bad(format!("no column {n}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let (nx, nu) = (plant.n_state(), plant.n_controls());
    let (mut xs, mut us) = (Vec::new(), Vec::new());
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(format!("row {}: {e}", k + 1)))?;
        let value = |c: usize| {
            record
                .get(index[c])
                .and_then(|v| v.trim().parse::<f64>().ok())
        };
        let x: Option<Vec<f64>> = (0..nx).map(value).collect();
        xs.push(DVector::from_vec(x.ok_or_else(|| {
            bad(format!("row {}: a state value is not a number", k + 1))
        })?));
        if k < knots {
            let u: Option<Vec<f64>> = (nx..nx + nu).map(value).collect();
            us.push(DVector::from_vec(u.ok_or_else(|| {
                bad(format!("row {}: a control value is not a number", k + 1))
            })?));
        }
    }
    if xs.len() != knots + 1 {
        return Err(bad(format!(
            "expected {} rows (one per knot), got {}",
            knots + 1,
            xs.len()
        )));
    }
    Ok((xs, us))
}

/// [`optimize`] from the warm start `guess` (the hover guess when `None`).
pub fn optimize_from(sc: &Scenario, guess: Option<&Guess>) -> Result<Plan> {
    let spec = sc.optimal_control.as_ref().ok_or_else(|| {
        Error::input(
            "optimal_control",
            "the scenario has no [optimal_control] section (see muav config default --scenario optimize-reach)",
        )
    })?;
    let plant = plant_of(sc)?;
    let x0 = initial_plant_state(sc, &plant)?;
    let mut solver = spec.solver(&plant, &x0)?;
    if let Some((xs, us)) = guess {
        solver.set_initial_guess(xs, us)?;
    }
    let report = solver.solve()?;
    let (tips, contact_forces) = task_along(&plant, solver.xs())?;
    let mut plan = Plan {
        dt: spec.dt,
        xs: solver.xs().to_vec(),
        us: solver.us().to_vec(),
        gains: solver.gains().to_vec(),
        report,
        history: solver.history().to_vec(),
        cost_terms: cost_terms(spec, &solver)?,
        tips,
        contact_forces,
        flown: Vec::new(),
        flown_tips: Vec::new(),
        max_deviation: 0.0,
        max_tip_deviation: 0.0,
    };
    fly(sc, &plant, solver.problem().in_tangent_space(), &mut plan)?;
    Ok(plan)
}

/// Tip positions and normal contact forces along `xs`.
fn task_along(plant: &Plant, xs: &[DVector<f64>]) -> Result<(Vec<[f64; 3]>, Vec<f64>)> {
    let mut ws = plant.workspace::<f64>();
    let mut tips = Vec::with_capacity(xs.len());
    let mut forces = Vec::with_capacity(xs.len());
    for x in xs {
        let p = plant.task_point(x.as_slice(), &mut ws)?;
        tips.push([p.tip[0], p.tip[1], p.tip[2]]);
        forces.push(p.normal_force);
    }
    Ok((tips, forces))
}

/// Each term's share of the cost at the solver's trajectory.
fn cost_terms(spec: &OptimalControlSpec, solver: &BoxFddp<Plant>) -> Result<Vec<(String, f64)>> {
    let problem = solver.problem();
    let mut data = problem.create_data();
    problem.calc(&mut data, solver.xs(), solver.us())?;
    let terms = problem.terminal().costs().terms();
    let mut shares = vec![0.0; terms.len()];
    for (m, d) in problem.running().iter().zip(&data.running) {
        m.add_term_costs(d, &mut shares);
    }
    problem
        .terminal()
        .add_term_costs(&data.terminal, &mut shares);
    debug_assert_eq!(spec.costs.len(), terms.len());
    Ok(terms
        .iter()
        .zip(shares)
        .map(|(t, c)| (t.name().to_string(), c))
        .collect())
}

/// Flies the plan in the continuous plant: over knot k the control is
/// `u_k + K_k (x(t) − x_k)` (`x(t) ⊖ x_k` for a plan in the tangent space; the plant holds
/// thrusts within their bounds); fills `flown` and the deviations.
fn fly(sc: &Scenario, plant: &Plant, tangent: bool, plan: &mut Plan) -> Result<()> {
    let n = plant.n_state();
    let options = Options {
        rtol: Tolerance::Scalar(sc.solver.rtol),
        atol: Tolerance::Scalar(sc.solver.atol),
        max_steps: sc.solver.max_steps,
        ..Options::default()
    };
    let mut ode = Dopri5::new(n, options);
    let mut ws = PlantWorkspace::<f64>::new(plant);
    let mut y = plan.xs[0].as_slice().to_vec();
    let mut u = vec![0.0; plant.n_controls()];
    let mut delta = vec![0.0; n];
    plan.flown = vec![plan.xs[0].clone()];
    for k in 0..plan.us.len() {
        let (xk, uk, gain) = (&plan.xs[k], &plan.us[k], &plan.gains[k]);
        let mut rhs = |t: f64, x: &[f64], dx: &mut [f64]| -> std::result::Result<(), String> {
            if tangent {
                plant.state_difference(xk.as_slice(), x, &mut delta);
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui = uk[i] + (0..n).map(|j| gain[(i, j)] * delta[j]).sum::<f64>();
                }
            } else {
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui = uk[i] + (0..n).map(|j| gain[(i, j)] * (x[j] - xk[j])).sum::<f64>();
                }
            }
            plant
                .rhs(t, x, &u, dx, &mut ws)
                .map(|_| ())
                .map_err(|e| e.to_string())
        };
        let t0 = k as f64 * plan.dt;
        ode.integrate(&mut rhs, t0, &mut y, t0 + plan.dt, &mut [], &mut ())
            .map_err(|e| Error::diverged(format!("re-simulating the plan: {e}")))?;
        plan.flown.push(DVector::from_column_slice(&y));
    }
    plan.flown_tips = task_along(plant, &plan.flown)?.0;
    plan.max_deviation = plan
        .flown
        .iter()
        .zip(&plan.xs)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    plan.max_tip_deviation = plan
        .flown_tips
        .iter()
        .zip(&plan.tips)
        .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    Ok(())
}
