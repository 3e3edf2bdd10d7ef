//! The files of `muav optimize`: `trajectory.csv` (per knot: time, state, controls, tip,
//! contact force), `solution.json` (cost and its terms, iterations, stop reason, solve time,
//! the final tip, the convergence history, the re-simulation's deviation) and `plan.png`.

use super::optimize::Plan;
use crate::error::Result;
use crate::model::Model;
use crate::output::{Line, LineStyle, Panel, TimeSeriesWriter, plot_panels, write_json};
use crate::plant::Plant;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One iteration in `solution.json`.
#[derive(Serialize)]
struct IterationJson {
    cost: f64,
    gradient: f64,
    step: f64,
    regularization: f64,
    time_s: f64,
}

/// The content of `solution.json`.
#[derive(Serialize)]
struct SolutionJson {
    cost: f64,
    cost_terms: BTreeMap<String, f64>,
    iterations: usize,
    stop_reason: &'static str,
    solve_time_s: f64,
    time_per_iteration_s: f64,
    knots: usize,
    dt: f64,
    tip_final: [f64; 3],
    contact_force_final: f64,
    resimulation: ResimulationJson,
    history: Vec<IterationJson>,
}

/// The plan flown in the continuous plant.
#[derive(Serialize)]
struct ResimulationJson {
    max_state_deviation: f64,
    max_tip_deviation_m: f64,
    tip_final: [f64; 3],
}

/// The columns of `trajectory.csv` for `plant`.
pub fn trajectory_columns(plant: &Plant) -> Vec<String> {
    let m: &Model = plant.model();
    let mut c = vec!["t".to_string()];
    c.extend(m.state_names());
    c.extend((0..plant.rotors().n_states()).map(|k| format!("w_{}", k + 1)));
    c.extend((0..plant.rotors().len()).map(|k| format!("thrust_{}", k + 1)));
    c.extend((0..m.n_joints()).map(|k| m.joint_label(k, "joint_torque", "tau")));
    c.extend(["tip_x", "tip_y", "tip_z", "contact_force"].map(String::from));
    c
}

/// Writes the plan's files into `dir` (the figure in a build that draws figures); returns
/// their paths.
pub fn write_plan(plant: &Plant, plan: &Plan, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let csv = dir.join("trajectory.csv");
    write_trajectory(plant, plan, &csv)?;
    let json = dir.join("solution.json");
    write_json(&json, &solution_json(plan))?;
    let mut files = vec![csv, json];
    if crate::output::DRAWS_FIGURES {
        let png = dir.join("plan.png");
        plot_plan(plant, plan, &png)?;
        files.push(png);
    }
    Ok(files)
}

fn write_trajectory(plant: &Plant, plan: &Plan, path: &Path) -> Result<()> {
    let mut w = TimeSeriesWriter::create(path, &trajectory_columns(plant))?;
    let nu = plant.n_controls();
    for (k, x) in plan.xs.iter().enumerate() {
        let mut row = vec![Some(k as f64 * plan.dt)];
        row.extend(x.iter().map(|v| Some(*v)));
        match plan.us.get(k) {
            Some(u) => row.extend(u.iter().map(|v| Some(*v))),
            None => row.extend(std::iter::repeat_n(None, nu)),
        }
        row.extend(plan.tips[k].iter().map(|v| Some(*v)));
        row.push(Some(plan.contact_forces[k]));
        w.push_optional(&row)?;
    }
    w.finish()
}

/// The content of `solution.json` as a JSON value (what the Python `muav.optimize` returns).
pub fn solution_json(plan: &Plan) -> serde_json::Value {
    serde_json::to_value(solution(plan)).unwrap_or(serde_json::Value::Null)
}

fn solution(plan: &Plan) -> SolutionJson {
    let mut cost_terms = BTreeMap::new();
    for (name, cost) in &plan.cost_terms {
        let mut key = name.clone();
        let mut i = 2;
        while cost_terms.contains_key(&key) {
            key = format!("{name}_{i}");
            i += 1;
        }
        cost_terms.insert(key, *cost);
    }
    let r = &plan.report;
    let last = |v: &[[f64; 3]]| v.last().copied().unwrap_or([f64::NAN; 3]);
    let flown_tip = plan.flown_tips.last().copied().unwrap_or([f64::NAN; 3]);
    SolutionJson {
        cost: r.cost,
        cost_terms,
        iterations: r.iterations,
        stop_reason: r.stop_reason.as_str(),
        solve_time_s: r.solve_time_s,
        time_per_iteration_s: r.solve_time_s / r.iterations.max(1) as f64,
        knots: plan.us.len(),
        dt: plan.dt,
        tip_final: last(&plan.tips),
        contact_force_final: plan.contact_forces.last().copied().unwrap_or(0.0),
        resimulation: ResimulationJson {
            max_state_deviation: plan.max_deviation,
            max_tip_deviation_m: plan.max_tip_deviation,
            tip_final: flown_tip,
        },
        history: plan
            .history
            .iter()
            .map(|h| IterationJson {
                cost: h.cost,
                gradient: h.gradient,
                step: h.step,
                regularization: h.regularization,
                time_s: h.time_s,
            })
            .collect(),
    }
}

/// `plan.png`: the tip (planned and flown), the thrusts, the joint angles and the cost per
/// iteration.
fn plot_plan(plant: &Plant, plan: &Plan, path: &Path) -> Result<()> {
    let t: Vec<f64> = (0..plan.xs.len()).map(|k| k as f64 * plan.dt).collect();
    let tu = t[..plan.us.len()].to_vec();
    let mut tip = Panel::new(
        "tip position: planned, and flown in the continuous plant",
        "t [s]",
        "[m]",
    );
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        tip = tip.with_line(Line::new(
            format!("tip_{axis}"),
            t.clone(),
            plan.tips.iter().map(|p| p[i]).collect(),
        ));
    }
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let flown = plan.flown_tips.iter().map(|p| p[i]).collect();
        let line = Line::new(format!("flown {axis}"), t.clone(), flown);
        tip = tip.with_line(line.styled(LineStyle::Dashed));
    }
    let mut thrust = Panel::new("rotor thrusts", "t [s]", "[N]");
    for r in 0..plant.rotors().len() {
        let f = plan.us.iter().map(|u| u[r]).collect();
        thrust = thrust.with_line(Line::new(format!("thrust_{}", r + 1), tu.clone(), f));
    }
    let m = plant.model();
    let mut joints = Panel::new("joint angles", "t [s]", "[rad]");
    for j in 0..m.n_joints() {
        let q = plan.xs.iter().map(|x| x[6 + j]).collect();
        joints = joints.with_line(Line::new(m.joint_label(j, "a", "q"), t.clone(), q));
    }
    let iters: Vec<f64> = (1..=plan.history.len()).map(|i| i as f64).collect();
    let costs = plan
        .history
        .iter()
        .map(|h| h.cost.max(1e-300).log10())
        .collect();
    let conv = Panel::new("convergence", "iteration", "log10 cost")
        .with_line(Line::new("cost", iters, costs));
    plot_panels(
        path,
        "muav optimize",
        &[tip, thrust, joints, conv],
        2,
        (1200, 800),
    )
}
