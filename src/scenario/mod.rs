//! The paper's scenarios and their simulation: a [`Scenario`] carries every
//! parameter (model, rotors, wall, gains, options, references, initial state, tolerances,
//! duration, output rate); [`simulate`] runs it with the Dormand–Prince integrator, locating
//! wall contact onset and exit as events, sampling the dense output at a fixed rate and
//! computing the summary (`summary.json`).

mod balance;
mod builtin;
mod definition;
mod file;
mod file_write;
mod limits;
mod metrics;
mod optimize;
mod optimize_output;
mod outputs;
mod report;
mod run;
mod side_view;
mod summary;

pub use builtin::{
    BUILTIN, MPC_SLIDE_FRICTION_VELOCITY, arm2_model, arm3_model, builtin, builtin_names,
};
pub use definition::{DEFAULT_OUTPUT_RATE, InitialState, Scenario, SolverSettings};
pub use file::{ScenarioSpec, SignalSpec, get_field, load_model_file, load_scenario, set_field};
pub use file_write::{SCENARIO_DOCS, default_model_file, scenario_file};
pub use optimize::{
    Guess, Plan, guess_from_csv, initial_plant_state, optimize, optimize_from, plant_of,
};
pub use optimize_output::{solution_json, trajectory_columns, write_plan};
pub use outputs::{
    CurveSpec, DirOptions, FigureSpec, MemoryRun, PanelSpec, Written, figure_specs,
    output_estimate, run_to_dir, run_to_dir_with, simulate_in_memory, write_figures, write_run,
};
pub use run::{
    INITIAL_PENETRATION_TOLERANCE, RunResult, SampleSink, Stopped, TimeSeries, simulate,
    simulate_diagnosed, simulate_with, timeseries_columns,
};
pub use side_view::{SideViewExtras, side_view};
pub use summary::{Collision, Divergence, LimitReached, MpcSummary, SaturationOnset, Summary};
