//! Entry points of the fuzz targets, one per parser of user input. Each feeds its bytes to
//! the library the way the command line does and checks the library's promise about bad
//! input: it is refused with an error of one line (never a panic, hang or huge allocation),
//! and what is accepted gives finite numbers where the program would print them.
//!
//! The fuzz targets in `fuzz_targets/` call these functions; the test suite calls them on
//! every file of the kept corpus (`fuzz/corpus/<target>/`), so a regression fails `cargo test`.

use muav::analysis::sweep::{ShardTable, grid_size, merge_shards};
use muav::closed_loop::ClosedLoopWorkspace;
use muav::dynamics::{DynamicsInput, Workspace, dynamics_report, state_derivative};
use muav::error::Error;
use muav::lyapunov::EquationSystem;
use muav::lyapunov::GenericRhs;
use muav::model::{Model, UrdfOptions, load_urdf_arm};
use std::path::Path;

/// A directory that does not exist: files named relative to the input are not found there.
const BASE: &str = "/nonexistent-muav-fuzz";

/// The input as text, as `read_to_string` gives it to the parsers (anything else is refused
/// before them).
fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// An error the program would print: one line.
fn check_error(e: &Error) {
    let m = e.to_string();
    assert!(!m.contains('\n'), "error of more than one line: {m:?}");
    assert!(!m.is_empty(), "empty error message");
}

fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// The state derivative of an accepted model at rest in its reference configuration with
/// no generalized force: finite, or an error.
fn check_model(model: &Model) {
    let mut ws = Workspace::<f64>::new(model);
    let x = vec![0.0; model.n_state()];
    let tau = vec![0.0; model.nv()];
    let mut dx = vec![0.0; model.n_state()];
    match state_derivative(model, &mut ws, &x, &tau, &mut dx) {
        Ok(()) => assert!(all_finite(&dx), "accepted model gives {dx:?}"),
        Err(e) => check_error(&e),
    }
}

/// A model file (`muav simulate --model`, `muav dynamics --model`).
pub fn model_toml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match muav::scenario::load_model_file(text, &Path::new(BASE).join("model.toml")) {
        Ok((model, _, _)) => check_model(&model),
        Err(e) => check_error(&e),
    }
}

/// A URDF arm, attached to the paper's vehicle as a model file's `[arm] urdf` does.
pub fn urdf(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let arm = match load_urdf_arm(text, "arm.urdf", &UrdfOptions::default()) {
        Ok(arm) => arm,
        Err(e) => return check_error(&e),
    };
    let paper = Model::paper();
    match arm.attach(&paper.base, paper.gravity, "arm.urdf") {
        Ok((model, _)) => check_model(&model),
        Err(e) => check_error(&e),
    }
}

/// A scenario file (`muav simulate --config`): loaded, and its closed loop evaluated once at
/// the initial state.
pub fn scenario_toml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let sc = match muav::scenario::load_scenario(text, &Path::new(BASE).join("scenario.toml")) {
        Ok((sc, _)) => sc,
        Err(e) => return check_error(&e),
    };
    let sys = match sc.closed_loop(None) {
        Ok(sys) => sys,
        Err(e) => return check_error(&e),
    };
    let x = sys.initial_state(&sc.initial_plant_state());
    let mut dx = vec![0.0; x.len()];
    let mut ws = ClosedLoopWorkspace::new(&sys);
    match sys.rhs(0.0, &x, &mut dx, &mut ws) {
        Ok(()) => assert!(all_finite(&dx), "accepted scenario gives {dx:?}"),
        Err(e) => check_error(&e),
    }
}

/// An equation file (`muav lyapunov --equations`): parsed, and its right-hand side evaluated
/// once at the initial state (the values are the user's: a NaN there is the engine's to
/// report).
pub fn equations(data: &[u8]) {
    let Some(text) = text(data) else { return };
    match EquationSystem::parse(text) {
        Ok(sys) => {
            let x = sys.initial_state();
            let mut dx = vec![0.0; sys.dim()];
            let _ = sys.eval::<f64>(0.0, &x, &mut dx, &mut ());
        }
        Err(e) => check_error(&e.into_error("system.ode")),
    }
}

/// The JSON input of `muav dynamics --jacobian` on the paper's model: every number it would
/// print is finite.
pub fn dynamics_json(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let model = Model::paper();
    let input = match DynamicsInput::from_json(text, "input.json", &model) {
        Ok(i) => i,
        Err(e) => return check_error(&e),
    };
    match dynamics_report(&model, &input, true) {
        Ok(r) => {
            let jacobian = r.state_jacobian.iter().flatten().flatten();
            let printed = r
                .mass_matrix
                .iter()
                .flatten()
                .chain(&r.bias)
                .chain(&r.nudot);
            let printed = printed
                .chain(&r.state_derivative)
                .chain(&r.coupling_force)
                .chain(&r.coupling_torque)
                .chain(jacobian);
            assert!(all_finite(printed), "accepted input gives {r:?}");
        }
        Err(e) => check_error(&e),
    }
}

/// A shard of `muav sweep merge`: the first line is the shard's metadata JSON (the file
/// written beside the CSV), the rest the shard's CSV; merged as the only shard.
pub fn sweep_csv(data: &[u8]) {
    let split = data.iter().position(|&b| b == b'\n').unwrap_or(data.len());
    let (meta, csv) = (&data[..split], data.get(split + 1..).unwrap_or(&[]));
    let Some(meta) = text(meta) else { return };
    let dims = grid_size(meta, "shard.json");
    let table = ShardTable::parse(csv, "shard.csv");
    let (dims, table) = match (dims, table) {
        (Ok(d), Ok(t)) => (d, t),
        (Err(e), _) | (_, Err(e)) => return check_error(&e),
    };
    if table.torn.is_some() {
        return;
    }
    match merge_shards(&table.rows, dims.0, dims.1) {
        Ok(grid) => assert_eq!(grid.len(), dims.0 * dims.1),
        Err(e) => check_error(&e),
    }
}
