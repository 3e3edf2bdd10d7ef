//! The integration test suite in one binary (one link instead of twenty): physics
//! cross-checks, scenario checks, file formats, the command line. The allocation-counting
//! tests stay separate binaries because they install a global allocator.

mod arm_control;
mod cli;
mod cli_limits;
mod cli_optimize;
mod common;
mod dynamics_conservation;
mod dynamics_crosscheck;
mod dynamics_fast_paths;
mod dynamics_first_order;
mod dynamics_physics;
mod dynamics_properties;
mod environment_wall;
mod fuzz_corpus;
mod lyapunov_benchmark;
mod lyapunov_engine;
mod lyapunov_envelope;
mod lyapunov_equations;
mod lyapunov_hover;
mod lyapunov_jacobian;
mod lyapunov_jacobian_free;
mod model_file;
mod model_roundtrip;
mod model_urdf;
mod ocp_plant;
mod ocp_systems;
mod ode_accuracy;
mod ode_arenstorf;
mod ode_dop853;
mod ode_events;
mod ode_robustness;
mod optimal_control;
mod output_json;
mod output_plots;
mod output_timeseries;
mod plant;
mod sampled_data;
mod scenario_physics;
mod scenario_roundtrip;
mod surfaces;
mod sweep_merge;
mod sweep_resume;
mod task_wall_contact;
mod vehicle_allocation;
mod vehicle_wrench;
